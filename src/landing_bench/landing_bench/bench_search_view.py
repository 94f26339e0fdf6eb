"""Where the front camera reads the marker: the detection rate of aruco_pose on the simulator's 720p front view, by
height and distance, through the scenario's camera (motion blur, gain, noise, H.264 at its bitrate, the real lens).

The controller's search heights (search_far/mid/low_altitude in config/landing.yaml) come from this table: each
height reads the marker only in a band of distances, where the pad is 10-15 degrees below the horizon (higher up the
pad is under the view, lower down the marker is too foreshortened to decode).

  ros2 run landing_bench bench_search_view [--scenario config/sim/indoor.yaml] [--out runs/bench_search_view.json]
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path
from types import SimpleNamespace

import av
import numpy as np
from ament_index_python.packages import get_package_share_directory
from ardrone_sim.video_source import h264_encoder
from ardrone_sim.scenario import ScenarioError, load_scenario
from ardrone_sim.scene import CameraScene, load_camera, load_pad
from aruco_pose.detector import MarkerDetector

from landing_common.reports import print_and_write

HEIGHTS = (0.3, 0.38, 0.5, 0.75, 1.0, 1.3)
DISTANCES = (1.2, 1.6, 2.0, 2.5, 3.0, 3.5, 4.0)
HD_CODEC = 131  # video:video_codec for 720p


def _frames(scene: CameraScene, distance: float, height: float, count: int) -> list[np.ndarray]:
    """count frames of a still drone `distance` m from the pad at `height`, facing it, each turned 0.02 rad more."""
    frames = []
    for k in range(count):
        state = SimpleNamespace(position=np.array([-distance, 0.0, height]), phi=0.0, theta=0.0, psi=0.02 * k,
                                velocity=np.zeros(3), phi_rate=0.0, theta_rate=0.0, yaw_rate=0.0)
        frames.append(scene(0, state))
    return frames


def through_h264(frames: list[np.ndarray], fps: float, bitrate: int) -> list[np.ndarray]:
    """The frames as the driver gets them: encoded as the simulator encodes them, decoded by PyAV, grey."""
    encoder = h264_encoder(frames[0].shape[1], frames[0].shape[0], fps, bitrate)
    decoder = av.CodecContext.create('h264', 'r')
    grey = []
    for image in frames + [None]:
        packets = encoder.encode(None if image is None else av.VideoFrame.from_ndarray(image, format='rgb24'))
        for packet in packets:
            grey += [f.to_ndarray(format='gray') for f in decoder.decode(packet)]
    return grey


def front_scenes(scenario_path: str):
    """The scenario and, per end of its gain band, a function making a fresh 720p front CameraScene at that gain
    (the scenario's blur, noise and seed); frames go through `as_received` to look as the driver gets them."""
    share = Path(get_package_share_directory('ardrone_sim'))
    sc = load_scenario(scenario_path)
    pad = load_pad(Path(sc.pad) if Path(sc.pad).is_absolute() else share / 'pads' / sc.pad)
    front, bottom = load_camera(share / 'camera' / 'ardrone_front.yaml'), load_camera(share / 'camera' /
                                                                                       'ardrone_bottom.yaml')
    hd = load_camera(share / 'camera' / 'ardrone_front.yaml', 2.0)

    def scene(gain: float) -> CameraScene:
        return CameraScene(pad, front, bottom, noise=sc.image_noise, seed=sc.seed, front_hd=hd,
                           codec=lambda: HD_CODEC, exposure=sc.exposure, gain_range=(gain, gain))
    return sc, hd, {gain: (lambda g=gain: scene(g)) for gain in sorted(set(sc.gain_range))}


def as_received(sc, images: list[np.ndarray]) -> list[np.ndarray]:
    """Rendered frames as the driver gets them: through H.264 at the scenario's bitrate (if it has one), grey."""
    if sc.video_bitrate > 0:
        return through_h264(images, sc.video_fps, sc.video_bitrate)
    return [image[..., 0] for image in images]


def detections(detector: MarkerDetector, hd, images: list[np.ndarray]) -> int:
    """How many of images have a marker found in them (each searched afresh, no tracking)."""
    found = 0
    for image in images:
        detector.reset()
        found += len(detector.detect(image, hd.K, hd.D)) > 0
    return found


def measure(scenario_path: str, heights, distances, count: int) -> dict:
    """Detection counts per gain (the two ends of the scenario's band), height and distance."""
    sc, hd, scenes = front_scenes(scenario_path)
    detector = MarkerDetector('DICT_ARUCO_ORIGINAL')
    table = {}
    for gain, scene in scenes.items():
        for height in heights:
            for distance in distances:
                images = as_received(sc, _frames(scene(), distance, height, count))
                table[f'{gain}/{height}/{distance}'] = {'gain': gain, 'height_m': height, 'distance_m': distance,
                                                        'frames': len(images),
                                                        'detected': detections(detector, hd, images)}
    return table


def table(data: dict) -> str:
    """The benchmark's table from the JSON it writes: per height and distance, the detections at each gain."""
    cells = {(c['height_m'], c['distance_m'], c['gain']): c for c in data['cells']}
    heights = sorted({h for h, _, _ in cells})
    distances = sorted({d for _, d, _ in cells})
    gains = sorted({g for _, _, g in cells})
    lines = ['detected / frames, at each end of the gain band; columns: distance from the pad (m)',
             'height m  ' + ''.join(f'{d:>12.1f}' for d in distances)]
    for height in heights:
        row = [' '.join(f"{cells[height, d, g]['detected']}/{cells[height, d, g]['frames']}" for g in gains)
               for d in distances]
        lines.append(f'{height:<10.2f}' + ''.join(f'{c:>12}' for c in row))
    return '\n'.join(lines)


def main(argv=None) -> int:
    """The bench_search_view command; exit code 2 for an unusable scenario."""
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--scenario', default=str(Path(get_package_share_directory('ardrone_sim')) / 'sim' /
                                                  'indoor.yaml'))
    parser.add_argument('--heights', type=float, nargs='+', default=HEIGHTS)
    parser.add_argument('--distances', type=float, nargs='+', default=DISTANCES)
    parser.add_argument('--frames', type=int, default=8, help='frames per cell')
    parser.add_argument('--out', default='runs/bench_search_view.json')
    args = parser.parse_args(argv)
    try:
        cells = measure(args.scenario, args.heights, args.distances, args.frames)
    except (ScenarioError, OSError) as exc:
        print(f'bench_search_view: {exc}', file=sys.stderr)
        return 2
    data = {'scenario': args.scenario, 'cells': list(cells.values())}
    print_and_write(data, table, args.out)
    return 0


if __name__ == '__main__':
    sys.exit(main())
