"""Marker detection with cv2.aruco.ArucoDetector, and tracking: look first in a window around the last detection.

Tracking crops a window around the markers found in the previous frame and, when they are large, shrinks the window so
the markers are about `track_marker_px` wide before detecting; the corners are then refined on the full-resolution
pixels. This keeps the cost per frame nearly constant at any range. Nothing found in the window -> full frame.
"""
from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from .pad import dictionary_by_name

REFINEMENTS = {
    'none': cv2.aruco.CORNER_REFINE_NONE,
    'subpix': cv2.aruco.CORNER_REFINE_SUBPIX,
    'contour': cv2.aruco.CORNER_REFINE_CONTOUR,
    'apriltag': cv2.aruco.CORNER_REFINE_APRILTAG,
}


@dataclass(frozen=True)
class Detection:
    """Markers found in one image: ids (N,) and corners (N, 4, 2) in pixels, OpenCV's corner order."""

    ids: np.ndarray
    corners: np.ndarray
    tracked: bool = False

    @classmethod
    def empty(cls) -> Detection:
        return cls(np.zeros(0, np.int64), np.zeros((0, 4, 2)))

    def __len__(self) -> int:
        return len(self.ids)


def detector_parameters(refinement: str = 'subpix', min_distance_to_border: int = 1) -> cv2.aruco.DetectorParameters:
    """ArucoDetector parameters with the chosen corner refinement (none, subpix, contour, apriltag)."""
    if refinement not in REFINEMENTS:
        raise ValueError(f'corner_refinement: unknown method {refinement!r} (known: {", ".join(REFINEMENTS)})')
    params = cv2.aruco.DetectorParameters()
    params.cornerRefinementMethod = REFINEMENTS[refinement]
    params.minDistanceToBorder = min_distance_to_border
    return params


class MarkerDetector:
    """Finds the markers of one dictionary, optionally tracking them from frame to frame."""

    def __init__(self, dictionary: str, refinement: str = 'subpix', tracking: bool = True,
                 track_margin: float = 0.6, track_marker_px: float = 80.0, wanted_ids=None):
        self._detector = cv2.aruco.ArucoDetector(dictionary_by_name(dictionary),
                                                 detector_parameters(refinement))
        self._coarse = cv2.aruco.ArucoDetector(dictionary_by_name(dictionary), detector_parameters('none'))
        self._refine = refinement != 'none'
        self.tracking = tracking
        self.track_margin = track_margin
        self.track_marker_px = track_marker_px
        self._wanted = None if wanted_ids is None else np.asarray(sorted(wanted_ids))
        self._last: Detection | None = None
        self.full_frame_runs = 0
        self.window_runs = 0

    def reset(self) -> None:
        """Forget the last detection, e.g. when the camera changes."""
        self._last = None

    def detect(self, gray: np.ndarray) -> Detection:
        """Markers in a mono8 image: in the tracking window when possible, else in the full frame."""
        found = Detection.empty()
        if self.tracking and self._last is not None and len(self._last):
            found = self._detect_in_window(gray, self._last)
        if not len(found):
            found = self._detect(self._detector, gray)
            self.full_frame_runs += 1
        self._last = found if len(found) else None
        return found

    def _detect(self, detector: cv2.aruco.ArucoDetector, gray: np.ndarray,
                offset=(0.0, 0.0), scale: float = 1.0) -> Detection:
        corners, ids, _ = detector.detectMarkers(gray)
        if ids is None or len(ids) == 0:
            return Detection.empty()
        ids = np.asarray(ids).reshape(-1).astype(np.int64)
        corners = np.asarray(corners, dtype=np.float64).reshape(-1, 4, 2) / scale + np.asarray(offset)
        if self._wanted is not None:
            keep = np.isin(ids, self._wanted)
            ids, corners = ids[keep], corners[keep]
        return Detection(ids, corners)

    def _detect_in_window(self, gray: np.ndarray, last: Detection) -> Detection:
        self.window_runs += 1
        pts = last.corners.reshape(-1, 2)
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        pad = self.track_margin * (hi - lo).max() + 8.0
        x0, y0 = np.maximum(np.floor(lo - pad), 0).astype(int)
        x1 = int(min(np.ceil(hi[0] + pad), gray.shape[1]))
        y1 = int(min(np.ceil(hi[1] + pad), gray.shape[0]))
        window = gray[y0:y1, x0:x1]
        side = min(np.linalg.norm(np.diff(c, axis=0, append=c[:1]), axis=1).min() for c in last.corners)
        scale = min(1.0, self.track_marker_px / max(side, 1.0))
        if scale >= 0.999:
            found = self._detect(self._detector, window, (x0, y0))
        else:
            small = cv2.resize(window, None, fx=scale, fy=scale, interpolation=cv2.INTER_AREA)
            found = self._detect(self._coarse, small, (x0, y0), scale)
            if len(found) and self._refine:
                found = Detection(found.ids, self._subpixel(window, found.corners - (x0, y0), scale) + (x0, y0))
        return Detection(found.ids, found.corners, tracked=True) if len(found) else found

    @staticmethod
    def _subpixel(window: np.ndarray, corners: np.ndarray, scale: float) -> np.ndarray:
        """Refine coarse corners (found at reduced scale) on the full-resolution window."""
        half = max(3, int(round(1.5 / scale)))
        pts = corners.reshape(-1, 1, 2).astype(np.float32)
        criteria = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 30, 0.01)
        cv2.cornerSubPix(window, pts, (half, half), (-1, -1), criteria)
        return pts.reshape(-1, 4, 2).astype(np.float64)
