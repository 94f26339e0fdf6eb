"""Command: run the emulated AR.Drone 2.0 (the drone's side of the wire protocol) until Ctrl-C.

The video shows a rendered pad (from --pad and the camera calibrations) or replays a PaVE capture as it is.
Point the driver at it with drone_ip:=127.0.0.1 (and the ports, if not the defaults).
"""
from __future__ import annotations

import argparse
import signal
import sys
import threading
from pathlib import Path

from ament_index_python.packages import get_package_share_directory

from .emulator import DroneEmulator, EmulatorConfig
from .scene import CameraScene, load_camera, load_pad


def main(argv=None) -> int:
    """The ardrone_emulator command: the drone's side of the protocol until Ctrl-C."""
    share = Path(get_package_share_directory('ardrone_sim'))
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--host', default='127.0.0.1')
    parser.add_argument('--at-port', type=int, default=5556)
    parser.add_argument('--navdata-port', type=int, default=5554)
    parser.add_argument('--video-port', type=int, default=5555)
    parser.add_argument('--fps', type=float, default=15.0, help='video frames per second')
    parser.add_argument('--latency', type=float, default=0.1, help='video latency, s (the real drone: 0.075-0.2)')
    parser.add_argument('--start', type=float, nargs=3, default=(0.0, 0.0, 0.0), metavar=('X', 'Y', 'Z'),
                        help='start position in landing_pad, m')
    parser.add_argument('--pad', default=str(share / 'pads' / 'paper_130mm.yaml'), help='landing pad YAML')
    parser.add_argument('--replay', help='a PaVE capture to stream instead of rendered frames')
    args = parser.parse_args(argv)
    config = EmulatorConfig(args.host, args.at_port, args.navdata_port, args.video_port, args.fps, args.latency,
                            start=tuple(args.start))
    try:
        if args.replay:
            from ardrone_driver.video import PaveFramer
            raw = Path(args.replay).read_bytes()
            replay, position = [], 0
            for frame in PaveFramer().feed(raw):  # the capture's own bytes, frame by frame
                start = raw.find(b'PaVE', position)
                position = start + frame.header['header_size'] + frame.header['payload_size']
                replay.append(raw[start:position])
            if not replay:
                raise ValueError(f'{args.replay}: no PaVE frames')
            emulator = DroneEmulator(config, replay=replay)
        else:
            scene = CameraScene(load_pad(args.pad), load_camera(share / 'camera' / 'ardrone_front.yaml'),
                                load_camera(share / 'camera' / 'ardrone_bottom.yaml'))
            emulator = DroneEmulator(config, scene)
    except (OSError, ValueError, KeyError) as exc:
        print(f'ardrone_emulator: {exc}', file=sys.stderr)
        return 2
    done = threading.Event()
    signal.signal(signal.SIGINT, lambda *_: done.set())
    signal.signal(signal.SIGTERM, lambda *_: done.set())
    emulator.start()
    at, nav, video = emulator.ports
    print(f'ardrone_emulator: AT udp {args.host}:{at}, navdata udp :{nav}, video tcp :{video}', flush=True)
    done.wait()
    emulator.stop()
    print(f'ardrone_emulator: stopped; {dict(emulator.stats)}', flush=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
