"""A small run of the benchmark command: its JSON holds every method, and ours beats OpenCV's defaults."""
import json

from landing_bench.bench_aruco import main


def test_small_benchmark_run_writes_json_and_ranks_methods(tmp_path):
    out = tmp_path / 'bench.json'
    assert main(['--sequences', '2', '--length', '6', '--out', str(out),
                 '--methods', 'baseline,edges+imu,edges+imu+tracking']) == 0
    data = json.loads(out.read_text())
    for resolution in ('640x360', '320x240'):
        methods = data['results'][resolution]
        assert set(methods) == {'baseline', 'edges+imu', 'edges+imu+tracking'}
        baseline, ours = methods['baseline'], methods['edges+imu']
        assert ours['frames'] == baseline['frames'] > 0
        assert ours['detection_rate'] >= baseline['detection_rate']
        assert ours['translation_median_pct'] < baseline['translation_median_pct']
        assert methods['edges+imu+tracking']['tracked_frames'] > 0
