"""Whole simulated landings through the real graph, each node its own process, started by the orchestrator."""
import json
import os
import signal
import subprocess
import time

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
    assert (folder / 'xyz.png').stat().st_size > 10_000 and (folder / 'top_down.png').exists()
    for log in ('sim', 'driver', 'aruco_pose', 'landing_ekf', 'landing_controller'):
        assert (folder / f'{log}.log').exists()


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
