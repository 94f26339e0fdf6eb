"""Detections compared with a plain OpenCV detector and with reference corners: recall and corner error, for the
tests and the benchmark on real photos."""
from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from .detector import Detection, detector_parameters
from .pad import dictionary_by_name


def opencv_markers(gray: np.ndarray, dictionary: str) -> Detection:
    """What a plain cv2.aruco.ArucoDetector finds: defaults, SUBPIX, minDistanceToBorder 0."""
    corners, ids, _ = cv2.aruco.ArucoDetector(dictionary_by_name(dictionary),
                                              detector_parameters('subpix')).detectMarkers(gray)
    if ids is None or not len(ids):
        return Detection.empty()
    return Detection(np.asarray(ids).reshape(-1).astype(np.int64), np.asarray(corners, float).reshape(-1, 4, 2))


def missing(reference: Detection, found: Detection, tolerance: float = 3.0) -> list[int]:
    """Indices of reference's markers that found lacks: no marker of the same id whose centre is within tolerance px."""
    return [k for k, (i, quad) in enumerate(zip(reference.ids, reference.corners))
            if not any(j == i and np.abs(q.mean(axis=0) - quad.mean(axis=0)).max() < tolerance
                       for j, q in zip(found.ids, found.corners))]


def read_apriltag_corners(path: str | Path) -> list[np.ndarray]:
    """The AprilTag library's detections, a marker a line `id, (x y) (x y) (x y) (x y)`, as written (its pixel
    centres at +0.5: subtract 0.5 for OpenCV's convention)."""
    quads = []
    for line in Path(path).read_text().splitlines():
        numbers = [float(v) for v in line.replace('(', ' ').replace(')', ' ').replace(',', ' ').split()[1:]]
        quads.append(np.array(numbers).reshape(4, 2))
    return quads


def nearest_quad(truth: np.ndarray, quads, tolerance: float = 3.0) -> np.ndarray | None:
    """The detected quad closest to truth over both libraries' corner orders, in truth's order; None beyond
    tolerance px."""
    candidates = [np.roll(q[::-1] if flip else q, shift, axis=0) for q in quads for flip in (False, True)
                  for shift in range(4)]
    best = min(candidates, key=lambda q: np.abs(q - truth).max(), default=None)
    return best if best is not None and np.abs(best - truth).max() < tolerance else None


def corner_errors(raw_quads: list[np.ndarray], quads, image_shape: tuple[int, int]) -> dict:
    """Corner errors (px) against AprilTag's raw corners, for the markers whose reference corners are all sub-pixel
    (whole numbers are the library's clamps, not measurements): all of them, and those at least a side away from the
    image edge, where the outer edge can be fitted across; and how many references were matched."""
    every, clear, matched = [], [], 0
    for raw in raw_quads:
        truth = raw - 0.5
        found = nearest_quad(truth, quads)
        if found is None:
            continue
        matched += 1
        if not (np.abs(raw % 1.0) > 1e-6).all():
            continue
        errors = np.linalg.norm(found - truth, axis=1)
        every.append(errors)
        side = np.linalg.norm(truth[1] - truth[0])
        if truth.min() > side and truth[:, 0].max() < image_shape[1] - side and \
                truth[:, 1].max() < image_shape[0] - side:
            clear.append(errors)
    return {'matched': matched, 'references': len(raw_quads), 'all': _joined(every), 'clear': _joined(clear)}


def _joined(parts: list[np.ndarray]) -> np.ndarray:
    return np.concatenate(parts) if parts else np.zeros(0)
