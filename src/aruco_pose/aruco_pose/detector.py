"""Marker detection with cv2.aruco.ArucoDetector, and tracking: look first in a window around the last detection.

Tracking crops a window around the markers found in the previous frame and shrinks it so the markers are about
`track_marker_px` wide, detects there with a single threshold pass, and refines the corners on the full-resolution
image. The cost per frame then hardly depends on range. Nothing found in the window -> the full frame.

Refinements: OpenCV's none, subpix, contour and apriltag, and `edges` (edges.py): OpenCV finds the markers unrefined,
then the four outer edges are fitted in undistorted coordinates; a marker whose edges cannot be fitted gets
cornerSubPix instead (counted in edge_fallbacks), never its unrefined corners. With `edges` the full frame is searched
coarse to fine: first at half resolution (near and mid-range markers), then, unless that found every marker wanted,
at full resolution with OpenCV's own thresholds (small, far ones, and any the coarse pass missed), so no marker that
a plain ArucoDetector finds is lost.
"""
from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from .edges import refine_edges
from .pad import dictionary_by_name

REFINEMENTS = {
    'none': cv2.aruco.CORNER_REFINE_NONE,
    'subpix': cv2.aruco.CORNER_REFINE_SUBPIX,
    'contour': cv2.aruco.CORNER_REFINE_CONTOUR,
    'apriltag': cv2.aruco.CORNER_REFINE_APRILTAG,
    'edges': cv2.aruco.CORNER_REFINE_NONE,
}


@dataclass(frozen=True)
class Detection:
    """Markers found in one image: ids (N,) and corners (N, 4, 2) in pixels, OpenCV's corner order."""

    ids: np.ndarray
    corners: np.ndarray
    tracked: bool = False

    @classmethod
    def empty(cls) -> Detection:
        """A detection of nothing."""
        return cls(np.zeros(0, np.int64), np.zeros((0, 4, 2)))

    def __len__(self) -> int:
        return len(self.ids)


def detector_parameters(refinement: str = 'edges', min_distance_to_border: int = 0) -> cv2.aruco.DetectorParameters:
    """ArucoDetector parameters for one of REFINEMENTS.

    minDistanceToBorder is 0: OpenCV 4.12+ otherwise drops a marker whose white margin touches the image edge, which
    is what the bottom camera sees in the last half metre of a landing.
    """
    if refinement not in REFINEMENTS:
        raise ValueError(f'corner_refinement: unknown method {refinement!r} (known: {", ".join(REFINEMENTS)})')
    params = cv2.aruco.DetectorParameters()
    params.cornerRefinementMethod = REFINEMENTS[refinement]
    params.minDistanceToBorder = min_distance_to_border
    return params


def _coarse_parameters(image_shape: tuple[int, int], min_perimeter_px: float,
                       max_window: int) -> cv2.aruco.DetectorParameters:
    """Unrefined detection with threshold windows 3 .. max_window px. Candidates shorter than min_perimeter_px are not
    worth decoding (the floor's texture makes thousands of them in a small image, and they cost more than the rest)."""
    params = detector_parameters('none')
    params.adaptiveThreshWinSizeMax = max_window
    params.minMarkerPerimeterRate = max(params.minMarkerPerimeterRate, min_perimeter_px / max(image_shape))
    return params


def _window_parameters() -> cv2.aruco.DetectorParameters:
    """One threshold pass sized for markers of about track_marker_px, which fill most of the window."""
    params = detector_parameters('none')
    params.adaptiveThreshWinSizeMin = 7
    params.adaptiveThreshWinSizeMax = 7
    params.adaptiveThreshWinSizeStep = 4
    return params


class MarkerDetector:
    """Finds the markers of one dictionary, optionally tracking them from frame to frame."""

    def __init__(self, dictionary: str, refinement: str = 'edges', tracking: bool = True,
                 track_margin: float = 0.6, track_marker_px: float = 40.0, wanted_ids=None):
        aruco_dictionary = dictionary_by_name(dictionary)
        self._detector = cv2.aruco.ArucoDetector(aruco_dictionary, detector_parameters(refinement))
        self._window_params = _window_parameters()
        self._window_detector = cv2.aruco.ArucoDetector(aruco_dictionary, self._window_params)
        self._dictionary = aruco_dictionary
        self._coarse_detectors: dict[tuple, cv2.aruco.ArucoDetector] = {}
        self._cells = aruco_dictionary.markerSize + 2
        self.refinement = refinement
        # AprilTag's refinement puts pixel centres at (0.5, 0.5), OpenCV at (0, 0): shift its corners back.
        self._offset = -0.5 if refinement == 'apriltag' else 0.0
        self.tracking = tracking
        self.track_margin = track_margin
        self.track_marker_px = track_marker_px
        self._wanted = None if wanted_ids is None else {int(i) for i in wanted_ids}
        self._last: Detection | None = None
        self.full_frame_runs = 0
        self.window_runs = 0
        self.edge_fallbacks = 0

    def reset(self) -> None:
        """Forget the last detection, e.g. when the camera changes."""
        self._last = None

    def detect(self, gray: np.ndarray, K: np.ndarray | None = None, D: np.ndarray | None = None) -> Detection:
        """Markers in a mono8 image: in the tracking window when possible, else in the full frame.

        K and D (the camera's intrinsics) let the `edges` refinement fit straight edges in undistorted coordinates.
        """
        found = Detection.empty()
        if self.tracking and self._last is not None and len(self._last):
            found = self._detect_in_window(gray, self._last, K, D)
        if not len(found):
            self.full_frame_runs += 1
            found = self._detect_full_frame(gray, K, D)
        self._last = found if len(found) else None
        return found

    def _detect_full_frame(self, gray: np.ndarray, K, D) -> Detection:
        if self.refinement != 'edges':
            return self._detect(self._detector, gray, (self._offset, self._offset))
        found = Detection.empty()
        if min(gray.shape) >= 200:  # half resolution, windows 3 and 13 px: near and mid-range markers, cheaply
            half = cv2.resize(gray, None, fx=0.5, fy=0.5, interpolation=cv2.INTER_AREA)
            found = self._detect(self._coarse(half.shape, 32.0, 13), half, scale=0.5)
        if self._wanted is None or not self._wanted <= set(found.ids.tolist()):
            # Full resolution with OpenCV's three windows: small, far markers and whatever the half pass missed.
            found = _merge(self._detect(self._coarse(gray.shape, 16.0, 23), gray), found)
        if len(found):
            found = Detection(found.ids, self._fit_edges(gray, found.corners, K, D))
        return found

    def _fit_edges(self, gray: np.ndarray, corners: np.ndarray, K, D) -> np.ndarray:
        """The edge fit, and cornerSubPix for each marker it could not fit (counted)."""
        refined, fitted = refine_edges(gray, corners, self._cells, K, D)
        if not fitted.all():
            self.edge_fallbacks += int((~fitted).sum())
            refined[~fitted] = _subpix(gray, refined[~fitted])
        return refined

    def _coarse(self, shape: tuple[int, int], min_perimeter_px: float, max_window: int) -> cv2.aruco.ArucoDetector:
        key = (shape, min_perimeter_px, max_window)
        if key not in self._coarse_detectors:
            self._coarse_detectors[key] = cv2.aruco.ArucoDetector(
                self._dictionary, _coarse_parameters(shape, min_perimeter_px, max_window))
        return self._coarse_detectors[key]

    def _detect(self, detector: cv2.aruco.ArucoDetector, gray: np.ndarray, offset=(0.0, 0.0),
                scale: float = 1.0) -> Detection:
        """Markers found by detector in gray, whose pixels are those of the full image scaled by scale and shifted
        by offset; corners are returned in full-image pixels."""
        corners, ids, _ = detector.detectMarkers(gray)
        if ids is None or len(ids) == 0:
            return Detection.empty()
        ids = np.asarray(ids).reshape(-1).astype(np.int64)
        corners = np.asarray(corners, dtype=np.float64).reshape(-1, 4, 2)
        corners = (corners + 0.5) / scale - 0.5 + np.asarray(offset)  # pixel centres of a resized image
        if self._wanted is not None:
            keep = [i for i, marker_id in enumerate(ids) if marker_id in self._wanted]
            ids, corners = ids[keep], corners[keep]
        return Detection(ids, corners)

    def _detect_in_window(self, gray: np.ndarray, last: Detection, K, D) -> Detection:
        self.window_runs += 1
        pts = last.corners.reshape(-1, 2)
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        margin = self.track_margin * (hi - lo).max() + 8.0
        x0, y0 = np.maximum(np.floor(lo - margin), 0).astype(int)
        x1 = int(min(np.ceil(hi[0] + margin), gray.shape[1]))
        y1 = int(min(np.ceil(hi[1] + margin), gray.shape[0]))
        if x1 - x0 < 16 or y1 - y0 < 16:
            return Detection.empty()
        window = gray[y0:y1, x0:x1]
        side = float(np.sqrt(((last.corners - last.corners[:, [1, 2, 3, 0]]) ** 2).sum(axis=2).min()))
        scale = min(1.0, self.track_marker_px / max(side, 1.0))
        small = window if scale >= 0.999 else cv2.resize(window, None, fx=scale, fy=scale,
                                                          interpolation=cv2.INTER_AREA)
        # Only candidates at least half the size the markers had are worth decoding; small ones get a second,
        # finer threshold pass.
        self._window_params.minMarkerPerimeterRate = min(0.9, 2.0 * side * scale / max(small.shape))
        self._window_params.adaptiveThreshWinSizeMin = 3 if side * scale < 30.0 else 7
        self._window_detector.setDetectorParameters(self._window_params)
        found = self._detect(self._window_detector, small, (x0, y0), scale)
        if not len(found):
            return found
        return Detection(found.ids, self._refine(gray, found.corners, scale, K, D), tracked=True)

    def _refine(self, gray: np.ndarray, corners: np.ndarray, scale: float, K, D) -> np.ndarray:
        """Full-resolution refinement of corners found in a (possibly shrunk) tracking window."""
        if self.refinement == 'edges':
            return self._fit_edges(gray, corners, K, D)
        if self.refinement == 'none':
            return corners
        return _subpix(gray, corners, max(3, int(round(1.5 / scale))))


def _subpix(gray: np.ndarray, corners: np.ndarray, half: int | None = None) -> np.ndarray:
    """cornerSubPix on every corner of corners (N, 4, 2); the window's half size defaults to a tenth of the marker's
    shortest side (at least 3 px), as OpenCV's detector sizes it."""
    if not len(corners):
        return corners
    if half is None:
        side = np.sqrt(((corners - corners[:, [1, 2, 3, 0]]) ** 2).sum(axis=2)).min()
        half = max(3, int(round(side / 10)))
    pts = corners.reshape(-1, 1, 2).astype(np.float32)
    criteria = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 30, 0.01)
    cv2.cornerSubPix(gray, pts, (half, half), (-1, -1), criteria)
    return pts.reshape(-1, 4, 2).astype(np.float64)


def _merge(primary: Detection, extra: Detection) -> Detection:
    """primary's markers, and those of extra that primary does not have (no marker of the same id whose centre lies
    within half a side of it)."""
    if not len(extra):
        return primary
    keep = []
    for k, (marker_id, quad) in enumerate(zip(extra.ids, extra.corners)):
        centre, side = quad.mean(axis=0), np.linalg.norm(quad[1] - quad[0])
        same = [q for i, q in zip(primary.ids, primary.corners) if i == marker_id]
        if all(np.linalg.norm(q.mean(axis=0) - centre) > 0.5 * side for q in same):
            keep.append(k)
    if not keep:
        return primary
    return Detection(np.concatenate([primary.ids, extra.ids[keep]]),
                     np.concatenate([primary.corners, extra.corners[keep]]))
