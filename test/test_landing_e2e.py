"""Whole simulated landings through the real graph, each node its own process, started by the orchestrator."""
import json
import math
import os
import signal
import subprocess
import time
from pathlib import Path

from conftest import WORKSPACE, installed


def _children(pid: int) -> list[tuple[int, str]]:
    out = subprocess.run(['ps', '-ww', '-o', 'pid=,args=', '--ppid', str(pid)], capture_output=True, text=True).stdout
    return [(int(line.split(None, 1)[0]), line.split(None, 1)[1]) for line in out.splitlines() if line.strip()]


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return subprocess.run(['ps', '-o', 'stat=', '-p', str(pid)], capture_output=True, text=True).stdout.strip()[:1] \
        not in ('Z', '')


def test_the_paper_scenario_lands_end_to_end(tmp_path, domain_id):
    run = subprocess.run([installed('landing_bringup', 'land'), '--timeout', '60', '--runs-dir', str(tmp_path),
                          '--domain-id', str(domain_id)], capture_output=True, text=True, timeout=180, cwd=WORKSPACE)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    folder = next(tmp_path.glob('land-*'))
    summary = json.loads((folder / 'report.json').read_text())['summary']
    phases = [p for _, p in summary['phases']]
    assert phases[-1] == 'landed' and {'approach', 'align', 'descend', 'touchdown'} <= set(phases)
    assert summary['landing_error_m'] < 0.05 and summary['time_s'] < 20.0
    # the controller's phase changes with their reasons, from its log (/rosout)
    assert any(text.startswith('phase approach -> align: ') for _, text in summary['events']), summary['events']
    assert (folder / 'xyz.png').stat().st_size > 10_000 and (folder / 'top_down.png').exists()
    for log in ('sim', 'driver', 'aruco_pose', 'landing_ekf', 'landing_controller'):
        assert (folder / f'{log}.log').exists()


def test_the_marker_hidden_from_the_front_camera_for_half_a_second_at_2_m_is_flown_through(tmp_path):
    """Issue 18's dropout, in lockstep (the same landing under any load): the indoor room and camera, the front
    camera's view of the marker hidden for 0.5 s from where the drone first comes within 2 m of the pad. The approach
    goes on facing the pad; the bottom camera takes over only close to it."""
    scenario = tmp_path / 'hidden.yaml'
    scenario.write_text((Path(WORKSPACE) / 'config' / 'sim' / 'indoor.yaml').read_text() +
                        '\nocclusions: [{at: 0.0, duration: 0.5, camera: front, within: 2.0}]\n')
    run = subprocess.run([installed('landing_bringup', 'land'), '--lockstep', '--scenario', str(scenario),
                          '--timeout', '60', '--runs-dir', str(tmp_path), '--no-plots', '--quiet'],
                         capture_output=True, text=True, timeout=300, cwd=WORKSPACE)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    report = json.loads((next(tmp_path.glob('lockstep-*')) / 'report.json').read_text())
    summary, series = report['summary'], report['series']
    assert summary['landing_error_m'] < 0.05
    truth = series['truth']
    hidden_at = next(r[0] for r in truth if math.hypot(r[1], r[2]) <= 2.0)
    assert [p for t, p in summary['phases'] if t <= hidden_at][-1] == 'approach'
    assert not [v for v in series['vision'] if hidden_at + 0.05 < v[0] < hidden_at + 0.45]  # it was hidden
    switch = next((t, text) for t, text in summary['events'] if text.startswith('phase approach -> '))
    at = min(truth, key=lambda r: abs(r[0] - switch[0]))
    assert switch[1] == 'phase approach -> align: close to the pad' and math.hypot(at[1], at[2]) < 1.2, switch


def test_on_the_simulators_clock_at_half_real_time_it_lands_in_simulated_seconds(tmp_path, domain_id):
    """The simulator owns the clock (/clock at 0.5x) and every node follows it: the landing and its report are in
    simulated seconds, and the wall clock took at least twice as long (a busy machine only makes it longer)."""
    calm = os.path.join(WORKSPACE, 'config', 'sim', 'calm.yaml')
    run = subprocess.run([installed('landing_bringup', 'land'), '--real-time-factor', '0.5', '--scenario', calm,
                          '--timeout', '60', '--runs-dir', str(tmp_path), '--domain-id', str(domain_id),
                          '--no-plots', '--quiet'], capture_output=True, text=True, timeout=300, cwd=WORKSPACE)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    folder = next(tmp_path.glob('land-*'))
    summary = json.loads((folder / 'report.json').read_text())['summary']
    assert summary['landing_error_m'] < 0.05 and 4.0 < summary['time_s'] < 30.0
    phases = summary['phases']
    start, end = next(t for t, p in phases if p != 'idle'), phases[-1][0]
    seconds = [float(line.split()[1].strip('[]')) for line in (folder / 'sim.log').read_text().splitlines()
               if line.startswith('[INFO]')]
    assert seconds[-1] - seconds[0] > 2 * (end - start)  # the simulator's log lines are on the wall clock


def test_a_node_killed_mid_run_stops_everything_with_a_report(tmp_path, domain_id):
    land = subprocess.Popen([installed('landing_bringup', 'land'), '--timeout', '60', '--runs-dir', str(tmp_path),
                             '--domain-id', str(domain_id), '--no-plots'], stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, cwd=WORKSPACE)
    seen, children = [], []
    try:
        for line in land.stdout:
            seen.append(line)
            if ' approach ' in line or ' align ' in line:
                break
        children = _children(land.pid)
        victims = [pid for pid, cmd in children if 'landing_ekf_node' in cmd]
        assert victims, ''.join(seen) + str(children)
        os.kill(victims[0], signal.SIGKILL)
        output = ''.join(seen) + land.communicate(timeout=60)[0]
    finally:
        if land.poll() is None:
            land.kill()
        for pid, _ in children + _children(land.pid):  # the graph's processes have sessions of their own
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
    assert land.returncode == 3, output
    assert 'landing_ekf exited with code -9' in output
    summary = json.loads(next(tmp_path.glob('land-*/report.json')).read_text())['summary']
    assert summary['exit_code'] == 3 and 'a node died' in summary['outcome']
    time.sleep(0.5)
    assert not any(_alive(pid) for pid, _ in children), children
