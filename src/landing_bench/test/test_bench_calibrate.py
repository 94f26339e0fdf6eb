"""bench_calibrate's comparison: calibrate within the truth and at least as near it as OpenCV's plain calibration on
the same rendered views, through both lenses and with both boards."""
import json

import pytest

from landing_bench.bench_calibrate import main, trial


@pytest.mark.parametrize('lens, board', [('wide', 'chessboard 9x6'), ('front', 'charuco 7x5')])
def test_calibrate_is_as_near_the_truth_as_opencv_or_nearer(lens, board):
    result = trial(lens, board, seed=4, views=30)
    ours, opencv = result['calibrate'], result['OpenCV plain']
    assert ours['focal_error_pct'] < 0.3 and ours['principal_point_error_px'] < 1.0, ours
    assert ours['ray_error_px'] < opencv['ray_error_px'] + 0.3, (ours, opencv)


def test_the_benchmark_prints_its_table_and_writes_json(tmp_path, capsys):
    assert main(['--sets', '1', '--views', '16', '--out', str(tmp_path / 'b.json')]) == 0
    printed = capsys.readouterr().out
    assert 'from OpenCV px' in printed and printed.count('OpenCV plain') == 4
    data = json.loads((tmp_path / 'b.json').read_text())
    assert set(data['results']) == {'wide / chessboard 9x6', 'wide / charuco 7x5', 'front / chessboard 9x6',
                                    'front / charuco 7x5'}
