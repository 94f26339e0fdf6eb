"""Command: run the estimator over a folder of images and print one JSON line per image (ids, corners, pose).

Bad input is one line on stderr naming the file and the fault, and exit code 2: a missing folder, a file given as the
folder, an unknown refinement, a camera file that lacks a key, an unusable pad. An image that cannot be decoded, or
whose size the calibration cannot be scaled to, gets a JSON line with its error (exit code 1); a null pose says why.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import cv2
import numpy as np

from .camera import CameraModel
from .detector import REFINEMENTS
from .estimator import PadPoseEstimator
from .frames import BOTTOM_CAMERA_MOUNT, FRONT_CAMERA_MOUNT, quaternion_xyzw, transform
from .pad import PadError, load_pad

IMAGE_SUFFIXES = {'.png', '.jpg', '.jpeg', '.bmp', '.tif', '.tiff', '.pgm', '.ppm'}


def _camera_model(path: str) -> tuple[CameraModel, bool]:
    """A camera_calibration_parsers YAML, or an OpenCV FileStorage file with camera_matrix and distortion_coefficients;
    and whether it gives the image size (FileStorage files do not)."""
    if '!!opencv-matrix' not in Path(path).read_text(errors='replace'):
        try:
            return CameraModel.from_yaml(path), True
        except KeyError as exc:
            raise ValueError(f'{path}: missing key {exc}') from exc
        except (TypeError, AttributeError) as exc:
            raise ValueError(f'{path}: not a camera_calibration_parsers file ({exc})') from exc
    fs = cv2.FileStorage(path, cv2.FILE_STORAGE_READ)
    K, D = fs.getNode('camera_matrix').mat(), fs.getNode('distortion_coefficients').mat()
    if K is None or K.shape != (3, 3):
        raise ValueError(f'{path}: no 3x3 camera_matrix')
    return CameraModel.from_fields(Path(path).stem, 1, 1, K.reshape(-1), np.zeros(5) if D is None else D), False


def main(argv: list[str] | None = None) -> int:
    """The detect_folder command: one JSON line per image; exit code 2 for bad input, 1 for an undecodable image."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('folder', help='folder of images (png, jpg, ...)')
    parser.add_argument('--camera', required=True, help='camera calibration YAML')
    parser.add_argument('--pad', required=True, help='landing pad YAML')
    parser.add_argument('--refinement', default='edges', choices=list(REFINEMENTS), help='corner refinement')
    parser.add_argument('--mount', choices=['bottom', 'front', 'none'], default='none',
                        help='report base_link of the AR.Drone for this camera; none = the camera itself')
    args = parser.parse_args(argv)
    folder = Path(args.folder)
    try:
        if not folder.exists():
            raise ValueError(f'{folder}: no such folder')
        if not folder.is_dir():
            raise ValueError(f'{folder}: a file, not a folder of images')
        pad = load_pad(args.pad)
        camera, sized = _camera_model(args.camera)
    except (PadError, OSError, ValueError, cv2.error) as exc:
        print(f'detect_folder: {exc}', file=sys.stderr)
        return 2
    mount = _mount(args.mount)
    estimator = PadPoseEstimator(pad, args.refinement, tracking=False)
    images = sorted(p for p in folder.iterdir() if p.suffix.lower() in IMAGE_SUFFIXES)
    if not images:
        print(f'detect_folder: {folder}: no images ({", ".join(sorted(IMAGE_SUFFIXES))})', file=sys.stderr)
        return 2
    failures = 0
    for path in images:
        gray = cv2.imread(str(path), cv2.IMREAD_GRAYSCALE)
        try:
            if gray is None:
                raise ValueError('cannot decode image')
            lens = camera.for_image(gray.shape[1], gray.shape[0]) if sized else camera
        except ValueError as exc:
            failures += 1
            print(json.dumps({'image': path.name, 'error': str(exc)}))
            continue
        record = _record(path.name, estimator.process(gray, lens, mount, flying=False))
        if lens is not camera:
            record['calibration_scaled'] = round(lens.width / camera.width, 6)
        print(json.dumps(record))
    return 1 if failures else 0


def _mount(name: str) -> np.ndarray:
    mounts = {'bottom': BOTTOM_CAMERA_MOUNT, 'front': FRONT_CAMERA_MOUNT, 'none': ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))}
    return transform(*mounts[name])


def _record(name: str, result) -> dict:
    record = {'image': name, 'ids': result.detection.ids.tolist(),
              'corners': np.round(result.detection.corners, 3).tolist(), 'pose': None}
    if result.pose is None:
        record['no_pose'] = ('no marker of the pad in view' if not len(result.detection) else
                             'markers found, but no pose fits their corners')
    else:
        record['pose'] = {
            'position': np.round(result.pose.position, 5).tolist(),
            'orientation_xyzw': np.round(quaternion_xyzw(result.pose.rotation), 6).tolist(),
            'rms_px': round(result.pose.camera.rms_px, 4),
            'position_sigma': np.round(np.sqrt(np.diag(result.pose.covariance)[:3]), 5).tolist(),
        }
    return record


if __name__ == '__main__':
    sys.exit(main())
