"""Benchmark of replay: a recorded landing played into aruco_pose and landing_ekf (land --replay) at rising rate
factors, against real time (rate 1). Per rate: camera images played per second, the share of the recorded detections the
estimator still makes (it drops frames it cannot keep up with), and the replayed vision and filter errors. Each rate is
replayed --repeats times (a live replay varies with the load). Beside them the offline evaluation of the same bag (no
DDS, no wall clock): its speed on one core and on all, whether its estimates are identical in those runs and in one
beside two CPU-burning processes, and the ceiling the marker search sets on it (OpenCV's plain ArucoDetector, and
aruco_pose's, over the bag's frames on one core). Prints a table, writes JSON. Without --bag it
first records one landing of the paper's scenario."""
from __future__ import annotations

import argparse
import json
import os
import re
import time
import subprocess
import sys
import tempfile
from pathlib import Path

import cv2
from ament_index_python.packages import get_package_share_directory
from aruco_pose.detector import MarkerDetector, detector_parameters
from aruco_pose.image import to_gray
from aruco_pose.pad import dictionary_by_name, load_pad
from landing_bag.bagfile import Bag, decode
from landing_bag.evaluation import IMAGES
from landing_bringup.processes import executable
from landing_common.reports import print_and_write


def _one_core() -> set[int]:
    """The first CPU this process may run on, as a set for sched_setaffinity."""
    return {min(os.sched_getaffinity(0))}


def _land(args: list[str], runs: Path, domain_id: int | None, prefix: str, cpus: set[int] | None = None) -> Path:
    domain = ['--domain-id', str(domain_id)] if domain_id is not None else []
    pin = None if cpus is None else (lambda: os.sched_setaffinity(0, cpus))
    done = subprocess.run([executable('landing_bringup', 'land'), *args, '--quiet', '--no-plots', '--runs-dir',
                           str(runs), *domain], capture_output=True, text=True, timeout=600, preexec_fn=pin)
    folders = sorted(runs.glob(f'{prefix}-*'))
    if done.returncode != 0 or not folders:
        raise RuntimeError(f'land {" ".join(args)} failed ({done.returncode}): {done.stdout[-2000:]}')
    return folders[-1]


def _trial(bag: Path, rate: float, runs: Path, domain_id: int | None) -> dict:
    folder = _land(['--replay', str(bag), '--rate', str(rate)], runs, domain_id, 'replay')
    report = json.loads((folder / 'report.json').read_text())['summary']
    played = re.search(r'play: (\d+) messages of .* in ([\d.]+) s', (folder / 'play.log').read_text())
    seconds = float(played.group(2))
    new, old = report['replayed'], report['recorded']
    return {'rate': rate, 'seconds': seconds, 'frames': new['frames'], 'images_per_s': new['frames'] / seconds,
            'detections': new['detections'], 'recorded_detections': old['detections'],
            'kept': new['detections'] / max(old['detections'], 1),
            'vision_error_median_m': new['vision_error_m']['horizontal']['median'],
            'filter_rmse_m': new['filter_error_m']['horizontal_rmse']}


def _offline(bag: Path, runs: Path, hogs: int, one_core: bool) -> dict:
    """land --replay --offline, on one core or on all, beside `hogs` processes that burn a core each."""
    burners = [subprocess.Popen([sys.executable, '-c', 'while True: pass']) for _ in range(hogs)]
    try:
        folder = _land(['--replay', str(bag), '--offline'], runs, None, 'offline', _one_core() if one_core else None)
    finally:
        for burner in burners:
            burner.kill()
            burner.wait()
    report = json.loads((folder / 'report.json').read_text())
    summary, new = report['summary'], report['summary']['replayed']
    return {'hogs': hogs, 'one_core': one_core, 'seconds': summary['seconds'],
            'x_real_time': summary['faster_than_real_time'],
            'detections': new['detections'], 'recorded_detections': summary['recorded']['detections'],
            'vision_error_median_m': new['vision_error_m']['horizontal']['median'],
            'filter_rmse_m': new['filter_error_m']['horizontal_rmse'],
            'estimates': {k: report['series'][k] for k in ('odom', 'vision')}}


def _detector_floor(bag: Path, pad_file: Path) -> dict:
    """Seconds the marker search alone takes over every frame of the bag on one core, one thread: OpenCV's plain
    ArucoDetector (its defaults) on each whole frame, and aruco_pose's detector (tracking, edges) as the node runs
    it. No offline evaluation can be faster than its own detector: bag duration / seconds is its ceiling."""
    pad = load_pad(str(pad_file))
    with Bag(bag, [IMAGES]) as source:
        images = [decode(raw) for raw in source.messages()]
        frames = [(m.header.frame_id, to_gray(m.encoding, m.width, m.height, m.step, m.data)) for m in images]
        duration = (source.end - source.start) * 1e-9
    plain = cv2.aruco.ArucoDetector(dictionary_by_name(pad.dictionary), detector_parameters('none'))
    ours = MarkerDetector(pad.dictionary, wanted_ids=[m.id for m in pad.markers])
    cpus, threads = os.sched_getaffinity(0), cv2.getNumThreads()
    os.sched_setaffinity(0, _one_core())
    cv2.setNumThreads(1)
    try:
        started = time.perf_counter()
        for _, gray in frames:
            plain.detectMarkers(gray)
        plain_s = time.perf_counter() - started
        started, camera = time.perf_counter(), None
        for frame, gray in frames:
            if frame != camera:
                ours.reset()
                camera = frame
            ours.detect(gray)
        ours_s = time.perf_counter() - started
    finally:
        cv2.setNumThreads(threads)
        os.sched_setaffinity(0, cpus)
    return {'frames': len(frames), 'duration_s': duration, 'opencv_plain_s': plain_s, 'aruco_pose_s': ours_s,
            'ceiling_x_real_time': duration / ours_s}


def main(argv=None) -> int:
    """The bench_replay command."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('--bag', type=Path, default=None, help='a recorded landing (default: record one now)')
    parser.add_argument('--rates', type=float, nargs='+', default=[1.0, 2.0, 4.0, 8.0])
    parser.add_argument('--repeats', type=int, default=3, help='live replays per rate (they vary with the load)')
    parser.add_argument('--domain-id', type=int, default=None, help='ROS domain of the runs (default: a free one)')
    parser.add_argument('--pad-file', type=Path, default=None, help='the bag\'s pad (default: the paper\'s)')
    parser.add_argument('--out', default='runs/bench_replay.json')
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        runs = Path(tmp)
        bag = args.bag or _land(['--record'], runs, args.domain_id, 'land') / 'bag'
        offline = [_offline(bag, runs, hogs, one_core) for hogs, one_core in ((0, True), (0, False), (2, False))]
        pad = args.pad_file or Path(get_package_share_directory('ardrone_sim'), 'pads', 'paper_130mm.yaml')
        floor = _detector_floor(bag, pad)
        rows, total = [], len(args.rates) * args.repeats
        for rate in args.rates:
            for _ in range(args.repeats):
                rows.append(_trial(bag, rate, runs, args.domain_id))
                print(f'\rreplay [{"#" * len(rows)}{"." * (total - len(rows))}] {len(rows)}/{total}', end='',
                      file=sys.stderr, flush=True)
        print(file=sys.stderr)
    identical = all(o['estimates'] == offline[0]['estimates'] for o in offline)
    real_time = sum(r['images_per_s'] / r['rate'] for r in rows if r['rate'] == 1.0) / args.repeats
    for o in offline:
        o.pop('estimates')
    data = {'real_time_images_per_s': real_time, 'rows': rows, 'offline': offline, 'detector_floor': floor,
            'offline_identical': identical, 'bag': str(bag), 'arguments': vars(args)}
    print_and_write(data, table, args.out)
    return 0


def table(data: dict) -> str:
    """The benchmark's table from the JSON it writes: the offline evaluation, the search's ceiling, each rate."""
    offline, floor, rows = data['offline'], data['detector_floor'], data['rows']
    first = offline[0]
    lines = [f'{"mode":>8} {"x real time":>11} {"detections kept":>16} {"vision err":>11} {"filter RMSE":>12} '
             f'{"(min-max)":>13}',
             f'{"offline":>8} {first["x_real_time"]:11.1f} '
             f'{100 * first["detections"] / first["recorded_detections"]:15.0f}% '
             f'{100 * first["vision_error_median_m"]:8.2f} cm {100 * first["filter_rmse_m"]:9.2f} cm '
             f'{"":>13}  on one core; {offline[1]["x_real_time"]:.1f}x on all, {offline[2]["x_real_time"]:.1f}x '
             f'beside 2 CPU hogs: estimates {"identical" if data["offline_identical"] else "DIFFERENT"} in the 3 runs',
             f'{"":>8} marker search alone over the {floor["frames"]} frames, one core: OpenCV\'s plain '
             f'ArucoDetector {floor["opencv_plain_s"]:.2f} s, aruco_pose\'s {floor["aruco_pose_s"]:.2f} s: at most '
             f'{floor["ceiling_x_real_time"]:.1f}x real time']
    for rate in data['arguments']['rates']:
        group = [r for r in rows if r['rate'] == rate]
        rmse = [100 * r['filter_rmse_m'] for r in group]
        speed = sum(r['images_per_s'] for r in group) / len(group) / data['real_time_images_per_s']
        kept = sum(r['kept'] for r in group) / len(group)
        vision = sum(r['vision_error_median_m'] for r in group) / len(group)
        lines.append(f'{f"{rate:g}x":>8} {speed:11.2f} {100 * kept:15.0f}% {100 * vision:8.2f} cm '
                     f'{sum(rmse) / len(rmse):9.2f} cm {f"{min(rmse):.1f}-{max(rmse):.1f}":>13}')
    return '\n'.join(lines)


if __name__ == '__main__':
    sys.exit(main())
