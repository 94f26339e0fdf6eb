"""AT commands against the protocol reference's golden values, datagram packing, and the config handshake."""
import pytest

from ardrone_driver.state_bits import StateBit
from ardrone_driver.at_commands import CommandSequencer, ConfigQueue, command, float_bits, pack, session_ids


@pytest.mark.parametrize('value, bits', [(-0.8, -1085485875), (0.5, 1056964608), (1.0, 1065353216),
                                         (-1.0, -1082130432), (0.0, 0)])
def test_floats_travel_as_their_int32_bits(value, bits):
    assert float_bits(value) == bits


def test_commands_and_sequence_numbers_from_one():
    s = CommandSequencer()
    assert s.ref(False) == 'AT*REF=1,290717696\r'
    assert s.ref(True) == 'AT*REF=2,290718208\r'
    assert s.ref(False, emergency=True) == 'AT*REF=3,290717952\r'
    assert s.pcmd(0.0, -0.8, 0.5, -1.0, hover=False) == 'AT*PCMD=4,1,0,-1085485875,1056964608,-1082130432\r'
    assert s.pcmd(0.3, 0.3, 0.3, 0.3, hover=True) == 'AT*PCMD=5,0,0,0,0,0\r'
    assert s.pcmd(2.0, -3.0, 0.0, 0.0, hover=False) == 'AT*PCMD=6,1,1065353216,-1082130432,0,0\r'  # clamped
    assert s.pcmd_mag(0.0, 0.0, 0.5, 0.0, hover=False) == 'AT*PCMD_MAG=7,1,0,0,1056964608,0,0,0\r'
    assert s.ftrim() == 'AT*FTRIM=8\r' and s.comwdg() == 'AT*COMWDG=9\r' and s.ctrl(5) == 'AT*CTRL=10,5,0\r'
    assert s.config('general:navdata_demo', 'FALSE', None) == 'AT*CONFIG=11,"general:navdata_demo","FALSE"\r'
    s.reset()
    assert s.ref(False).startswith('AT*REF=1,')
    assert command('CONFIG', 4, 'a:b', 'x"y') == 'AT*CONFIG=4,"a:b","xy"\r'


def test_multiconfig_ids_and_paired_commands():
    ids = session_ids('ardrone_landing', 'ardrone_landing', session=0xabc)
    assert ids[0] == '00000abc' and all(len(i) == 8 and i == i.lower() for i in ids)
    text = CommandSequencer().config('video:video_channel', '1', ids)
    assert text == ('AT*CONFIG_IDS=1,"00000abc","%s","%s"\rAT*CONFIG=2,"video:video_channel","1"\r' % ids[1:])


def test_datagrams_never_split_a_command_and_stay_under_1024_bytes():
    commands = [command('CONFIG', i, 'general:navdata_options', 'x' * 100) for i in range(1, 30)]
    datagrams = pack(commands)
    assert all(len(d) <= 1024 for d in datagrams) and len(datagrams) > 1
    assert b''.join(datagrams).decode() == ''.join(commands)
    assert all(d.endswith(b'\r') and d.startswith(b'AT*') for d in datagrams)


def test_config_handshake_waits_for_ack_clears_it_then_sends_the_next():
    s, q = CommandSequencer(), ConfigQueue(ids=None)
    q.put('general:navdata_demo', False)
    q.put('video:video_channel', 1)
    out = q.step(s, 0)
    assert out == ['AT*CONFIG=1,"general:navdata_demo","FALSE"\r']
    assert q.step(s, 0) == []                       # no ACK yet: nothing, and no blocking
    assert q.step(s, StateBit.COMMAND_ACK) == ['AT*CTRL=2,5,0\r']  # ACK: clear it
    q.step(s, StateBit.COMMAND_ACK)
    assert q.step(s, 0) == [] and q.done == ['general:navdata_demo']
    assert q.step(s, 0)[0].startswith('AT*CONFIG=') and 'video:video_channel' in q.queue[0].key


def test_unacknowledged_config_is_retried_then_dropped_and_counted():
    s, q = CommandSequencer(), ConfigQueue(ids=None, timeout_ticks=2, retries=1)
    q.put('control:outdoor', False)
    sent = [q.step(s, 0) for _ in range(8)]
    assert sum(1 for out in sent if out) == 2 and q.failed == ['control:outdoor'] and not q.busy


def test_a_configs_round_trip_runs_from_its_first_sending_to_the_navdata_that_acks_it():
    s, q = CommandSequencer(), ConfigQueue(ids=None, timeout_ticks=2, retries=1)
    q.put('video:video_channel', 1)
    q.step(s, 0, now=10.0)
    q.acked(10.034)  # the ACK bit in the navdata that arrived then
    q.acked(10.040)  # and still set in the next packets: counted once
    assert list(q.round_trips) == pytest.approx([0.034]) and q.measured == 1
    q.step(s, StateBit.COMMAND_ACK, now=10.05)
    q.step(s, 0, now=10.08)
    q.put('control:outdoor', False)
    q.step(s, 0, now=11.0)
    q.step(s, 0, now=11.03)
    q.step(s, 0, now=11.06)  # not acknowledged within 2 ticks: sent again, and that one is not timed
    q.acked(11.1)
    assert q.measured == 1
