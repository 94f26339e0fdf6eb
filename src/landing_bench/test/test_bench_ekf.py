"""A small run of the benchmark: JSON for each estimator, and the filter ahead of the paper's scheme."""
import json

from landing_bench.bench_ekf import main


def test_small_benchmark(tmp_path):
    out = tmp_path / 'bench.json'
    assert main(['--flights', '2', '--out', str(out)]) == 0
    results = json.loads(out.read_text())['results']
    assert set(results) == {'landing_ekf', 'vision alone', 'paper scheme'}
    ours, paper = results['landing_ekf'], results['paper scheme']
    assert ours['position_rmse_m'] < 0.5 * paper['position_rmse_m'] and ours['drift_max_m'] < paper['drift_max_m']
