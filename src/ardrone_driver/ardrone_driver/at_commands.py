"""AT commands to the AR.Drone 2.0 (UDP 5556): text commands with rising sequence numbers, packed one datagram per
control tick, and the configuration handshake as a queue that never blocks the control loop.

Floats travel as the int32 with the same IEEE-754 bits. Session, profile and application keys are honoured only
inside a multiconfig session, so each CONFIG goes out as CONFIG_IDS + CONFIG in one datagram.
"""
from __future__ import annotations

import os
import struct
import zlib
from collections import deque
from dataclasses import dataclass

from .state_bits import StateBit

REF_BASE = 290717696  # bits 18, 20, 22, 24 and 28: what the drone expects in every REF
REF_TAKEOFF = 1 << 9
REF_EMERGENCY = 1 << 8
MAX_DATAGRAM = 1024


def float_bits(value: float) -> int:
    """The int32 whose bits are the IEEE-754 single of value (how AT commands carry floats)."""
    return struct.unpack('<i', struct.pack('<f', value))[0]


def _argument(value) -> str:
    if isinstance(value, str):
        return '"' + value.replace('"', '') + '"'
    if isinstance(value, float):
        return str(float_bits(value))
    return str(int(value))


def command(name: str, sequence: int, *args) -> str:
    """One AT command: AT*NAME=seq[,arg...]<CR>."""
    return f'AT*{name}={sequence}' + ''.join(',' + _argument(a) for a in args) + '\r'


def session_ids(application: str = 'ardrone_landing', profile: str = 'ardrone_landing',
                session: int | None = None) -> tuple[str, str, str]:
    """Multiconfig ids as 8 lower-case hex digits: session (given or random, non-zero), profile, application."""
    if session is None:
        session = int.from_bytes(os.urandom(4), 'little') or 1
    return f'{session:08x}', f'{zlib.crc32(profile.encode()):08x}', f'{zlib.crc32((application + ":2.0").encode()):08x}'


class CommandSequencer:
    """Numbers commands from 1 and packs what is due in one tick into datagrams of at most 1024 bytes."""

    def __init__(self):
        self.sequence = 0

    def next(self) -> int:
        """The next sequence number (each AT command carries one, increasing)."""
        self.sequence += 1
        return self.sequence

    def reset(self) -> None:
        """A new client session: the drone accepts seq 1 again."""
        self.sequence = 0

    def ref(self, takeoff: bool, emergency: bool = False) -> str:
        """AT*REF: take off (or land) and the emergency toggle."""
        return command('REF', self.next(), REF_BASE | (REF_TAKEOFF if takeoff else 0) |
                       (REF_EMERGENCY if emergency else 0))

    def pcmd(self, roll: float, pitch: float, gaz: float, yaw: float, hover: bool) -> str:
        """PCMD: flag 0 = hover (the drone holds position itself), else the four fractions in [-1, 1]."""
        if hover:
            return command('PCMD', self.next(), 0, 0, 0, 0, 0)
        return command('PCMD', self.next(), 1, *(float(_clamp(v)) for v in (roll, pitch, gaz, yaw)))

    def pcmd_mag(self, roll: float, pitch: float, gaz: float, yaw: float, hover: bool) -> str:
        """AT*PCMD_MAG: the movement command with the magnetometer fields zero (hover, or progressive)."""
        if hover:
            return command('PCMD_MAG', self.next(), 0, 0, 0, 0, 0, 0, 0)
        return command('PCMD_MAG', self.next(), 1, *(float(_clamp(v)) for v in (roll, pitch, gaz, yaw)), 0, 0)

    def ftrim(self) -> str:
        """AT*FTRIM: flat trim (the drone levels its attitude reference; on the ground only)."""
        return command('FTRIM', self.next())

    def comwdg(self) -> str:
        """AT*COMWDG: reset the communication watchdog."""
        return command('COMWDG', self.next())

    def ctrl(self, mode: int) -> str:
        """AT*CTRL: a control mode (5 acknowledges a config command)."""
        return command('CTRL', self.next(), mode, 0)

    def config(self, key: str, value: str, ids: tuple[str, str, str] | None) -> str:
        """CONFIG, preceded in the same string by CONFIG_IDS when a multiconfig session is used."""
        prefix = command('CONFIG_IDS', self.next(), *ids) if ids else ''
        return prefix + command('CONFIG', self.next(), key, value)


def pack(commands: list[str]) -> list[bytes]:
    """Datagrams of at most 1024 bytes; a command never spans two."""
    datagrams, current = [], ''
    for text in commands:
        if current and len(current) + len(text) > MAX_DATAGRAM:
            datagrams.append(current.encode('ascii'))
            current = ''
        current += text
    if current:
        datagrams.append(current.encode('ascii'))
    return datagrams


def _clamp(value: float) -> float:
    return max(-1.0, min(1.0, value))


@dataclass
class _Pending:
    key: str
    value: str


class ConfigQueue:
    """CONFIG commands waiting their turn through the ACK handshake: send one, wait for state bit 6, send CTRL 5 until
    the bit clears, then the next. step() is called once per control tick with the latest state word and returns what
    to add to this tick's datagram; it never waits. A CONFIG that is not acknowledged within `timeout_ticks` is sent
    again (up to `retries` times), then dropped and counted."""

    def __init__(self, ids: tuple[str, str, str] | None, timeout_ticks: int = 33, retries: int = 3):
        self.ids = ids
        self.queue: deque[_Pending] = deque()
        self.timeout_ticks = timeout_ticks
        self.retries = retries
        self.failed: list[str] = []
        self.done: list[str] = []
        self.round_trips: deque[float] = deque(maxlen=20)  # s from a CONFIG sent to the navdata that ACKs it
        self.measured = 0  # round trips measured so far
        self._sent_at: float | None = None
        self._phase = 'idle'
        self._ticks = 0
        self._tries = 0

    def put(self, key: str, value) -> None:
        """Queue the config key = value (booleans as TRUE/FALSE) to be sent and acknowledged in turn."""
        text = ('TRUE' if value else 'FALSE') if isinstance(value, bool) else str(value)
        self.queue.append(_Pending(key, text))

    @property
    def busy(self) -> bool:
        """Whether a config is waiting or in its send-acknowledge cycle."""
        return self._phase != 'idle' or bool(self.queue)

    def acked(self, now: float) -> None:
        """Navdata with the ACK bit arrived at now (monotonic s): the first after a CONFIG's first sending gives the
        link's round trip (the AT datagram out, the drone's next navdata back)."""
        if self._phase == 'wait_ack' and self._sent_at is not None:
            self.round_trips.append(now - self._sent_at)
            self.measured += 1
            self._sent_at = None

    def step(self, sequencer: CommandSequencer, state: int | None, now: float | None = None) -> list[str]:
        """The AT commands that move the config cycle on, given the drone's state word (None: no navdata yet) and
        the time they go out (monotonic s, for the round trip; None: not measured)."""
        acked = state is not None and bool(state & StateBit.COMMAND_ACK)
        if self._phase == 'idle':
            if acked:
                return [sequencer.ctrl(5)]  # a stale ACK from before: clear it first
            if not self.queue:
                return []
            self._sent_at = now
            return self._send(sequencer)
        self._ticks += 1
        if self._phase == 'wait_ack':
            if acked:
                self._phase = 'clear_ack'
                self._ticks = 0
                return [sequencer.ctrl(5)]
            if self._ticks >= self.timeout_ticks:
                self._tries += 1
                if self._tries > self.retries:
                    self.failed.append(self.queue.popleft().key)
                    self._phase = 'idle'
                    return []
                self._sent_at = None  # a datagram or its ACK lost: no round trip from this one
                return self._send(sequencer, retry=True)
            return []
        if acked:  # clear_ack: keep asking until the bit drops
            return [sequencer.ctrl(5)] if self._ticks % 3 == 0 else []
        self.done.append(self.queue.popleft().key)
        self._phase = 'idle'
        return []

    def _send(self, sequencer: CommandSequencer, retry: bool = False) -> list[str]:
        item = self.queue[0]
        if not retry:
            self._tries = 0
        self._phase = 'wait_ack'
        self._ticks = 0
        return [sequencer.config(item.key, item.value, self.ids)]
