"""Scenario disturbances: parsed and validated by name, and felt by the emulated drone on its flight clock."""
import socket
import time
from pathlib import Path

import numpy as np
import pytest
from ardrone_driver.at_commands import CommandSequencer
from landing_common.testing import wait_until

from ardrone_sim.disturbances import DisturbanceError, Disturbances, Dropout, Gust, Occlusion
from ardrone_sim.emulator import DroneEmulator, EmulatorConfig
from ardrone_sim.motion import MotionModel
from ardrone_sim.scenario import load_scenario
from ardrone_driver.state_bits import StateBit

CONFIG = Path(__file__).resolve().parents[3] / 'config' / 'sim'


def test_the_shipped_scenarios_load_with_their_disturbances():
    for path in sorted(CONFIG.glob('*.yaml')):
        load_scenario(path).disturbances()
    gusty = load_scenario(CONFIG / 'paper_disturbed.yaml').disturbances()
    assert gusty.gusts and gusty.occlusions and gusty.navdata_dropouts


@pytest.mark.parametrize('text, named', [
    ('gusts: [{at: 1, duration: 2, speed: [1, 0]}]', "gusts[0]: unknown key 'speed'"),
    ('gusts: [{at: 1, duration: 2, velocity: [1]}]', 'gusts[0]: velocity'),
    ('occlusions: [{at: 1, duration: 2}, {at: -1, duration: 1}]', 'occlusions[1]: at'),
    ('occlusions: [{at: 1, duration: 2, camera: left}]', 'occlusions[0]: camera'),
    ('occlusions: [{at: 0, duration: 2, within: -1}]', 'occlusions[0]: within'),
    ('navdata_dropouts: {at: 1, duration: 2}', 'navdata_dropouts must be a list'),
    ('navdata_dropout: []', "unknown key 'navdata_dropout'"),
    ('video_fps: fast', 'video_fps must be a float'),
])
def test_bad_disturbances_are_named(refused, text, named):
    refused(text, named)


def test_windows_and_their_sum():
    d = Disturbances([Gust(1.0, 2.0, (0.5, 0.0)), Gust(2.0, 2.0, (0.0, -0.3))],
                     [Occlusion(1.0, 1.0, 'bottom')], [Dropout(5.0, 0.5)])
    assert np.allclose(d.wind(None), 0) and np.allclose(d.wind(0.5), 0)
    assert np.allclose(d.wind(2.5), (0.5, -0.3)) and np.allclose(d.wind(3.5), (0.0, -0.3))
    assert d.occluded(1, 1.5) and not d.occluded(0, 1.5) and not d.occluded(1, 2.0)
    assert d.navdata_lost(5.2) and not d.navdata_lost(5.5)


def test_an_occlusion_within_a_distance_starts_where_the_drone_first_comes_that_close():
    d = Disturbances([], [Occlusion(0.2, 0.5, 'front', within=2.0)], [])
    assert not d.occluded(0, 3.0, 2.5) and not d.occluded(0, 4.0, 2.1)
    assert not d.occluded(1, 5.0, 1.9)  # the bottom camera's frame still starts the window: 5.0 s
    assert not d.occluded(0, 5.1, 1.8) and d.occluded(0, 5.3, 1.7) and d.occluded(0, 5.6, 1.5)
    assert not d.occluded(1, 5.3, 1.7) and not d.occluded(0, 5.8, 1.2) and not d.occluded(0, 9.0, 2.2)


def test_a_gust_pushes_a_hovering_drone_downwind():
    model = MotionModel(start=(0.0, 0.0, 1.0), yaw=0.7)
    model.wind = np.array([0.0, 1.0])
    for _ in range(600):  # 3 s of hover in a 1 m/s wind along +y
        model.step(0.005, True, None)
    assert model.state.position[1] > 0.3 and abs(model.state.position[0]) < 0.1


@pytest.fixture
def disturbed():
    d = Disturbances([], [Occlusion(0.2, 0.4, 'front')], [Dropout(0.2, 0.4)])
    seen = []
    emulator = DroneEmulator(EmulatorConfig(at_port=0, navdata_port=0, video_port=0, video_fps=30.0,
                                            start=(0.0, 0.0, 1.0), disturbances=d),
                             frame_source=lambda channel, state, markers: seen.append((time.monotonic(), markers)))
    emulator.start()
    client = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    client.settimeout(0.05)
    yield emulator, client, seen
    client.close()
    emulator.stop()


def test_the_flight_clock_starts_at_the_first_progressive_pcmd_and_drives_dropouts_and_occlusions(disturbed):
    emulator, client, seen = disturbed
    video = socket.create_connection(('127.0.0.1', emulator.ports[2]))
    client.sendto(b'\x01\x00\x00\x00', ('127.0.0.1', emulator.ports[1]))
    s = CommandSequencer()
    client.sendto(s.config('general:navdata_demo', 'FALSE', None).encode(), ('127.0.0.1', emulator.ports[0]))
    # a stream of navdata before any movement command: no flight clock, so none of the dropouts yet
    assert wait_until(lambda: emulator.stats['at_datagrams'] >= 1 and emulator.stats['navdata_sent'] >= 30, 10.0)
    assert emulator.flight_time() is None and emulator.stats['navdata_dropped'] == 0
    client.sendto(s.pcmd(0.0, 0.0, 0.0, 0.0, hover=False).encode(), ('127.0.0.1', emulator.ports[0]))
    assert wait_until(lambda: emulator.flight_start is not None, 5.0)
    start = emulator.flight_start
    arrivals = []
    end = time.monotonic() + 1.0
    while time.monotonic() < end:
        try:
            client.recvfrom(4096)
            arrivals.append(time.monotonic() - start)
        except socket.timeout:
            pass
    video.close()
    gap = [t for t in arrivals if 0.22 < t < 0.58]
    assert not gap and len(arrivals) > 100 and emulator.stats['navdata_dropped'] > 50
    hidden = [t - start for t, markers in seen if not markers]
    assert hidden and all(0.19 < t < 0.61 for t in hidden)
    assert any(markers for t, markers in seen if t - start > 0.65)


def test_a_link_drop_starts_where_the_scenario_puts_it():

    d = Disturbances.parse([], [], [], [{'at': 0.5, 'duration': 2.0, 'within': 0.2, 'below': 0.5}],
                           [{'at': 1.0, 'duration': 1.5}])
    assert not d.link_down(3.0, 1.0, 0.4) and not d.link_down(3.1, 0.1, 0.7)  # too far, then too high
    assert not d.link_down(4.0, 0.1, 0.45)                                      # there: 0.5 s to go
    assert d.link_down(4.5, 0.3, 0.8) and d.link_down(6.4, 2.0, 1.0) and not d.link_down(6.5, 0.1, 0.4)
    assert d.video_held_until(0.9) is None and d.video_held_until(1.2) == 2.5


@pytest.mark.parametrize('entry, said', [({'at': 1, 'duration': 1, 'below': -1}, 'below must be a distance'),
                                         ({'at': 1, 'duration': 1, 'camera': 'front'}, 'unknown key')])
def test_bad_link_drops_are_refused_by_name(entry, said):

    with pytest.raises(DisturbanceError, match=said) as error:
        Disturbances.parse([], [], [], [entry])
    assert 'link_drops[0]' in str(error.value)


def test_a_link_drop_takes_the_commands_the_navdata_and_the_video_and_the_drone_hovers_on_by_itself():
    """Driven on its own clock, as lockstep drives it: a drop from 1 s to 4 s of flight."""
    now = [0.0]
    d = Disturbances.parse([], [], [], [{'at': 1.0, 'duration': 3.0}])
    emulator = DroneEmulator(EmulatorConfig(start=(0.0, 0.0, 1.0), disturbances=d),
                             frame_source=lambda channel, state, markers: None)
    emulator.clock = lambda: now[0]
    emulator.last_command_time = 0.0
    s = CommandSequencer()

    def fly_to(t: float, forward: bool = False) -> None:
        while now[0] < t - 1e-9:
            if forward and round(now[0] / 0.005) % 6 == 0:
                emulator.datagram(s.pcmd(0.0, -0.5, 0.0, 0.0, hover=False).encode())
            emulator.physics_step(0.005)
            now[0] += 0.005

    fly_to(0.9, forward=True)                            # flying forward on commands every 30 ms
    assert emulator.navdata_packet() is not None and emulator.shoot(0.1)[1] is not None
    fly_to(1.0, forward=True)
    applied = emulator.stats['at_PCMD']
    fly_to(1.5, forward=True)
    assert emulator.stats['at_PCMD'] == applied and emulator.stats['at_datagrams_lost'] > 10
    assert emulator.navdata_packet() is None and emulator.shoot(0.1)[1] is None
    fly_to(3.9)                                          # the last command was flown 0.5 s, then hover
    assert emulator.state_bits & StateBit.COM_WATCHDOG and emulator.model.state.mode != 'landed'
    assert np.linalg.norm(emulator.model.state.velocity[:2]) < 0.05 and emulator.model.state.position[2] > 0.8
    fly_to(4.2, forward=True)
    assert emulator.stats['at_PCMD'] > applied and emulator.navdata_packet() is not None
