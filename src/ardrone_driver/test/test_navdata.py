"""The navdata decoder against the real captures and the values their README gives."""
import math

import pytest

from ardrone_driver.navdata import NavdataError, Sequencer, decode, time_ms


def _read(captures, name):
    return (captures / name).read_bytes()


def test_full_landed_capture(captures):
    p = decode(_read(captures, 'navdata_full_landed.bin'))
    assert (p.state, p.sequence, p.vision_defined, p.checksum) == (0x4f8000d0, 300711, 1, 46179)
    demo = p.options['demo']
    assert demo['ctrl_state'] >> 16 == 2 and p.ctrl_state == 'landed'
    assert demo['vbat_flying_percentage'] == 50
    assert (demo['theta'], demo['phi'], demo['psi'], demo['altitude']) == (2974, 550, 1933, 0)
    assert math.isclose(demo['vx'], 0.0585, abs_tol=1e-4) and math.isclose(demo['vy'], -0.8818, abs_tol=1e-4)
    assert demo['vz'] == 0
    assert time_ms(p.options['time']['time']) == pytest.approx(362979.125)
    assert p.options['raw_measures']['vbat_raw'] == 11686
    assert p.options['phys_measures']['phys_accs'] == pytest.approx([80.297, -33.319, -942.528], abs=1e-3)
    assert p.options['phys_measures']['phys_gyros'] == pytest.approx([-0.11236, 0.06872, 0.06201], abs=1e-5)
    assert p.options['altitude']['altitude_raw'] == 243
    assert p.options['pressure_raw']['pression_meas'] == 101586
    assert {'vision_detect', 'magneto', 'wifi'} <= set(p.options)
    # Options without a decoder of their own (tags 4..27 but those above) are kept raw, by tag.
    assert {4, 5, 27} <= {k for k in p.options if isinstance(k, int)}


def test_original_capture_and_a_flipped_byte(captures):
    data = _read(captures, 'navdata_full_original.bin')
    p = decode(data)
    assert (p.state, p.sequence, p.options['demo']['vbat_flying_percentage'], p.checksum) == (1333788880, 300711,
                                                                                              50, 36358)
    broken = bytearray(data)
    broken[20] += 1
    with pytest.raises(NavdataError, match='computed 36359, stored 36358'):
        decode(bytes(broken))


def test_demo_in_flight(captures):
    p = decode(_read(captures, 'navdata_demo_inflight.bin'))
    assert (p.state, p.sequence, p.checksum) == (0x0f8004f5, 6069, 9187)
    assert p.bit('fly') and p.bit('navdata_demo') and p.ctrl_state == 'flying'
    demo = p.options['demo']
    assert (demo['vbat_flying_percentage'], demo['theta'], demo['phi'], demo['psi']) == (76, -92, -440, 14668)
    assert demo['altitude'] == 534
    assert (demo['vx'], demo['vy'], demo['vz']) == pytest.approx((268.48, -195.25, 0.0), abs=0.01)
    assert set(p.options) == {'demo', 'vision_detect'}


def test_bootstrap(captures):
    p = decode(_read(captures, 'navdata_bootstrap.bin'))
    assert (p.state, p.sequence, p.vision_defined, p.checksum) == (0xcfca0854, 1, 0, 944)
    assert p.bit('navdata_bootstrap') and p.bit('com_watchdog') and p.bit('emergency') and not p.options


@pytest.mark.parametrize('name, reason', [
    ('bad_checksum_demo_a.bin', 'checksum mismatch'),
    ('bad_checksum_demo_b.bin', 'checksum mismatch'),
    ('bad_checksum_state_only.bin', 'checksum mismatch'),
    ('truncated_option.bin', 'claims 328 bytes, only 46 left'),
])
def test_bad_captures_are_rejected_with_a_reason(captures, name, reason):
    with pytest.raises(NavdataError, match=reason):
        decode(_read(captures, name))


def test_bad_state_only_capture_still_shows_its_header(captures):
    data = _read(captures, 'bad_checksum_state_only.bin')
    assert int.from_bytes(data[4:8], 'little') == 0x4f8004d0 and int.from_bytes(data[8:12], 'little') == 28467


@pytest.mark.parametrize('data, reason', [
    (b'', 'shorter than a header'),
    (b'\x00' * 24, 'header 0x00000000'),
    (bytes.fromhex('88776655') + bytes(12) + bytes.fromhex('0000 0200') + bytes(8), 'size 2 < 4'),
    (bytes.fromhex('88776655') + bytes(12) + bytes.fromhex('0000 0800') + bytes(4), 'no checksum option'),
])
def test_malformed_datagrams(data, reason):
    with pytest.raises(NavdataError, match=reason):
        decode(data)


def test_sequence_rule_and_com_watchdog(captures):
    p = decode(_read(captures, 'navdata_demo_inflight.bin'))
    seq = Sequencer()
    assert seq.accept(p) and not seq.accept(p) and seq.out_of_order == 1
    restarted = decode(_read(captures, 'navdata_bootstrap.bin'))  # com watchdog set, sequence 1
    assert seq.accept(restarted) and seq.last == 1 and seq.missing == 0  # a restart skips nothing
    later = decode(_read(captures, 'navdata_demo_inflight.bin'))
    assert seq.accept(later) and seq.missing == later.sequence - 2  # the numbers between 1 and it: lost
