"""The emulated drone's AT command side: the sequence rule (a command whose number is not above the last is ignored;
1 restarts), REF (take off, land, the emergency toggle), PCMD into the motion model, FTRIM, COMWDG, CONFIG with the
ACK bit and multiconfig sessions, CTRL 5. A mixin of DroneEmulator: it reads and sets the drone's command state
there (last_sequence, last_command_time, takeoff_bit, pcmd, flight_start, state_bits, settings, configured), under
its lock."""
from __future__ import annotations

import struct

from ardrone_driver.at_commands import REF_EMERGENCY, REF_TAKEOFF
from ardrone_driver.state_bits import StateBit

SESSION_KEYS = ('video:', 'general:navdata_options', 'control:', 'custom:')  # CONFIG keys that need a session


def _int_float(text: str) -> float:
    """A PCMD argument: the float whose bits the integer carries."""
    return struct.unpack('<f', struct.pack('<i', int(text)))[0]


class AtServer:
    """AT datagrams applied to the drone, as its firmware does."""

    def datagram(self, data: bytes) -> None:
        """One UDP datagram of AT commands, each applied in turn (then counted: a test can wait for it); one that the
        link loses (a link drop, or at random at at_loss) is counted as lost and never applied."""
        if not self.link_up() or (self.config.at_loss > 0.0 and self._link_rng.random() < self.config.at_loss):
            self.stats['at_datagrams_lost'] += 1
            self.stats['at_datagrams'] += 1
            return
        session_ok = False
        for text in data.decode('ascii', errors='replace').split('\r'):
            if text:
                session_ok = self._command(text, session_ok)
        self.stats['at_datagrams'] += 1

    def _command(self, text: str, session_ok: bool) -> bool:
        """Apply one AT command; returns whether a CONFIG_IDS opened a session for the CONFIG after it."""
        if not text.startswith('AT*') or '=' not in text:
            self.stats['at_malformed'] += 1
            return session_ok
        name, _, rest = text[3:].partition('=')
        args = rest.split(',')
        try:
            seq = int(args[0])
        except ValueError:
            self.stats['at_malformed'] += 1
            return session_ok
        with self.lock:
            if seq == 1:
                self.last_sequence = 0
            if seq <= self.last_sequence:
                self.stats['at_out_of_sequence'] += 1
                return session_ok
            self.last_sequence = seq
            self.last_command_time = self.clock()
            self.received.append(text)
            self.stats['at_' + name] += 1
            return self._apply(name, args[1:], session_ok)

    def _apply(self, name: str, args: list[str], session_ok: bool) -> bool:
        if name == 'REF':
            bits = int(args[0])
            self.takeoff_bit = bool(bits & REF_TAKEOFF)
            if bits & REF_EMERGENCY and not self._emergency_edge:
                if self.model.state.mode == 'emergency':
                    self.model.reset_emergency()
                else:
                    self.model.emergency()
            self._emergency_edge = bool(bits & REF_EMERGENCY)
        elif name in ('PCMD', 'PCMD_MAG'):
            flag = int(args[0])
            self.pcmd = (flag, *(_int_float(a) for a in args[1:5])) if flag & 1 else None
            if self.pcmd and self.flight_start is None:
                self.flight_start = self.clock()
        elif name == 'COMWDG':
            self.state_bits &= ~StateBit.COM_WATCHDOG
        elif name == 'CTRL' and args and args[0] == '5':
            self.state_bits &= ~StateBit.COMMAND_ACK
        elif name == 'CONFIG_IDS':
            return all(a.strip('"') for a in args[:3]) and args[0].strip('"') != '00000000'
        elif name == 'CONFIG' and len(args) >= 2:
            key, value = args[0].strip('"'), ','.join(args[1:]).strip('"')
            if key.startswith(SESSION_KEYS) and not session_ok:
                self.stats['config_without_session'] += 1
            else:
                self._configure(key, value)
            self.state_bits |= StateBit.COMMAND_ACK
        return False

    def _configure(self, key: str, value: str) -> None:
        self.settings[key] = value
        if key == 'general:navdata_demo':
            self.configured = True
            self.state_bits &= ~StateBit.NAVDATA_BOOTSTRAP
        limits = self.model.limits
        if key == 'control:euler_angle_max':
            limits.euler_angle_max = float(value)
        elif key == 'control:control_vz_max':
            limits.control_vz_max = float(value) / 1000.0
        elif key == 'control:control_yaw':
            limits.control_yaw = float(value)
        elif key == 'control:altitude_max':
            limits.altitude_max = float(value) / 1000.0
