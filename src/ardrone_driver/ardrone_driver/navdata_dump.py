"""Command: decode navdata captures (files of one datagram, or of datagrams back to back) to JSON lines.

Each line holds the file, the packet's header, state flags and every option by name (unknown tags as hex); a packet
that is rejected gives a line with its reason, and the exit code is 1 if any was.
"""
from __future__ import annotations

import argparse
import json
import struct
import sys
from pathlib import Path

from .navdata import HEADER, NavdataError, decode, time_ms

MAGIC = struct.pack('<I', HEADER)


def datagrams(data: bytes) -> list[bytes]:
    """The datagrams in a capture: the whole file if it is one, else the pieces between header signatures."""
    starts = [i for i in range(len(data) - 3) if data[i:i + 4] == MAGIC] or [0]
    if starts == [0]:
        return [data]
    return [data[a:b] for a, b in zip(starts, starts[1:] + [len(data)])]


def record(packet) -> dict:
    """One packet as a JSON-ready dict: header, state and each option (raw ones in hex)."""
    options = {}
    for key, value in packet.options.items():
        options[str(key)] = value.hex() if isinstance(value, bytes) else value
    if 'time' in packet.options:
        options['time']['ms'] = time_ms(packet.options['time']['time'])
    return {'state': f'0x{packet.state:08x}', 'sequence': packet.sequence, 'vision_defined': packet.vision_defined,
            'checksum': packet.checksum, 'ctrl_state': packet.ctrl_state,
            'flags': [name for name, on in packet.flags.items() if on], 'options': options}


def main(argv=None) -> int:
    """The navdata_dump command; exit code 0, or 1 when a packet was rejected."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('files', nargs='+', help='navdata captures')
    args = parser.parse_args(argv)
    rejected = 0
    for name in args.files:
        try:
            data = Path(name).read_bytes()
        except OSError as exc:
            print(json.dumps({'file': name, 'error': str(exc)}))
            rejected += 1
            continue
        for index, datagram in enumerate(datagrams(data)):
            try:
                line = {'file': name, 'index': index, **record(decode(datagram))}
            except NavdataError as exc:
                rejected += 1
                line = {'file': name, 'index': index, 'bytes': len(datagram), 'rejected': str(exc)}
            print(json.dumps(line))
    return 1 if rejected else 0


if __name__ == '__main__':
    sys.exit(main())
