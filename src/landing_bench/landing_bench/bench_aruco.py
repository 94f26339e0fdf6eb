"""Benchmark of the pose estimator on rendered sequences with exact truth, side by side with OpenCV's defaults.

Sequences at 640x360 (the AR.Drone's stream, bottom calibration) and 320x240 (the bottom sensor's QVGA, same lens),
ranges 0.2-4 m, view angles 0-60 degrees off the marker's normal. Per method: detection rate, translation error (marker
in the camera) and camera position error (what landing uses) as % of range, rotation error, flipped solutions (rotation
error above 10 degrees), and ms per frame on one core, full frame and tracking (all frames, and the frames found in the
tracking window alone). The baseline is cv2.aruco.ArucoDetector with default parameters plus solvePnP(IPPE_SQUARE); the
paper ran at 24 Hz.

Then the real photos of test/fixtures/aruco: per photo, the markers a plain ArucoDetector (SUBPIX,
minDistanceToBorder 0) finds, how many of them aruco_pose reports (recall), and, on the outdoor AprilTag photos, the
corner error of both against the AprilTag library's own corners.
"""
from __future__ import annotations

import argparse
import platform
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
from ardrone_sim.geometry import look_at
from ardrone_sim.render import PadRenderer
from aruco_pose.camera import CameraModel
from aruco_pose.compare import corner_errors, missing, opencv_markers, read_apriltag_corners
from aruco_pose.detector import MarkerDetector
from aruco_pose.estimator import PadPoseEstimator
from aruco_pose.frames import invert
from aruco_pose.pad import Pad, PadMarker
from aruco_pose.pose import SolverConfig
from scipy.spatial.transform import Rotation

from landing_bringup.approach import marker_visible
from landing_common.reports import print_and_write

PAPER_HZ = 24.0
MARKER_ID = 42
FLIP_DEG = 10.0


@dataclass
class Sample:
    """One rendered frame: the image, the optical frame's true pose in landing_pad, the pad and the sequence index."""

    gray: np.ndarray
    T_pad_camera: np.ndarray
    pad: Pad
    sequence: int


def cameras(bottom_yaml: str) -> dict[str, CameraModel]:
    """The two cameras benchmarked: the bottom calibration at 640x360, and QVGA through the same lens."""
    bottom = CameraModel.from_yaml(bottom_yaml)
    f = 160.0 / np.tan(np.radians(32.0)) * 1.25  # 64 degrees across the 400 px diagonal of QVGA
    K = np.array([[f, 0.0, 159.5], [0.0, f, 119.5], [0.0, 0.0, 1.0]])
    return {'640x360': bottom, '320x240': CameraModel('qvga', 320, 240, K, bottom.D.copy())}


def render_sequences(camera: CameraModel, n_sequences: int, length: int, rng: np.random.Generator) -> list[Sample]:
    """Smooth camera paths around the pad at random ranges and view angles; only frames with the marker in view."""
    samples = []
    focal = camera.K[1, 1]
    while len({s.sequence for s in samples}) < n_sequences:
        seq = len({s.sequence for s in samples}) + 1000 * len(samples)
        r0 = rng.uniform(0.2, 4.0)
        size = min(0.13, 0.3 * r0 * camera.height / focal)
        pad = Pad('DICT_ARUCO_ORIGINAL', (PadMarker(MARKER_ID, size, (0.0, 0.0), rng.uniform(-np.pi, np.pi)),))
        renderer = PadRenderer(camera, pad, supersample=2, floor_seed=int(rng.integers(1 << 16)))
        ends = [_eye(r0 * s, rng) for s in (1.0, rng.uniform(0.85, 1.0))]
        aims = [rng.normal(0.0, 0.15 * r0, 3) * [1, 1, 0] for _ in range(2)]
        roll = rng.uniform(-np.pi, np.pi)
        frames = []
        for k in range(length):
            s = k / max(length - 1, 1)
            T = look_at((1 - s) * ends[0] + s * ends[1], (1 - s) * aims[0] + s * aims[1], roll=roll + 0.2 * s)
            if T[2, 3] > 0.05 and marker_visible(camera, pad, T, margin=4.0):
                gray = renderer.render(T, noise_sigma=2.0, blur_sigma=0.5, rng=rng)
                frames.append(Sample(gray, T, pad, seq))
        if len(frames) >= length // 2:
            samples += frames
    return samples


def _eye(r: float, rng: np.random.Generator) -> np.ndarray:
    angle = np.radians(rng.uniform(0.0, 60.0))
    azimuth = rng.uniform(-np.pi, np.pi)
    return r * np.array([np.sin(angle) * np.cos(azimuth), np.sin(angle) * np.sin(azimuth), np.cos(angle)])


class Baseline:
    """OpenCV as it comes: ArucoDetector with default parameters, then solvePnP with IPPE_SQUARE."""

    name = 'baseline: OpenCV defaults + IPPE_SQUARE'

    def __init__(self, pad: Pad):
        self.pad = pad
        dictionary = cv2.aruco.getPredefinedDictionary(cv2.aruco.DICT_ARUCO_ORIGINAL)
        self.detector = cv2.aruco.ArucoDetector(dictionary, cv2.aruco.DetectorParameters())

    def pose(self, gray, camera, up):
        """The pad's rotation and translation in the camera (OpenCV's plain detector and solvePnP), or None."""
        corners, ids, _ = self.detector.detectMarkers(gray)
        if ids is None or MARKER_ID not in np.asarray(ids).reshape(-1):
            return None
        k = int(np.flatnonzero(np.asarray(ids).reshape(-1) == MARKER_ID)[0])
        marker = self.pad.markers[0]
        h = marker.size / 2.0
        local = np.array([[-h, h, 0.0], [h, h, 0.0], [h, -h, 0.0], [-h, -h, 0.0]])
        ok, rvec, tvec = cv2.solvePnP(local, np.asarray(corners[k]).reshape(4, 2), camera.K, camera.D,
                                      flags=cv2.SOLVEPNP_IPPE_SQUARE)
        if not ok:
            return None
        R = cv2.Rodrigues(rvec)[0] @ Rotation.from_euler('z', marker.yaw).as_matrix().T
        return R, np.asarray(tvec).reshape(3)


class Ours:
    """aruco_pose's estimator with the given corner refinement, tracking on or off, the IMU's attitude or not."""

    def __init__(self, pad: Pad, refinement: str, tracking: bool, imu: bool):
        self.name = f'aruco_pose: {refinement}{", IMU" if imu else ""}{", tracking" if tracking else ""}'
        self.imu = imu
        self.estimator = PadPoseEstimator(pad, refinement, tracking, SolverConfig())

    def pose(self, gray, camera, up):
        """The pad's rotation and translation in the camera (aruco_pose's estimator), or None."""
        _, cam = self.estimator.camera_pose(gray, camera, up if self.imu else None)
        return None if cam is None else (cam.R, cam.t)

    def full_frame_runs(self) -> int:
        """How many whole-frame searches the estimator ran."""
        return self.estimator.detector.full_frame_runs


def evaluate(method_factory, samples: list[Sample], camera: CameraModel, imu_sigma: float,
             rng: np.random.Generator) -> dict:
    """Run one method over all samples, one sequence at a time (tracking state carries within a sequence)."""
    rows, seconds, method, current = [], 0.0, None, None
    window_seconds, window_frames = 0.0, 0
    for sample in samples:
        if sample.sequence != current:
            method, current = method_factory(sample.pad), sample.sequence
        T_camera_pad = invert(sample.T_pad_camera)
        R_true, t_true = T_camera_pad[:3, :3], T_camera_pad[:3, 3]
        tilt = Rotation.from_rotvec(rng.normal(0.0, imu_sigma, 3)).as_matrix()
        up = tilt @ R_true[:, 2]
        full_frames = getattr(method, 'full_frame_runs', lambda: None)()
        start = time.perf_counter()
        got = method.pose(sample.gray, camera, up)
        elapsed = time.perf_counter() - start
        seconds += elapsed
        if full_frames is not None and method.estimator.detector.tracking and method.full_frame_runs() == full_frames:
            window_seconds, window_frames = window_seconds + elapsed, window_frames + 1
        rng_ = float(np.linalg.norm(t_true))
        if got is None:
            rows.append(None)
            continue
        R, t = got
        rotation_error = np.degrees(Rotation.from_matrix(R @ R_true.T).magnitude())
        position = -R.T @ t
        rows.append((np.linalg.norm(t - t_true) / rng_, np.linalg.norm(position - sample.T_pad_camera[:3, 3]) / rng_,
                     rotation_error))
    found = np.array([r for r in rows if r is not None]) if any(r is not None for r in rows) else np.zeros((0, 3))
    return {
        'frames': len(rows), 'detection_rate': len(found) / max(len(rows), 1),
        'translation_median_pct': 100 * float(np.median(found[:, 0])) if len(found) else None,
        'translation_p95_pct': 100 * float(np.percentile(found[:, 0], 95)) if len(found) else None,
        'position_median_pct': 100 * float(np.median(found[:, 1])) if len(found) else None,
        'position_p95_pct': 100 * float(np.percentile(found[:, 1], 95)) if len(found) else None,
        'rotation_median_deg': float(np.median(found[:, 2])) if len(found) else None,
        'flip_rate': float(np.mean(found[:, 2] > FLIP_DEG)) if len(found) else None,
        'ms_per_frame': 1000 * seconds / max(len(rows), 1),
        'tracked_frames': window_frames,
        'ms_per_tracked_frame': 1000 * window_seconds / window_frames if window_frames else None,
    }


METHODS = {
    'baseline': lambda pad: Baseline(pad),
    'subpix': lambda pad: Ours(pad, 'subpix', False, False),
    'apriltag': lambda pad: Ours(pad, 'apriltag', False, False),
    'edges': lambda pad: Ours(pad, 'edges', False, False),
    'edges+imu': lambda pad: Ours(pad, 'edges', False, True),
    'edges+imu+tracking': lambda pad: Ours(pad, 'edges', True, True),
}


def _fmt(value, pattern='{:.2f}'):
    return '-' if value is None else pattern.format(value)


def table(data: dict) -> str:
    """The benchmark's two tables from the JSON it writes: the rendered sequences, then the real photos."""
    header = (f'{"resolution":10} {"method":40} {"detect":>7} {"trans med":>9} {"p95":>6} {"pos med":>8} {"p95":>6} '
              f'{"rot med":>7} {"flips":>6} {"ms/frame":>8} {"fps":>7} {"tracked":>8} {"fps":>6}')
    lines = [header, '-' * len(header)]
    paper_hz = data['paper_hz']
    for resolution, methods in data['results'].items():
        for r in methods.values():
            fps = 1000.0 / r['ms_per_frame'] if r['ms_per_frame'] else float('inf')
            lines.append(f'{resolution:10} {r["name"]:40} {100 * r["detection_rate"]:6.1f}% '
                         f'{_fmt(r["translation_median_pct"]):>8}% {_fmt(r["translation_p95_pct"]):>5}% '
                         f'{_fmt(r["position_median_pct"]):>7}% {_fmt(r["position_p95_pct"]):>5}% '
                         f'{_fmt(r["rotation_median_deg"]):>6}° {_fmt(r["flip_rate"], "{:.2%}"):>6} '
                         f'{r["ms_per_frame"]:8.3f} {fps:7.0f} {_fmt(r["ms_per_tracked_frame"], "{:.3f}"):>8} '
                         f'{_fmt(r["ms_per_tracked_frame"] and 1000 / r["ms_per_tracked_frame"], "{:.0f}"):>6}')
        lines.append(f'{resolution:10} {"paper (Fattahi Sani & Karimian 2017)":40} {"":>7} {"":>9} {"":>6} {"":>8} '
                     f'{"":>6} {"":>7} {"":>6} {1000 / paper_hz:8.3f} {paper_hz:7.0f}')
    return '\n'.join(lines) + '\n\n' + photo_table(data['photos'])


def photo_rows(folder: Path) -> list[dict]:
    """Recall against a plain ArucoDetector and corner error against AprilTag's corners, per real photo."""
    photos = [(folder / 'singlemarkersoriginal.jpg', 'DICT_6X6_250')]
    photos += [(path, 'DICT_APRILTAG_36h11') for path in sorted((folder / 'apriltag').glob('*.jpg'))]
    rows = []
    for path, dictionary in photos:
        gray = cv2.imread(str(path), cv2.IMREAD_GRAYSCALE)
        reference = opencv_markers(gray, dictionary)
        ours = MarkerDetector(dictionary, 'edges', tracking=False).detect(gray)
        row = {'photo': path.name, 'dictionary': dictionary, 'opencv': len(reference), 'aruco_pose': len(ours),
               'recall': 1.0 - len(missing(reference, ours)) / max(len(reference), 1)}
        truth = path.with_suffix('.txt')
        if truth.exists():
            for name, quads in (('aruco_pose', ours.corners), ('opencv', reference.corners)):
                errors = corner_errors(read_apriltag_corners(truth), quads, gray.shape)
                row[name + '_corners'] = {'matched': errors['matched'], 'references': errors['references'],
                                          'median_px': float(np.median(errors['all'])),
                                          'p95_px': float(np.percentile(errors['all'], 95)),
                                          'max_clear_px': float(errors['clear'].max())}
        rows.append(row)
    return rows


def photo_table(rows: list[dict]) -> str:
    """The real photos' table: recall against OpenCV, corners against the AprilTag library's."""
    lines = [f'{"real photo":32} {"OpenCV":>6} {"ours":>5} {"recall":>7}   corners vs AprilTag: '
             f'ours median / p95 / max*   OpenCV SUBPIX median / p95 / max*']
    for r in rows:
        line = f'{r["photo"]:32} {r["opencv"]:6d} {r["aruco_pose"]:5d} {100 * r["recall"]:6.1f}%'
        if 'aruco_pose_corners' in r:
            a, o = r['aruco_pose_corners'], r['opencv_corners']
            line += (f'   {a["median_px"]:.2f} / {a["p95_px"]:.2f} / {a["max_clear_px"]:.2f} px '
                     f'({a["matched"]}/{a["references"]})   {o["median_px"]:.2f} / {o["p95_px"]:.2f} / '
                     f'{o["max_clear_px"]:.2f} px ({o["matched"]}/{o["references"]})')
        lines.append(line)
    lines.append('* max over markers at least a side away from the image edge; corners AprilTag clamped to whole '
                 'pixels are left out')
    return '\n'.join(lines)


def _fixture_photos() -> Path:
    """The workspace's real photos (test/fixtures/aruco), found above this file."""
    for parent in Path(__file__).resolve().parents:
        if (parent / 'test' / 'fixtures' / 'aruco').is_dir():
            return parent / 'test' / 'fixtures' / 'aruco'
    raise FileNotFoundError('test/fixtures/aruco not found; pass --photos')


def main(argv=None) -> int:
    """The bench_aruco command."""
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--sequences', type=int, default=24, help='sequences per resolution')
    parser.add_argument('--length', type=int, default=25, help='frames per sequence')
    parser.add_argument('--imu-noise-deg', type=float, default=0.2, help='attitude noise given to the IMU methods')
    parser.add_argument('--methods', default=','.join(METHODS), help=f'comma-separated, of: {", ".join(METHODS)}')
    parser.add_argument('--camera', default=None, help='bottom camera calibration (default: the installed one)')
    parser.add_argument('--out', default='runs/bench_aruco.json', help='JSON output')
    parser.add_argument('--seed', type=int, default=1)
    parser.add_argument('--photos', default=None, help='folder of the real photos (default: test/fixtures/aruco)')
    args = parser.parse_args(argv)
    unknown = set(args.methods.split(',')) - set(METHODS)
    if unknown:
        parser.error(f'unknown method(s): {", ".join(sorted(unknown))}')
    if args.camera is None:
        from ament_index_python.packages import get_package_share_directory
        args.camera = str(Path(get_package_share_directory('ardrone_sim')) / 'camera' / 'ardrone_bottom.yaml')
    cv2.setNumThreads(1)
    rng = np.random.default_rng(args.seed)
    results = {}
    for resolution, camera in cameras(args.camera).items():
        print(f'rendering {args.sequences} sequences at {resolution} ...', file=sys.stderr, flush=True)
        samples = render_sequences(camera, args.sequences, args.length, rng)
        results[resolution] = {}
        for key in args.methods.split(','):
            r = evaluate(METHODS[key], samples, camera, np.radians(args.imu_noise_deg), np.random.default_rng(7))
            r['name'] = METHODS[key](samples[0].pad).name
            results[resolution][key] = r
    photos = photo_rows(Path(args.photos) if args.photos else _fixture_photos())
    data = {'results': results, 'photos': photos, 'arguments': vars(args), 'paper_hz': PAPER_HZ,
            'opencv': cv2.__version__, 'machine': platform.processor() or platform.machine()}
    print_and_write(data, table, args.out)
    return 0


if __name__ == '__main__':
    sys.exit(main())
