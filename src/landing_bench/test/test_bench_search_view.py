"""The table the search heights come from: each height reads the marker in its own band of distances only."""
import json

from landing_bench.bench_search_view import main


def test_each_search_height_reads_the_marker_in_its_band_and_not_beyond(tmp_path):
    out = tmp_path / 'view.json'
    assert main(['--heights', '0.5', '1.0', '--distances', '2.0', '--frames', '3', '--out', str(out)]) == 0
    cells = {(c['height_m'], c['gain']): c['detected'] for c in json.loads(out.read_text())['cells']}
    # 2 m away: read from the middle search height at either end of the gain band; from 1 m up it is under the view
    assert all(n >= 2 for (h, _), n in cells.items() if h == 0.5)
    assert all(n == 0 for (h, _), n in cells.items() if h == 1.0)
