"""The emulated drone's side of the protocol, driven by raw AT datagrams over loopback (no driver involved)."""
import math
import socket
import struct
import time
from pathlib import Path

import numpy as np
import pytest
from ardrone_driver.at_commands import CommandSequencer, session_ids
from ardrone_driver.navdata import decode, encode

from ardrone_driver.state_bits import StateBit
from landing_common.testing import wait_until

from ardrone_sim.emulator import DroneEmulator, EmulatorConfig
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
    """The commands in one datagram, returning once the emulator has applied them."""
    before = emulator.stats['at_datagrams']
    client.sendto(''.join(commands).encode(), ('127.0.0.1', emulator.ports[0]))
    assert wait_until(lambda: emulator.stats['at_datagrams'] > before, 5.0)


def _navdata(emulator, client):
    client.sendto(b'\x01\x00\x00\x00', ('127.0.0.1', emulator.ports[1]))
    return decode(client.recvfrom(4096)[0])


FIXTURES = Path(__file__).resolve().parents[3] / 'test' / 'fixtures' / 'ardrone'  # real drones' bytes


def _framing(data: bytes) -> tuple[int, int, list[tuple[int, int]]]:
    """(header, state word, [(tag, size)] of each option up to the checksum) of a navdata datagram, walked here
    by the protocol's framing alone (not by the driver's decoder, which the emulator shares)."""
    header, state, _, _ = struct.unpack_from('<IIII', data)
    options, at = [], 16
    while at + 4 <= len(data):
        tag, size = struct.unpack_from('<HH', data, at)
        options.append((tag, size))
        if tag == 0xFFFF or size < 4:
            break
        at += size
    return header, state, options


def test_the_navdata_encoder_rebuilds_real_captures_byte_for_byte():
    """The encoder the emulated drone sends with, against bytes real drones sent: their decoded values encode back
    to the very same datagram (the demo option in flight with vision_detect; the bootstrap packet)."""
    for name in ('navdata_demo_inflight.bin', 'navdata_bootstrap.bin'):
        real = (FIXTURES / name).read_bytes()
        packet = decode(real)
        assert encode(packet.state, packet.sequence, packet.vision_defined, packet.options) == real, name


def test_the_emulated_drone_frames_its_navdata_as_real_drones_do(drone):
    """Bootstrap, demo and full packets with the header, option sizes and checksum option of the captures."""
    emulator, _ = drone
    boot, real_boot = emulator.packet(full=False), (FIXTURES / 'navdata_bootstrap.bin').read_bytes()
    assert len(boot) == len(real_boot) == 24
    (header, state, options), (real_header, real_state, real_options) = _framing(boot), _framing(real_boot)
    assert header == real_header and options == real_options == [(0xFFFF, 8)]
    assert state & real_state & StateBit.NAVDATA_BOOTSTRAP
    emulator.configured = True
    demo = _framing(emulator.packet(full=False))
    real_demo = _framing((FIXTURES / 'navdata_demo_inflight.bin').read_bytes())
    assert demo[2][0] == real_demo[2][0] == (0, 148) and demo[2][-1] == (0xFFFF, 8)
    assert demo[1] & real_demo[1] & StateBit.NAVDATA_DEMO
    full = _framing(emulator.packet(full=True))
    real_sizes = dict(_framing((FIXTURES / 'navdata_full_landed.bin').read_bytes())[2])
    assert not full[1] & StateBit.NAVDATA_DEMO and len(full[2]) > 3
    assert all(real_sizes[tag] == size for tag, size in full[2]), (full[2], real_sizes)


def test_bootstrap_until_navdata_demo_then_demo_packets(drone):
    emulator, client = drone
    first = _navdata(emulator, client)
    assert first.state & StateBit.NAVDATA_BOOTSTRAP and not first.options
    s = CommandSequencer()
    _send(emulator, client, s.config('general:navdata_demo', 'TRUE', None))
    assert emulator.state_bits & StateBit.COMMAND_ACK
    _send(emulator, client, s.ctrl(5))
    assert not emulator.state_bits & StateBit.COMMAND_ACK
    packet = _navdata(emulator, client)
    while packet.state & StateBit.NAVDATA_BOOTSTRAP:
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
    assert wait_until(lambda: emulator.model.state.position[2] <= 0.0, 5.0)  # the motors cut: down it falls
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
    sent = time.monotonic()
    assert wait_until(lambda: emulator.state_bits & StateBit.COM_WATCHDOG, 10.0)
    assert time.monotonic() - sent > 1.9  # not before the drone's 2 s without a command
    _send(emulator, client, s.comwdg())
    assert not emulator.state_bits & StateBit.COM_WATCHDOG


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
