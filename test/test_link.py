"""A Wi-Fi link that drops, through the whole graph and in lockstep: a short drop is ridden out and the landing goes
on, a long one ends on the ground (the land command is kept up until the link returns), and when the drone never says
it has landed, land says so plainly and exits 4; a second Ctrl-C gives up waiting at once."""
import json
import math
import os
import signal
import subprocess
import time
from pathlib import Path

import pytest
from conftest import WORKSPACE, installed
from landing_common.testing import wait_until
from test_landing_e2e import _children

INDOOR = (Path(WORKSPACE) / 'config' / 'sim' / 'indoor.yaml').read_text()


def _scenario(tmp_path, drop: str) -> Path:
    path = tmp_path / 'drop.yaml'
    path.write_text(INDOOR + f'\nlink_drops: [{drop}]\n')
    return path


def _land(tmp_path, domain_id, scenario, *extra) -> subprocess.Popen:
    return subprocess.Popen([installed('landing_bringup', 'land'), '--scenario', str(scenario), '--runs-dir',
                             str(tmp_path), '--domain-id', str(domain_id), '--no-plots', *extra],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, cwd=WORKSPACE)


def _finish(land: subprocess.Popen, timeout: float) -> str:
    """land's whole output once it has exited (killed, with its graph, if it has not within timeout)."""
    children = _children(land.pid)
    try:
        return land.communicate(timeout=timeout)[0]
    finally:
        if land.poll() is None:
            land.kill()
        for pid, _ in children:  # the graph's processes have sessions of their own
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass


def _summary(tmp_path) -> dict:
    return json.loads(next(tmp_path.glob('*-*/report.json')).read_text())['summary']


def test_a_link_lost_for_good_leaves_land_saying_the_drone_may_still_be_flying(tmp_path, domain_id):
    """The link goes 2 s into the flight and never comes back: the controller hovers 5 s, aborts, land keeps
    sending the land command for --land-wait s, then says plainly that the drone may still be flying, exit 4."""
    land = _land(tmp_path, domain_id, _scenario(tmp_path, '{at: 2.0, duration: 1000.0}'), '--land-wait', '3')
    output = _finish(land, 150)
    assert land.returncode == 4, output[-3000:]
    assert 'landing the drone where it is' in output and 'THE DRONE MAY STILL BE FLYING' in output, output[-3000:]
    summary = _summary(tmp_path)
    assert summary['exit_code'] == 4 and 'the drone may still be flying' in summary['outcome']
    events = [text for _, text in summary['events']]
    assert any(text.startswith('link lost in the ') for text in events), events
    assert any('drone disconnected for more than 5 s' in text for text in events), events


def test_a_drop_longer_than_the_bound_aborts_and_the_drone_lands_when_the_link_returns(tmp_path, domain_id):
    """8 s without the link from 3 s into the flight: an abort after 5 s, the land command kept up, and the drone
    lands where it is as soon as the link is back; land exits 1 having seen it landed."""
    land = _land(tmp_path, domain_id, _scenario(tmp_path, '{at: 3.0, duration: 8.0}'), '--quiet')
    output = _finish(land, 150)
    assert land.returncode == 1, output[-3000:]
    assert 'aborted, then landed in place' in output, output[-3000:]
    summary = _summary(tmp_path)
    assert not summary['unsafe'], summary['unsafe']
    driver = next(tmp_path.glob('land-*/driver.log')).read_text()
    assert 'link lost: no navdata' in driver and 'link back after' in driver


def test_a_second_ctrl_c_stops_waiting_for_the_landing_at_once(tmp_path, domain_id):
    """Ctrl-C while the link is gone: land asks the drone to land and waits; a second Ctrl-C ends the wait at once,
    with the warning, exit 130."""
    land = _land(tmp_path, domain_id, _scenario(tmp_path, '{at: 1.0, duration: 1000.0}'))
    seen = []
    try:
        for line in land.stdout:
            seen.append(line)
            if ' approach ' in line or ' align ' in line:
                break
        log = next(tmp_path.glob('land-*')) / 'landing_controller.log'
        assert wait_until(lambda: 'link lost' in (log.read_text() if log.exists() else ''), 60.0, poll=0.2)
        land.send_signal(signal.SIGINT)
        for line in land.stdout:
            seen.append(line)
            if 'landing the drone where it is' in line:
                break
        asked = time.monotonic()
        land.send_signal(signal.SIGINT)
        output = ''.join(seen) + _finish(land, 30)
    finally:
        if land.poll() is None:
            _finish(land, 1)
    assert land.returncode == 130, output[-3000:]
    assert time.monotonic() - asked < 10.0 and 'THE DRONE MAY STILL BE FLYING' in output, output[-3000:]


@pytest.mark.parametrize('phase, drop', [('align', '{at: 0.0, duration: 3.0, within: 0.6}'),
                                         ('descend', '{at: 0.0, duration: 3.0, within: 0.1, below: 0.6}')])
def test_a_3_s_drop_is_ridden_out_and_the_landing_resumes_within_5_cm(tmp_path, phase, drop):
    """In lockstep (the same landing under any load), the indoor room and camera: the link gone 3 s both ways in the
    align or the descent; the drone hovers, the landing resumes where it is (a descent aligns again) and lands."""
    run = subprocess.run([installed('landing_bringup', 'land'), '--lockstep', '--scenario',
                          str(_scenario(tmp_path, drop)), '--timeout', '90', '--runs-dir', str(tmp_path),
                          '--no-plots', '--quiet'], capture_output=True, text=True, timeout=600, cwd=WORKSPACE)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    report = json.loads(next(tmp_path.glob('lockstep-*/report.json')).read_text())
    summary = report['summary']
    assert summary['landing_error_m'] < 0.05 and not summary['unsafe'], summary
    events = [text for _, text in summary['events']]
    lost = next(text for text in events if text.startswith('link lost in the '))
    assert lost.startswith(f'link lost in the {phase}'), events
    assert any(text.startswith('link back after ') for text in events), events
    dropped_at = report['counters']['emulator']['link_dropped_at']
    truth = [r for r in report['series']['truth'] if dropped_at < r[0] < dropped_at + 3.0]
    assert max(math.hypot(r[1], r[2]) for r in truth) < 1.0  # it hovered near where the link went
