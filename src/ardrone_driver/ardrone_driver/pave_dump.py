"""Command: list the frames of a PaVE capture (one JSON line per frame header) and, with --out, write the decoded
pictures as PNG images (from the first IDR on)."""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import cv2

from .video import PaveFramer, VideoDecoder


def main(argv=None) -> int:
    """The pave_dump command; exit code 0, 1 when no PaVE frame was found, 2 for an unreadable capture."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('capture', help='a file of PaVE-framed H.264 as received on TCP 5555')
    parser.add_argument('--out', help='folder for frame_<number>.png')
    args = parser.parse_args(argv)
    try:
        data = Path(args.capture).read_bytes()
    except OSError as exc:
        print(f'pave_dump: {exc}', file=sys.stderr)
        return 2
    framer, decoder = PaveFramer(), VideoDecoder()
    out = Path(args.out) if args.out else None
    if out:
        out.mkdir(parents=True, exist_ok=True)
    written = 0
    for frame in framer.feed(data):
        print(json.dumps({**frame.header, 'signature': frame.header['signature'].decode('ascii', 'replace'),
                          'type': frame.frame_type}))
        for picture in decoder.decode(frame):
            if out:
                cv2.imwrite(str(out / f'frame_{picture.frame_number}.png'),
                            cv2.cvtColor(picture.image, cv2.COLOR_RGB2BGR))
                written += 1
    summary = {'frames': framer.frames, 'decoded': decoder.decoded, 'dropped_before_idr': decoder.dropped_before_idr,
               'decode_errors': decoder.errors, 'skipped_bytes': framer.skipped_bytes, 'images_written': written}
    print(json.dumps(summary), file=sys.stderr)
    return 0 if framer.frames else 1


if __name__ == '__main__':
    sys.exit(main())
