"""What the driver sends in each 30 ms tick: always PCMD, REF once the drone's state is known, and the one-shot and
configuration commands that are due. Pure logic, driven by the clock and the navdata it is given; no sockets.

Safety rules: a command older than the timeout becomes hover (PCMD flag 0), and so does every command while navdata
is silent and until a movement command newer than its return arrives: nothing stale is flown on reconnect. REF
follows what was asked (take off, land); on start REF waits for the drone's own state and adopts it, and when navdata
comes back after a gap a take-off wish yields to a drone that has landed meanwhile: neither a landing nor a take-off
is ever sent that nobody asked for, and a land asked stands across the gap. Emergency is toggled only on request, by
sending bit 8 until the drone's emergency bit flips (or a second passes).
"""
from __future__ import annotations

from dataclasses import dataclass

from .at_commands import CommandSequencer, ConfigQueue
from .conversions import HOVER, Pcmd
from .navdata import Navdata
from .state_bits import StateBit



@dataclass
class LinkStatus:
    """What the driver knows of its link to the drone: connected, how many navdata gaps, the last packet's time,
    when the last gap began (its last packet) and ended, and how long it lasted."""
    connected: bool = False
    gaps: int = 0
    last_navdata: float | None = None
    lost_at: float | None = None
    back_at: float | None = None
    last_gap: float | None = None


class Controller:
    """Per-tick AT command logic of the driver."""

    def __init__(self, config_ids: tuple[str, str, str] | None, command_timeout: float = 0.5,
                 navdata_timeout: float = 1.0, emergency_timeout: float = 1.0,
                 initial_configs: list[tuple[str, object]] = ()):
        self.sequencer = CommandSequencer()
        self.configs = ConfigQueue(config_ids)
        self.initial_configs = list(initial_configs)
        self.command_timeout = command_timeout
        self.navdata_timeout = navdata_timeout
        self.emergency_timeout = emergency_timeout
        self.link = LinkStatus()
        self.state: int | None = None
        self.flying_wanted: bool | None = None
        self._asked_since_navdata = False
        self._pcmd = HOVER
        self._pcmd_time = -1e9
        self._once: list[str] = []
        self._emergency_from: tuple[bool, float] | None = None
        self.timeouts = 0

    # Inputs -------------------------------------------------------------------------------------------------------

    def on_navdata(self, packet: Navdata, now: float) -> None:
        """A navdata packet that passed the decoder and the sequence rule."""
        if not self.link.connected:
            self.link.connected = True
            if self.link.lost_at is not None:
                self.link.back_at, self.link.last_gap = now, now - self.link.lost_at
            self._adopt(bool(packet.state & StateBit.FLY))
        self._asked_since_navdata = False
        self.link.last_navdata = now
        self.state = packet.state
        if packet.state & StateBit.COMMAND_ACK:
            self.configs.acked(now)
        if packet.state & StateBit.COM_WATCHDOG:
            self._once.append('COMWDG')
        if packet.state & StateBit.NAVDATA_BOOTSTRAP and not self.configs.busy:
            for key, value in self.initial_configs:  # a drone that (re)started: configure it again
                self.configs.put(key, value)

    def _adopt(self, flying: bool) -> None:
        """Navdata is back (or here for the first time): what REF asks for from now on. Nothing asked yet: the
        drone's own state. A take-off asked before the gap, of a drone that has landed meanwhile (its battery, a
        restart): landed, no take-off nobody asked for now. A land asked, even before the gap, stands until the
        drone has landed: a land sent into a dead link is not forgotten when it comes back."""
        if self.flying_wanted is None or (self.flying_wanted and not flying and not self._asked_since_navdata):
            self.flying_wanted = flying

    def set_command(self, pcmd: Pcmd, now: float) -> None:
        """The movement command to send from now on."""
        self._pcmd, self._pcmd_time = pcmd, now

    def takeoff(self) -> None:
        """Ask to fly: REF with the take-off bit until the drone reports flying."""
        self.flying_wanted = True
        self._asked_since_navdata = True

    def land(self) -> None:
        """Ask to land: REF without the take-off bit."""
        self.flying_wanted = False
        self._asked_since_navdata = True

    def emergency(self, now: float) -> None:
        """Toggle the drone's emergency state (cut motors, or leave emergency)."""
        self._emergency_from = (bool((self.state or 0) & StateBit.EMERGENCY), now)

    def flat_trim(self) -> None:
        """Send one FTRIM at the next tick."""
        self._once.append('FTRIM')

    # Output -------------------------------------------------------------------------------------------------------

    def current_pcmd(self, now: float) -> Pcmd:
        """The command to send at now: the last one, or hover once it is older than command_timeout, while the link
        is down, and until a command newer than the link's return."""
        if now - self._pcmd_time > self.command_timeout or not self.link.connected or (
                self.link.back_at is not None and self._pcmd_time < self.link.back_at):
            return HOVER
        return self._pcmd

    def tick(self, now: float) -> list[str]:
        """The commands of this tick, in sending order."""
        self._check_link(now)
        s = self.sequencer
        out = [s.comwdg() if name == 'COMWDG' else s.ftrim() for name in dict.fromkeys(self._once)]
        self._once.clear()
        if self.flying_wanted is not None:
            out.append(s.ref(self.flying_wanted, emergency=self._emergency_due(now)))
        pcmd = self.current_pcmd(now)
        if pcmd is HOVER and self._pcmd is not HOVER and now - self._pcmd_time > self.command_timeout:
            self.timeouts += 1
            self._pcmd = HOVER
        out.append(s.pcmd(pcmd.roll, pcmd.pitch, pcmd.gaz, pcmd.yaw, pcmd.hover))
        if self.link.connected:
            out += self.configs.step(s, self.state, now)
        return out

    def _emergency_due(self, now: float) -> bool:
        if self._emergency_from is None:
            return False
        was, since = self._emergency_from
        if bool((self.state or 0) & StateBit.EMERGENCY) != was or now - since > self.emergency_timeout:
            self._emergency_from = None
            return False
        return True

    def _check_link(self, now: float) -> None:
        last = self.link.last_navdata
        if self.link.connected and (last is None or now - last > self.navdata_timeout):
            self.link.connected = False
            self.link.gaps += 1
            self.link.lost_at = last
