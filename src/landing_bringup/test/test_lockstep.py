"""The lockstep landing: the simulated drone, the driver's cores and every node's core on one simulated clock. It must
land from the paper's start, and land the same way again beside a process that burns a core."""
import subprocess
import sys
from pathlib import Path

import pytest
from ament_index_python.packages import get_package_share_directory
from landing_bringup.land import main as land
from landing_bringup.lockstep import Lockstep

SCENARIO = Path(get_package_share_directory('ardrone_sim'), 'sim', 'indoor.yaml')
PARAMS = Path(get_package_share_directory('landing_bringup'), 'config', 'landing.yaml')


@pytest.fixture(scope='module')
def first():
    lockstep = Lockstep(SCENARIO, PARAMS)
    return lockstep.run(timeout=60.0), lockstep.t


def test_it_lands_from_the_papers_start_through_every_phase(first):
    result, _ = first
    assert result.outcome == 'landed' and result.code == 0
    phases = [p for _, p in result.series['phase']]
    assert phases == ['idle', 'approach', 'align', 'descend', 'touchdown', 'landed']
    x, y = result.series['truth'][-1][1:3]
    assert (x * x + y * y) ** 0.5 < 0.05
    counters = result.counters
    assert counters['aruco_pose']['poses'] > 50 and counters['landing_ekf']['vision_fused'] > 50
    assert counters['driver']['decode_errors'] == 0 and counters['emulator'].get('video_frame_errors', 0) == 0


def test_the_same_scenario_lands_the_same_way_beside_a_cpu_burner(first):
    result, t = first
    burner = subprocess.Popen([sys.executable, '-c', 'while True: pass'])
    try:
        lockstep = Lockstep(SCENARIO, PARAMS)
        again = lockstep.run(timeout=60.0)
    finally:
        burner.kill()
        burner.wait()
    assert lockstep.t == t
    assert again.series['phase'] == result.series['phase']
    assert again.series['truth'] == result.series['truth']
    assert again.series['odom'] == result.series['odom'] and again.series['vision'] == result.series['vision']


def test_land_lockstep_writes_the_run_folder_and_refuses_a_real_drone(tmp_path, capsys):
    calm = Path(get_package_share_directory('ardrone_sim'), 'sim', 'calm.yaml')
    assert land(['--lockstep', '--scenario', str(calm), '--runs-dir', str(tmp_path), '--quiet', '--no-plots']) == 0
    run = next(tmp_path.glob('lockstep-*'))
    report = (run / 'report.json').read_text()
    assert '"outcome": "landed"' in report and '"simulated_s"' in report
    with pytest.raises(SystemExit):
        land(['--lockstep', '--drone-ip', '192.168.1.1'])
    assert '--lockstep flies the simulator in this process' in capsys.readouterr().err
    bad = tmp_path / 'bad.yaml'
    bad.write_text('landing_controller:\n  ros__parameters:\n    kp: 99.0\n')
    assert land(['--lockstep', '--params-file', str(bad), '--runs-dir', str(tmp_path)]) == 2
    assert 'parameter kp: 99.0 is outside 0.0-20.0' in capsys.readouterr().err


def test_it_lands_with_four_tenths_of_a_second_of_video_latency(tmp_path):
    """Issue 27: a congested link delivers the video 0.4 s after capture (the driver stamps it 0.325 s late).
    aruco_pose measures that from the tilt and takes the IMU of the capture; the filter takes the delay from it.
    With the delay learnt by the filter's fixes alone this aborted, 3 seeds of 3."""
    share = Path(get_package_share_directory('ardrone_sim'))
    scenario = (share / 'sim' / 'lossy.yaml').read_text()
    scenario = scenario.replace('video_latency: 0.25', 'video_latency: 0.4').replace(
        'video_latency_max: 0.25', 'video_latency_max: 0.4').replace(
        'pad: paper_130mm.yaml', f'pad: {share / "pads" / "paper_130mm.yaml"}')
    assert 'video_latency: 0.4' in scenario and 'video_latency_max: 0.4' in scenario
    path = tmp_path / 'late.yaml'
    path.write_text(scenario)
    result = Lockstep(path, PARAMS).run(timeout=60.0)
    assert result.outcome == 'landed'
    x, y = result.series['truth'][-1][1:3]
    assert (x * x + y * y) ** 0.5 < 0.05
    assert abs(result.counters['aruco_pose']['delay_ms'] - 325) < 40
    assert result.counters['landing_ekf']['delay_set'] >= 1


def test_an_aborted_landing_ends_with_the_drone_on_the_ground(tmp_path):
    """Whatever fails, the drone ends on the ground: a pad driving off at 0.5 m/s makes today's controller abort
    (issue 28), and the lockstep run, as land does, sends the land command until the drone says it has landed."""
    share = Path(get_package_share_directory('ardrone_sim'))
    scenario = (share / 'sim' / 'moving_line_0.5.yaml').read_text().replace(
        'seed: 0', 'seed: 1').replace('pad: paper_130mm.yaml', f'pad: {share / "pads" / "paper_130mm.yaml"}')
    path = tmp_path / 'driving_off.yaml'
    path.write_text(scenario)
    result = Lockstep(path, PARAMS).run(timeout=90.0)
    assert result.outcome == 'aborted, then landed in place' and result.code == 1
    assert result.series['truth'][-1].z < 0.06 and result.series['land']
