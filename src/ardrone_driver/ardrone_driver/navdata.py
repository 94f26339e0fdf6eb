"""Navdata packets of the AR.Drone 2.0 (UDP 5554): header, state bits, options walked by their size, checksum.

Every option of the protocol reference is decoded into named fields; options of other tags are kept as raw bytes
under their tag number, so newer firmware (tags 28, 29) and shorter structs of older firmware never break a packet.
A packet that cannot be trusted (bad header, option past the end, size under 4, checksum mismatch, no checksum)
raises NavdataError saying why.
"""
from __future__ import annotations

import struct
from dataclasses import dataclass, field

import numpy as np

from .state_bits import bit_names

HEADER = 0x55667788
CHECKSUM_TAG = 0xFFFF

STATE_BITS = bit_names()  # bit number -> name

CTRL_STATES = {0: 'default', 1: 'init', 2: 'landed', 3: 'flying', 4: 'hovering', 5: 'test', 6: 'taking_off',
               7: 'goto_fix', 8: 'landing', 9: 'looping'}


class NavdataError(ValueError):
    """A datagram that is not a usable navdata packet; the message says why."""


# tag: (name, field names (a name ending in [n] takes n values), struct format of the payload)
OPTIONS = {
    0: ('demo', 'ctrl_state vbat_flying_percentage theta phi psi altitude vx vy vz num_frames '
                'detection_camera_rot[9] detection_camera_trans[3] detection_tag_index detection_camera_type '
                'drone_camera_rot[9] drone_camera_trans[3]', 'IIfffifffI9f3fII9f3f'),
    1: ('time', 'time', 'I'),
    2: ('raw_measures', 'raw_accs[3] raw_gyros[3] raw_gyros_110[2] vbat_raw us_debut_echo us_fin_echo '
                        'us_association_echo us_distance_echo us_courbe_temps us_courbe_valeur us_courbe_ref '
                        'flag_echo_ini nb_echo sum_echo alt_temp_raw gradient', '3H3h2hI9HIih'),
    3: ('phys_measures', 'accs_temp gyro_temp phys_accs[3] phys_gyros[3] alim3v3 vref_epson vref_idg', 'fH3f3fIII'),
    10: ('altitude', 'altitude_vision altitude_vz altitude_ref altitude_raw obs_acc_z obs_alt obs_x[3] obs_state '
                     'est_vb[2] est_state', 'ifiiff3fI2fI'),
    16: ('vision_detect', 'nb_detected type[4] xc[4] yc[4] width[4] height[4] dist[4] orientation_angle[4] '
                          'rotation[36] translation[12] camera_source[4]', 'I24I4f36f12f4I'),
    21: ('pressure_raw', 'up ut temperature_meas pression_meas', 'ihii'),
    22: ('magneto', 'mx my mz magneto_raw[3] magneto_rectified[3] magneto_offset[3] heading_unwrapped '
                    'heading_gyro_unwrapped heading_fusion_unwrapped magneto_calibration_ok magneto_state '
                    'magneto_radius error_mean error_var', '3h12fBI3f'),
    26: ('wifi', 'link_quality', 'I'),
}
def _plan(names: str) -> list[tuple[str, int, int | None]]:
    """Field names -> (name, first index, end index or None for a scalar) into the unpacked tuple."""
    plan, i = [], 0
    for name in names.split():
        if name.endswith(']'):
            base, count = name[:-1].split('[')
            plan.append((base, i, i + int(count)))
            i += int(count)
        else:
            plan.append((name, i, None))
            i += 1
    return plan


_STRUCTS = {tag: (name, names.split(), struct.Struct('<' + fmt)) for tag, (name, names, fmt) in OPTIONS.items()}
_PLANS = {tag: _plan(names) for tag, (_, names, _) in OPTIONS.items()}
_SCALARS = {tag: tuple(name for name, _, end in plan) for tag, plan in _PLANS.items()
            if all(end is None for _, _, end in plan)}
_HEADER = struct.Struct('<IIII')
_OPTION = struct.Struct('<HH')


@dataclass
class Navdata:
    """One decoded packet: state word and bits, sequence, vision flag, options by name (unknown ones by tag)."""

    state: int
    sequence: int
    vision_defined: int
    options: dict = field(default_factory=dict)
    checksum: int = 0

    def bit(self, name: str) -> bool:
        """Whether the state bit of this name (StateBit's, lower case) is set."""
        number = next(k for k, v in STATE_BITS.items() if v == name)
        return bool(self.state >> number & 1)

    @property
    def flags(self) -> dict[str, bool]:
        """Every state bit by name."""
        return {name: bool(self.state >> bit & 1) for bit, name in STATE_BITS.items()}

    @property
    def ctrl_state(self) -> str | None:
        """The control state's name (landed, flying, ...) from the demo option's major state, if present."""
        demo = self.options.get('demo')
        return None if demo is None else CTRL_STATES.get(demo['ctrl_state'] >> 16, 'unknown')


def checksum(data: bytes) -> int:
    """The navdata checksum: the sum of the bytes, mod 2^32."""
    return int(np.frombuffer(data, np.uint8).sum(dtype=np.uint64)) & 0xFFFFFFFF


def decode(data: bytes) -> Navdata:
    """Decode one navdata datagram; raises NavdataError for anything that cannot be trusted.

    The drone sends the same options in the same order packet after packet, so the option layout of the last packets
    is remembered (by length): when the option headers of a new packet match it byte for byte, one precompiled
    struct unpacks every known option at once. Otherwise the options are walked one by one."""
    if len(data) < _HEADER.size + 8:
        raise NavdataError(f'{len(data)} bytes is shorter than a header and a checksum option')
    header, state, sequence, vision = _HEADER.unpack_from(data)
    if header != HEADER:
        raise NavdataError(f'header 0x{header:08x} is not 0x{HEADER:08x}')
    packet = Navdata(state, sequence, vision)
    layout = _LAYOUTS.get(len(data))
    if layout is not None and layout.matches(data):
        layout.decode(data, packet)
        return packet
    _walk(data, packet)
    _LAYOUTS[len(data)] = _Layout(data)
    if len(_LAYOUTS) > 16:
        _LAYOUTS.pop(next(iter(_LAYOUTS)))
    return packet


def _walk(data: bytes, packet: Navdata) -> list[tuple[int, int, int]]:
    """Walk the options one by one, checking each size; returns (tag, offset, size) of each option."""
    offset, end, seen = _HEADER.size, len(data), []
    unpack_option = _OPTION.unpack_from
    while offset < end:
        if offset + 4 > end:
            raise NavdataError(f'option header at byte {offset} runs past the end ({end} bytes)')
        tag, size = unpack_option(data, offset)
        if size < 4:
            raise NavdataError(f'option {tag} at byte {offset} has size {size} < 4')
        if offset + size > end:
            raise NavdataError(f'option {tag} at byte {offset} claims {size} bytes, only {end - offset} left')
        seen.append((tag, offset, size))
        if tag == CHECKSUM_TAG:
            if size != 8:
                raise NavdataError(f'checksum option has size {size}, not 8')
            _check(data, offset)
            if offset + size != end:
                raise NavdataError(f'{end - offset - size} bytes after the checksum option')
            packet.checksum = struct.unpack_from('<I', data, offset + 4)[0]
            return seen
        _option(packet.options, tag, data, offset + 4, size - 4)
        offset += size
    raise NavdataError('no checksum option')


def _check(data: bytes, offset: int) -> None:
    stored = struct.unpack_from('<I', data, offset + 4)[0]
    computed = checksum(memoryview(data)[:offset])
    if stored != computed:
        raise NavdataError(f'checksum mismatch: computed {computed}, stored {stored}')


class _Layout:
    """The option layout of one packet, to decode packets with the same option headers in one unpack."""

    def __init__(self, data: bytes):
        self.options = _walk(data, Navdata(0, 0, 0))
        self.header_index = np.concatenate([np.arange(o, o + 4) for _, o, _ in self.options])
        self.expected = np.frombuffer(data, np.uint8)[self.header_index].copy()
        fmt, self.known, self.raw = '<', [], []
        position = 0
        for tag, offset, size in self.options[:-1]:
            spec = _STRUCTS.get(tag)
            if spec is not None and size - 4 >= spec[2].size:
                fmt += f'{offset + 4 - position}x' + spec[2].format.lstrip('<')
                position = offset + 4 + spec[2].size
                self.known.append((tag, spec[0], len(spec[2].unpack_from(data, offset + 4))))
            else:
                self.raw.append((tag, offset + 4, offset + size))
        self.struct = struct.Struct(fmt)
        self.checksum_offset = self.options[-1][1]

    def matches(self, data: bytes) -> bool:
        return bool(np.array_equal(np.frombuffer(data, np.uint8)[self.header_index], self.expected))

    def decode(self, data: bytes, packet: Navdata) -> None:
        _check(data, self.checksum_offset)
        packet.checksum = struct.unpack_from('<I', data, self.checksum_offset + 4)[0]
        values = self.struct.unpack_from(data)
        options, i = packet.options, 0
        for tag, name, count in self.known:
            chunk = values[i:i + count]
            i += count
            scalars = _SCALARS.get(tag)
            options[name] = dict(zip(scalars, chunk)) if scalars is not None else {
                field: chunk[a] if b is None else chunk[a:b] for field, a, b in _PLANS[tag]}
        for tag, start, stop in self.raw:
            options[tag] = data[start:stop]


_LAYOUTS: dict[int, _Layout] = {}


def _option(options: dict, tag: int, data: bytes, start: int, length: int) -> None:
    known = _STRUCTS.get(tag)
    if known is None or length < known[2].size:
        options[tag] = bytes(data[start:start + length])  # unknown tag, or an older firmware's shorter struct
        return
    values = known[2].unpack_from(data, start)
    scalars = _SCALARS.get(tag)
    if scalars is not None:
        options[known[0]] = dict(zip(scalars, values))
    else:
        options[known[0]] = {name: values[i] if end is None else values[i:end] for name, i, end in _PLANS[tag]}


def encode(state: int, sequence: int, vision_defined: int, options: dict) -> bytes:
    """A navdata datagram with the given named options (fields missing from an option are zero) and its checksum:
    what the drone sends, for the emulator and for tests."""
    body = bytearray(_HEADER.pack(HEADER, state, sequence, vision_defined))
    for tag, (name, names, layout) in _STRUCTS.items():
        if name in options:
            payload = layout.pack(*_flatten(names, options[name]))
            body += _OPTION.pack(tag, _OPTION.size + len(payload)) + payload
    body += _OPTION.pack(CHECKSUM_TAG, 8) + struct.pack('<I', checksum(body))
    return bytes(body)


def _flatten(names: list[str], values: dict) -> list:
    out = []
    for name in names:
        if name.endswith(']'):
            base, count = name[:-1].split('[')
            out += list(values.get(base, [0] * int(count)))
        else:
            out.append(values.get(name, 0))
    return out


def time_ms(raw: int) -> float:
    """The TIME option (top 11 bits seconds, low 21 bits microseconds) in milliseconds."""
    return (raw >> 21) * 1000.0 + (raw & 0x1FFFFF) / 1000.0


class Sequencer:
    """The drone's sequence rule: accept a packet only if its sequence is above the last accepted one, except when the
    com watchdog bit says the drone restarted its count (then the expected sequence resets; AT*COMWDG is due)."""

    def __init__(self):
        self.last: int | None = None
        self.out_of_order = 0
        self.missing = 0  # sequence numbers skipped: packets the link lost (or the drone never sent)

    def accept(self, packet: Navdata) -> bool:
        """Whether to use packet (its sequence is newer, or the drone restarted its count); counts the others, and
        the sequence numbers skipped."""
        restarted = bool(packet.state >> 30 & 1)
        if restarted or self.last is None or packet.sequence > self.last:
            if not restarted and self.last is not None:
                self.missing += packet.sequence - self.last - 1
            self.last = packet.sequence
            return True
        self.out_of_order += 1
        return False

    def reset(self) -> None:
        """Forget the last sequence (a new link)."""
        self.last = None
