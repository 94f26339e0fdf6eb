"""How fast the drone may pitch and turn before motion blur hides the marker from the front camera: the detection
rate of aruco_pose on the simulator's 720p front view of a drone in the approach (at the approach height, nose down
by the approach's tilt, flying at its speed) pitching or turning at a given rate, through the scenario's camera
(the exposure's motion blur, the gain band's two ends, noise, H.264 at its bitrate, the real lens).

The limit of each axis is the highest rate at which every distance still reads at least 90 % as often as without
the motion; the approach keeps below it (docs/results.md says how).

  ros2 run landing_bench bench_blur [--scenario config/sim/indoor.yaml] [--out runs/bench_blur.json]
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
from ament_index_python.packages import get_package_share_directory
from ardrone_sim.scenario import ScenarioError
from aruco_pose.detector import MarkerDetector

from landing_common.reports import print_and_write

from .bench_search_view import as_received, detections, front_scenes

AXES = ('pitch', 'yaw')
RATES = (0.0, 0.05, 0.1, 0.15, 0.2, 0.3, 0.5)
DISTANCES = (2.0, 2.5, 3.0)
KEEP = 0.9  # of the still drone's detection rate, at every distance


def _frames(scene, axis: str, rate: float, distance: float, height: float, tilt: float, speed: float,
            count: int) -> list[np.ndarray]:
    """count frames of the drone `distance` m from the pad at `height`, facing it, nose down by tilt, flying at
    speed towards it and pitching (or turning) at rate; each frame turned 0.02 rad more, for variety."""
    frames = []
    for k in range(count):
        state = SimpleNamespace(position=np.array([-distance, 0.0, height]), phi=0.0, theta=-tilt, psi=0.02 * k,
                                velocity=np.array([speed, 0.0, 0.0]), phi_rate=0.0,
                                theta_rate=-rate if axis == 'pitch' else 0.0,
                                yaw_rate=rate if axis == 'yaw' else 0.0)
        frames.append(scene(0, state))
    return frames


def measure(scenario_path: str, axes, rates, distances, height: float, tilt: float, speed: float,
            count: int) -> list[dict]:
    """Detection counts per axis, rate, distance and gain (the two ends of the scenario's band)."""
    sc, hd, scenes = front_scenes(scenario_path)
    detector = MarkerDetector('DICT_ARUCO_ORIGINAL')
    cells = []
    for axis in axes:
        for rate in rates:
            for distance in distances:
                for gain, scene in scenes.items():
                    images = as_received(sc, _frames(scene(), axis, rate, distance, height, tilt, speed, count))
                    cells.append({'axis': axis, 'rate': rate, 'distance_m': distance, 'gain': gain,
                                  'frames': len(images), 'detected': detections(detector, hd, images)})
    return cells


def limits(cells: list[dict]) -> dict[str, float | None]:
    """Per axis, the highest rate up to which every distance reads at least KEEP of its still rate (None: not even
    the slowest moving rate measured)."""
    result = {}
    for axis in sorted({c['axis'] for c in cells}):
        share: dict[tuple[float, float], list[int]] = {}
        for c in cells:
            if c['axis'] == axis:
                counts = share.setdefault((c['rate'], c['distance_m']), [0, 0])
                counts[0] += c['detected']
                counts[1] += c['frames']
        rates = sorted({r for r, _ in share})
        distances = sorted({d for _, d in share})
        still = {d: share[rates[0], d][0] / max(share[rates[0], d][1], 1) for d in distances}
        best = None
        for rate in rates[1:]:
            if any(share[rate, d][0] / max(share[rate, d][1], 1) < KEEP * still[d] for d in distances):
                break
            best = rate
        result[axis] = best
    return result


def table(data: dict) -> str:
    """The benchmark's table from the JSON it writes: detections per rate and distance, each axis, and its limit."""
    cells = data['cells']
    distances = sorted({c['distance_m'] for c in cells})
    lines = [f"detected / frames (both ends of the gain band), at {data['height_m']} m nose down "
             f"{data['tilt_rad']} rad at {data['speed_m_s']} m/s; columns: distance from the pad (m)",
             'axis   rad/s ' + ''.join(f'{d:>10.1f}' for d in distances)]
    for axis in sorted({c['axis'] for c in cells}):
        for rate in sorted({c['rate'] for c in cells if c['axis'] == axis}):
            row = []
            for d in distances:
                mine = [c for c in cells if c['axis'] == axis and c['rate'] == rate and c['distance_m'] == d]
                row.append(f"{sum(c['detected'] for c in mine)}/{sum(c['frames'] for c in mine)}")
            lines.append(f'{axis:<6} {rate:>5.2f} ' + ''.join(f'{r:>10}' for r in row))
    for axis, limit in data['limits'].items():
        said = 'none of the rates measured' if limit is None else f'{limit:.2f} rad/s'
        lines.append(f'{axis} rate limit (every distance at least {100 * KEEP:.0f} % of its still rate): {said}')
    return '\n'.join(lines)


def main(argv=None) -> int:
    """The bench_blur command; exit code 2 for an unusable scenario."""
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--scenario', default=str(Path(get_package_share_directory('ardrone_sim')) / 'sim' /
                                                  'indoor.yaml'))
    parser.add_argument('--axes', nargs='+', choices=AXES, default=list(AXES))
    parser.add_argument('--rates', type=float, nargs='+', default=RATES, help='rad/s; the first is the reference')
    parser.add_argument('--distances', type=float, nargs='+', default=DISTANCES)
    parser.add_argument('--height', type=float, default=0.75, help='m (the approach height)')
    parser.add_argument('--tilt', type=float, default=0.1, help='rad nose down (the approach at speed)')
    parser.add_argument('--speed', type=float, default=0.9, help='m/s towards the pad (approach_speed)')
    parser.add_argument('--frames', type=int, default=16, help='frames per cell and gain')
    parser.add_argument('--out', default='runs/bench_blur.json')
    args = parser.parse_args(argv)
    if args.rates[0] != 0.0 or args.frames < 1:
        parser.error('--rates must start with 0 (the still reference) and --frames be at least 1')
    try:
        cells = measure(args.scenario, args.axes, args.rates, args.distances, args.height, args.tilt, args.speed,
                        args.frames)
    except (ScenarioError, OSError) as exc:
        print(f'bench_blur: {exc}', file=sys.stderr)
        return 2
    data = {'scenario': args.scenario, 'height_m': args.height, 'tilt_rad': args.tilt, 'speed_m_s': args.speed,
            'cells': cells, 'limits': limits(cells)}
    print_and_write(data, table, args.out)
    return 0


if __name__ == '__main__':
    sys.exit(main())
