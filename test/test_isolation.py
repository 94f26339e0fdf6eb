"""Simulated runs that cannot hear each other: each `land` in a domain of its own with discovery kept to this
machine, and a driver that obeys only the controller its run started."""
import json
import os
import re
import subprocess
import threading
from pathlib import Path

import rclpy
import yaml
from geometry_msgs.msg import Twist

from conftest import WORKSPACE, installed


def _land(runs: Path, *args: str, env=None) -> subprocess.Popen:
    return subprocess.Popen([installed('landing_bringup', 'land'), '--timeout', '90', '--runs-dir', str(runs),
                             '--no-plots', *args], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            cwd=WORKSPACE, env=env)


def _short_flight(folder: Path) -> Path:
    """The calm world with the drone 2 m from the pad and facing it: a short landing, so that two graphs at once
    stay within two cores that may be busy with something else too."""
    scenario = yaml.safe_load((WORKSPACE / 'config' / 'sim' / 'calm.yaml').read_text())
    scenario.update(start=[-2.0, 0.0, 0.75], yaw=0.0)
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / 'short_flight.yaml'
    path.write_text(yaml.safe_dump(scenario))
    return path


def _summary(runs: Path) -> dict:
    return json.loads(next(runs.glob('land-*/report.json')).read_text())['summary']


def _environ(pid: int) -> dict[str, str]:
    raw = Path(f'/proc/{pid}/environ').read_bytes().split(b'\0')
    return dict(item.decode(errors='replace').split('=', 1) for item in raw if b'=' in item)


def _graph_pids(land_pid: int) -> list[int]:
    out = subprocess.run(['ps', '-o', 'pid=', '--ppid', str(land_pid)], capture_output=True, text=True).stdout
    return [int(pid) for pid in out.split()]


def test_two_landings_started_together_each_land_in_a_domain_of_their_own(tmp_path):
    env = {k: v for k, v in os.environ.items() if k != 'ROS_DOMAIN_ID'}  # no domain asked for: a free one each
    runs = [tmp_path / 'a', tmp_path / 'b']
    scenario = str(_short_flight(tmp_path))
    lands = [_land(folder, '--scenario', scenario, env=env) for folder in runs]
    outputs = [land.communicate(timeout=300)[0] for land in lands]
    for land, output in zip(lands, outputs):
        assert land.returncode == 0, output[-3000:]
    domains = [int(re.search(r'ROS domain (\d+)', output).group(1)) for output in outputs]
    assert domains[0] != domains[1], outputs
    for folder in runs:
        summary = _summary(folder)
        assert summary['landing_error_m'] < 0.05 and summary['unsafe'] == [], summary


def test_a_stranger_on_the_domain_neither_flies_the_drone_nor_gets_a_second_graph_on_it(tmp_path, domain_id):
    land = _land(tmp_path / 'run', '--domain-id', str(domain_id), '--scenario', str(_short_flight(tmp_path)))
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=domain_id)
    stranger = rclpy.create_node('stranger', context=context)
    full_ahead = Twist()
    full_ahead.linear.x, full_ahead.linear.z = 1.0, 1.0  # would fly the drone off at full tilt, climbing
    publisher = stranger.create_publisher(Twist, 'cmd_vel', 10)
    stop = threading.Event()

    def command_all_along():
        while not stop.wait(0.05):
            publisher.publish(full_ahead)

    thread = threading.Thread(target=command_all_along, daemon=True)
    seen = []
    try:
        for line in land.stdout:
            seen.append(line)
            if ' takeoff ' in line or ' search ' in line or ' approach ' in line:
                break
        thread.start()
        pids = _graph_pids(land.pid)
        assert len(pids) == 5, (pids, ''.join(seen))  # the simulator, the driver and the three nodes
        assert all(_environ(pid).get('ROS_AUTOMATIC_DISCOVERY_RANGE') == 'LOCALHOST' for pid in pids)
        second = subprocess.run([installed('landing_bringup', 'land'), '--domain-id', str(domain_id), '--runs-dir',
                                 str(tmp_path / 'second')], capture_output=True, text=True, timeout=60, cwd=WORKSPACE)
        output = ''.join(seen) + land.communicate(timeout=300)[0]
    finally:
        stop.set()
        if land.poll() is None:
            land.kill()
        stranger.destroy_node()
        rclpy.try_shutdown(context=context)
    assert second.returncode == 2 and f'ROS domain {domain_id} is in use' in second.stderr, second.stderr
    assert land.returncode == 0, output[-3000:]
    summary = _summary(tmp_path / 'run')
    assert summary['landing_error_m'] < 0.05 and summary['unsafe'] == [], summary
    driver_log = next((tmp_path / 'run').glob('land-*/driver.log')).read_text()
    assert 'cmd_vel: ignoring a publisher that is not the commander' in driver_log, driver_log[-2000:]


def test_only_the_default_domain_of_env_sh_gives_way_to_a_free_one(tmp_path):
    """A domain another run holds: scripts/env.sh's default (LANDING_DEFAULT_DOMAIN beside it) gives way to a free
    one, said and printed; the same domain chosen by the user is refused with the reason. (A replay of a bag that is
    not there: the domain is claimed before the bag is opened, and nothing else starts.)"""
    from landing_bringup import domains
    held = domains.claim(None, look_time=0.3)
    try:
        answers = {}
        for default in (True, False):
            env = dict(os.environ, ROS_DOMAIN_ID=str(held.domain_id))
            if default:
                env['LANDING_DEFAULT_DOMAIN'] = str(held.domain_id)
            answers[default] = subprocess.run(
                [installed('landing_bringup', 'land'), '--replay', str(tmp_path / 'no_bag'), '--runs-dir',
                 str(tmp_path)], capture_output=True, text=True, timeout=120, cwd=WORKSPACE, env=env)
    finally:
        held.release()
    given_way, refused = answers[True], answers[False]
    said = given_way.stdout + given_way.stderr
    assert f'ROS domain {held.domain_id}, the default, is in use' in said and 'taking a free one' in said, said
    taken = int(re.search(r'land: ROS domain (\d+) \(to watch', said).group(1))
    assert taken != held.domain_id and given_way.returncode == 2 and 'no_bag' in said
    assert refused.returncode == 2 and f'ROS domain {held.domain_id} is in use' in refused.stderr, refused.stderr
