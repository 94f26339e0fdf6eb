"""The driver's per-tick logic: hover on silence, no unasked landing or take-off, emergency edge, config after ACK."""
import pytest

from ardrone_driver.at_commands import REF_BASE, REF_EMERGENCY, REF_TAKEOFF
from ardrone_driver.control import Controller
from ardrone_driver.state_bits import StateBit
from ardrone_driver.conversions import HOVER, Pcmd, pcmd_from_twist
from ardrone_driver.navdata import Navdata


def _nav(state: int, seq: int = 1) -> Navdata:
    return Navdata(state, seq, 0)


def _refs(commands):
    return [int(c.split(',')[1]) for c in commands if c.startswith('AT*REF=')]


def test_no_ref_before_the_drone_state_is_known_then_it_is_adopted():
    c = Controller(None)
    assert _refs(c.tick(0.0)) == []                      # unknown: neither land nor take off
    c.on_navdata(_nav(StateBit.FLY), 0.01)                    # the drone is already flying
    assert _refs(c.tick(0.03)) == [REF_BASE | REF_TAKEOFF]
    c.land()
    assert _refs(c.tick(0.06)) == [REF_BASE]


def test_reconnect_adopts_the_drone_state_unless_asked_during_the_gap():
    c = Controller(None)
    c.on_navdata(_nav(StateBit.FLY), 0.0)
    c.tick(0.03)
    c.tick(1.5)                                           # navdata silent for more than 1 s
    assert not c.link.connected and c.link.gaps == 1
    c.on_navdata(_nav(0, 2), 1.6)                         # back, and the drone has landed by itself
    assert _refs(c.tick(1.63)) == [REF_BASE]              # so no take-off is sent on its own
    c.tick(3.0)
    c.takeoff()                                           # asked while disconnected
    c.on_navdata(_nav(0, 3), 3.1)
    assert _refs(c.tick(3.13)) == [REF_BASE | REF_TAKEOFF]


def test_commands_time_out_to_hover():
    c = Controller(None, command_timeout=0.5)
    c.on_navdata(_nav(StateBit.FLY), 0.0)
    c.set_command(Pcmd(0.1, -0.2, 0.3, -0.4, False), 0.0)
    assert any(x.startswith('AT*PCMD=') and ',1,' in x for x in c.tick(0.1))
    out = c.tick(0.7)
    assert [x.split('=')[1].split(',', 1)[1] for x in out if x.startswith('AT*PCMD=')] == ['0,0,0,0,0\r']
    assert c.timeouts == 1


def test_emergency_is_sent_until_the_bit_flips():
    c = Controller(None)
    c.on_navdata(_nav(StateBit.FLY), 0.0)
    c.emergency(0.0)
    assert _refs(c.tick(0.03)) == [REF_BASE | REF_TAKEOFF | REF_EMERGENCY]
    assert _refs(c.tick(0.06)) == [REF_BASE | REF_TAKEOFF | REF_EMERGENCY]
    c.on_navdata(_nav(StateBit.EMERGENCY, 2), 0.07)
    assert _refs(c.tick(0.09)) == [REF_BASE | REF_TAKEOFF]


def test_com_watchdog_gets_comwdg_and_configs_wait_for_the_link():
    c = Controller(None)
    c.configs.put('general:navdata_demo', False)
    assert not any('CONFIG' in x for x in c.tick(0.0))     # nothing configured before navdata
    c.on_navdata(_nav(StateBit.COM_WATCHDOG), 0.01)
    out = c.tick(0.03)
    assert out[0].startswith('AT*COMWDG=') and any(x.startswith('AT*CONFIG=') for x in out)
    seqs = [int(x.split('=')[1].split(',')[0].rstrip('\r')) for x in out]
    assert seqs == sorted(seqs) and len(set(seqs)) == len(seqs)


def test_cmd_vel_mapping_signs_units_and_bad_values():
    assert pcmd_from_twist(0, 0, 0, 0, 0, 0) is HOVER
    p = pcmd_from_twist(0.5, 0.25, -0.3, 0, 0, 0.8)
    assert (p.roll, p.pitch, p.gaz, p.yaw, p.hover) == (-0.25, -0.5, -0.3, -0.8, False)
    assert pcmd_from_twist(3.0, 0, 0, 0, 0, 0).pitch == -1.0
    with pytest.raises(ValueError, match='NaN or inf'):
        pcmd_from_twist(float('nan'), 0, 0, 0, 0, 0)


def _pcmds(commands):
    return [c.split('=')[1].split(',', 1)[1] for c in commands if c.startswith('AT*PCMD=')]


def test_nothing_stale_is_flown_while_the_link_is_down_nor_when_it_comes_back():
    c = Controller(None, command_timeout=5.0)
    c.on_navdata(_nav(StateBit.FLY), 0.0)
    c.set_command(Pcmd(0.1, -0.2, 0.3, -0.4, False), 0.0)
    assert _pcmds(c.tick(0.03)) != ['0,0,0,0,0\r']
    c.set_command(Pcmd(0.1, -0.2, 0.3, -0.4, False), 1.0)  # the controller goes on commanding into the dead link
    assert _pcmds(c.tick(1.5)) == ['0,0,0,0,0\r'] and not c.link.connected   # navdata silent for 1.5 s: hover
    c.on_navdata(_nav(StateBit.FLY, 2), 3.2)
    assert c.link.connected and c.link.last_gap == pytest.approx(3.2) and c.link.back_at == 3.2
    assert _pcmds(c.tick(3.23)) == ['0,0,0,0,0\r']          # the command from before the return: still hover
    assert _refs(c.tick(3.26)) == [REF_BASE | REF_TAKEOFF]   # and the drone's own state adopted: it flies on
    c.set_command(Pcmd(0.1, -0.2, 0.3, -0.4, False), 3.3)
    assert _pcmds(c.tick(3.33)) != ['0,0,0,0,0\r']          # a new one is obeyed


def test_a_land_asked_while_the_link_is_down_is_sent_on_and_on_across_the_return():
    c = Controller(None)
    c.on_navdata(_nav(StateBit.FLY), 0.0)
    c.tick(1.5)
    c.land()
    assert _refs(c.tick(1.53)) == [REF_BASE]                 # into the dead link, every tick
    c.on_navdata(_nav(StateBit.FLY, 2), 4.0)                 # back, still flying: the land is not forgotten
    assert all(_refs(c.tick(4.0 + 0.03 * k)) == [REF_BASE] for k in range(1, 20))


def test_a_land_sent_just_before_the_link_was_declared_lost_is_not_cancelled_by_its_return():
    c = Controller(None)
    c.on_navdata(_nav(StateBit.FLY), 0.0)
    c.tick(0.5)
    c.land()                                                 # navdata silent 0.5 s: not yet declared lost
    c.tick(1.5)
    assert not c.link.connected
    c.on_navdata(_nav(StateBit.FLY, 2), 3.0)                 # back, still flying
    assert _refs(c.tick(3.03)) == [REF_BASE]
