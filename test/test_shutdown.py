"""Stopping a node of a running graph, by Ctrl-C (SIGINT) or SIGTERM, at any moment from its start-up to its busiest:
it exits 0 and logs no traceback and no error line, while the rest of the graph keeps sending it messages. Each node
is stopped several times, at spread moments, and started again each time; and the orchestrator, which exits 130."""
import itertools
import os
import signal
import subprocess
import time

import pytest
from conftest import WORKSPACE, installed
from landing_bringup.processes import free_ports, graph_environment

PARAMS = str(WORKSPACE / 'config' / 'landing.yaml')
# Seconds from a node's first line to its signal: the first is the graph's first instance, long up; then during its
# imports, rclpy's start-up and its constructor, while its subscriptions match, and with images and navdata flowing.
MOMENTS = (None, 0.0, 0.2, 0.6, 1.2, 2.5, 4.0)
NODES = ('aruco_pose', 'landing_ekf', 'landing_controller', 'driver', 'sim')


def _commands() -> dict[str, list[str]]:
    """The simulated graph land starts: the emulated drone, the driver on its ports, and the three nodes."""
    at, nav, video, local = free_ports(4)
    ros = ['--ros-args', '--params-file', PARAMS]
    ports = ['-p', f'at_port:={at}', '-p', f'navdata_port:={nav}', '-p', f'video_port:={video}']
    return {
        'sim': [installed('ardrone_sim', 'ardrone_sim_node'), '--ros-args', *ports[:6],
                '-p', f'scenario:={WORKSPACE / "config" / "sim" / "calm.yaml"}'],
        'driver': [installed('ardrone_driver', 'ardrone_driver'), *ros, '-p', 'drone_ip:=127.0.0.1', *ports,
                   '-p', f'navdata_local_port:={local}', '-p', 'video_codec:=720p'],
        'aruco_pose': [installed('aruco_pose', 'aruco_pose_node'), *ros],
        'landing_ekf': [installed('landing_ekf', 'landing_ekf_node'), *ros],
        'landing_controller': [installed('landing_controller', 'landing_controller_node'), *ros],
    }


@pytest.fixture
def graph(tmp_path, domain_id):
    """The running graph: (commands, env, the processes by label, where their logs go)."""
    commands, env = _commands(), graph_environment(domain_id)
    running = {label: _start(argv, env, tmp_path / f'{label}-0.log') for label, argv in commands.items()}
    yield commands, env, running, tmp_path
    for child in running.values():
        if child.poll() is None:
            child.send_signal(signal.SIGINT)
    for child in running.values():
        try:
            child.wait(timeout=20)
        except subprocess.TimeoutExpired:
            child.kill()
            child.wait()


def _start(argv, env, log_path):
    """The node started, once its first line of our code has taken SIGTERM (before that the interpreter itself is
    starting: a signal there ends it as it would end any Python program)."""
    with open(log_path, 'wb') as log:
        child = subprocess.Popen(argv, env=env, stdout=log, stderr=subprocess.STDOUT, cwd=WORKSPACE)
    end = time.monotonic() + 30
    while not _handles_sigterm(child.pid) and child.poll() is None and time.monotonic() < end:
        time.sleep(0.005)
    return child


def _handles_sigterm(pid: int) -> bool:
    """Whether the process has a handler for SIGTERM (its caught-signals mask in /proc)."""
    try:
        with open(f'/proc/{pid}/status') as status:
            caught = next(line for line in status if line.startswith('SigCgt:'))
    except (OSError, StopIteration):
        return False
    return bool(int(caught.split()[1], 16) & (1 << (signal.SIGTERM - 1)))


def _wait_for(path, text, seconds=60.0):
    """Until the log at path says text (a node up and working), or seconds pass."""
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        if text in path.read_text(errors='replace'):
            return True
        time.sleep(0.1)
    return False


def test_every_node_stops_cleanly_on_sigint_and_sigterm_at_any_moment(graph):
    commands, env, running, logs = graph
    # Messages flow: the driver has the drone's navdata (and so its video) before any node is stopped.
    assert _wait_for(logs / 'driver-0.log', 'state: bootstrap ->'), (logs / 'driver-0.log').read_text()
    signals = itertools.cycle((signal.SIGINT, signal.SIGTERM))
    failures = []
    for label in NODES:
        child, log, started = running[label], logs / f'{label}-0.log', 0.0
        for k, moment in enumerate(MOMENTS, start=1):
            if moment is not None:
                time.sleep(max(0.0, started + moment - time.monotonic()))
            sig = next(signals)
            child.send_signal(sig)
            try:
                code = child.wait(timeout=30)
            except subprocess.TimeoutExpired:
                child.kill()
                code = 'hung'
            text = log.read_text(errors='replace')
            bad = [line for line in text.splitlines() if 'Traceback' in line or '[ERROR]' in line]
            if code != 0 or bad:
                failures.append(f'{label} {sig.name} {moment} s after its start: exit {code}, {bad[:3]}\n'
                                f'{text[-1500:]}')
            log = logs / f'{label}-{k}.log'
            child, started = _start(commands[label], env, log), time.monotonic()
        running[label] = child
    assert not failures, '\n\n'.join(failures)


def test_land_stops_with_130_and_no_traceback_at_any_moment(tmp_path, domain_id):
    """The orchestrator by either signal: while it imports, claims its domain, starts the graph, and in flight.
    It stops its nodes, and neither it nor they log a traceback or an error."""
    env = dict(os.environ)
    failures = []
    signals = itertools.cycle((signal.SIGINT, signal.SIGTERM))
    for k, moment in enumerate((0.0, 0.5, 1.5, 3.0, 6.0)):
        runs, log = tmp_path / f'runs-{k}', tmp_path / f'land-{k}.log'
        child = _start([installed('landing_bringup', 'land'), '--no-plots', '--quiet', '--runs-dir', str(runs),
                        '--domain-id', str(domain_id), '--scenario', str(WORKSPACE / 'config' / 'sim' / 'calm.yaml')],
                       env, log)
        time.sleep(moment)
        sig = next(signals)
        child.send_signal(sig)
        code = child.wait(timeout=90)
        logs = [log, *runs.glob('*/*.log')]
        bad = [f'{p.name}: {line}' for p in logs for line in p.read_text(errors='replace').splitlines()
               if 'Traceback' in line or '[ERROR]' in line]
        if code != 130 or bad:
            failures.append(f'land {sig.name} {moment} s after its first line: exit {code}, {bad[:3]}\n'
                            f'{log.read_text(errors="replace")[-1500:]}')
    assert not failures, '\n\n'.join(failures)
