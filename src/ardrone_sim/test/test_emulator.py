"""The emulated drone's side of the protocol, driven by raw AT datagrams over loopback (no driver involved)."""
import math
import socket
import time

import numpy as np
import pytest
from ardrone_driver.at_commands import CommandSequencer, session_ids
from ardrone_driver.navdata import decode

from ardrone_sim.emulator import BOOTSTRAP, COM_WATCHDOG, COMMAND_ACK, DroneEmulator, EmulatorConfig
from ardrone_sim.motion import MotionModel


@pytest.fixture
def drone():
    emulator = DroneEmulator(EmulatorConfig(at_port=0, navdata_port=0, video_port=0)).start()
    client = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    client.settimeout(1.0)
    yield emulator, client
    client.close()
    emulator.stop()


def _send(emulator, client, *commands):
    client.sendto(''.join(commands).encode(), ('127.0.0.1', emulator.ports[0]))
    time.sleep(0.05)


def _navdata(emulator, client):
    client.sendto(b'\x01\x00\x00\x00', ('127.0.0.1', emulator.ports[1]))
    return decode(client.recvfrom(4096)[0])


def test_bootstrap_until_navdata_demo_then_demo_packets(drone):
    emulator, client = drone
    first = _navdata(emulator, client)
    assert first.state & BOOTSTRAP and not first.options
    s = CommandSequencer()
    _send(emulator, client, s.config('general:navdata_demo', 'TRUE', None))
    assert emulator.state_bits & COMMAND_ACK
    _send(emulator, client, s.ctrl(5))
    assert not emulator.state_bits & COMMAND_ACK
    packet = _navdata(emulator, client)
    while packet.state & BOOTSTRAP:
        packet = decode(client.recvfrom(4096)[0])
    assert packet.ctrl_state == 'landed' and packet.options['demo']['vbat_flying_percentage'] == 90


def test_sequence_rule_ref_transitions_and_emergency(drone):
    emulator, client = drone
    s = CommandSequencer()
    _send(emulator, client, s.ref(True))
    assert emulator.takeoff_bit
    _send(emulator, client, 'AT*REF=5,290717696\r')
    assert emulator.stats['at_out_of_sequence'] == 0
    _send(emulator, client, 'AT*REF=3,290718208\r')  # not above 5: ignored
    assert emulator.stats['at_out_of_sequence'] == 1 and not emulator.takeoff_bit
    _send(emulator, client, 'AT*REF=1,290717696\r')  # seq 1 restarts the count: accepted
    assert emulator.last_sequence == 1
    _send(emulator, client, 'AT*REF=2,290717952\r')  # emergency bit edge
    assert emulator.model.state.mode == 'emergency'
    _send(emulator, client, 'AT*REF=3,290717696\r', 'AT*REF=4,290717952\r')  # a second edge leaves it (on ground)
    assert emulator.model.state.mode == 'landed'


def test_session_keys_need_config_ids(drone):
    emulator, client = drone
    s = CommandSequencer()
    _send(emulator, client, s.config('video:video_channel', '1', None))
    assert emulator.settings['video:video_channel'] == '0' and emulator.stats['config_without_session'] == 1
    _send(emulator, client, s.config('video:video_channel', '1', session_ids(session=9)))
    assert emulator.settings['video:video_channel'] == '1'


def test_command_watchdog_sets_com_watchdog_and_comwdg_clears_it(drone):
    emulator, client = drone
    s = CommandSequencer()
    _send(emulator, client, s.ref(False))
    time.sleep(2.2)
    assert emulator.state_bits & COM_WATCHDOG
    _send(emulator, client, s.comwdg())
    assert not emulator.state_bits & COM_WATCHDOG


def test_motion_model_terminal_speed_climb_and_touchdown():
    model = MotionModel(start=(0.0, 0.0, 1.0))
    for _ in range(2000):  # 10 s at full forward pitch
        model.step(0.005, True, (1, 0.0, -1.0, 0.0, 0.0))
    speed = model.body_velocity()[0]
    assert speed == pytest.approx(9.80665 / 0.58 * math.sin(0.21), rel=0.02)  # c2 sin(12 deg): about 3.5 m/s
    for _ in range(1000):
        model.step(0.005, True, None)  # hover brakes
    assert abs(model.body_velocity()[0]) < 0.2
    for _ in range(2000):
        model.step(0.005, False, None)  # land
    assert model.state.mode == 'landed' and model.state.position[2] == 0.0


def test_a_frame_source_that_fails_loses_that_frame_not_the_stream():
    calls = []

    def source(channel, state, markers=True):
        calls.append(channel)
        if len(calls) == 2:
            raise MemoryError('a kernel of 10^5 px')
        return np.full((36, 64, 3), 128, np.uint8)

    emulator = DroneEmulator(EmulatorConfig(at_port=0, navdata_port=0, video_port=0, video_fps=30.0),
                             frame_source=source).start()
    try:
        video = socket.create_connection(('127.0.0.1', emulator.ports[2]), timeout=5.0)
        received, end = b'', time.monotonic() + 10.0
        while received.count(b'PaVE') < 5 and time.monotonic() < end:
            received += video.recv(65536)
        video.close()
        assert received.count(b'PaVE') >= 5
        assert emulator.stats['video_frame_errors'] == 1 and 'MemoryError' in emulator.last_frame_error
    finally:
        emulator.stop()
