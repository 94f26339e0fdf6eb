"""The calibration board, named as camera_calibration's cameracalibrator names it (--pattern, --size, --square,
--charuco_marker_size, --aruco_dict), and its corners found in a grey image: each with the point of the board it is."""
from __future__ import annotations

import re
from dataclasses import dataclass

import cv2
import numpy as np

DICTIONARIES = {f'{n}x{n}_{count}': getattr(cv2.aruco, f'DICT_{n}X{n}_{count}')
                for n in (4, 5, 6, 7) for count in (50, 100, 250, 1000)}
DICTIONARIES['aruco_original'] = cv2.aruco.DICT_ARUCO_ORIGINAL
PATTERNS = ('chessboard', 'charuco')
MIN_CORNERS = 8  # fewer corners of a ChArUco board in a view do not pin its pose (and the lens) well


class BoardError(ValueError):
    """A board that cannot be made from the options given; the message names the option."""


def parse_size(text: str) -> tuple[int, int]:
    """'8x6' as (8, 6); BoardError naming --size for anything else."""
    match = re.fullmatch(r'\s*(\d+)\s*[xX]\s*(\d+)\s*', text)
    if not match or min(int(match[1]), int(match[2])) < 2:
        raise BoardError(f'--size {text!r}: expected NxM with N and M at least 2, e.g. 8x6')
    return int(match[1]), int(match[2])


@dataclass(frozen=True)
class Corners:
    """A board found in a view: image points (N x 2, px), the board's points they are (N x 3, m), and whether the
    whole board was found (a chessboard always is; a ChArUco board may be seen in part)."""

    image_points: np.ndarray
    object_points: np.ndarray
    complete: bool


class Board:
    """A chessboard (columns x rows interior corners) or a ChArUco board (columns x rows squares), square m wide."""

    def __init__(self, pattern: str, size: tuple[int, int], square: float, marker: float = 0.0,
                 dictionary: str = '4x4_50'):
        if pattern not in PATTERNS:
            raise BoardError(f'--pattern {pattern!r}: expected one of {", ".join(PATTERNS)}')
        if not square > 0.0:
            raise BoardError(f'--square {square}: the square size must be positive (m)')
        self.pattern, self.size, self.square = pattern, size, square
        columns, rows = size
        self.window = 0.25  # the corner refinement's half-window, per nearest corner's distance (refine)
        if pattern == 'chessboard':
            self.grid = size
            self._points = np.array([[c * square, r * square, 0.0] for r in range(rows) for c in range(columns)],
                                    np.float32)
            return
        if dictionary not in DICTIONARIES:
            raise BoardError(f'--aruco_dict {dictionary!r}: unknown (known: {", ".join(DICTIONARIES)})')
        if not 0.0 < marker < square:
            raise BoardError(f'--charuco_marker_size {marker}: must be positive and smaller than --square {square}')
        markers = cv2.aruco.getPredefinedDictionary(DICTIONARIES[dictionary])
        if columns * rows // 2 > markers.bytesList.shape[0]:
            raise BoardError(f'--aruco_dict {dictionary}: {markers.bytesList.shape[0]} markers, too few for a '
                             f'{columns}x{rows} board ({columns * rows // 2})')
        self.grid = (columns - 1, rows - 1)
        self.window = min(self.window, 0.6 * (square - marker) / (2 * square))  # short of the markers' edges
        self._charuco = cv2.aruco.CharucoBoard(size, square, marker, markers)
        self._detector = cv2.aruco.CharucoDetector(self._charuco)
        self._points = np.asarray(self._charuco.getChessboardCorners(), np.float32)

    @property
    def extent(self) -> tuple[float, float]:
        """The width and height (m) its corners span."""
        span = self._points.max(axis=0) - self._points.min(axis=0)
        return float(span[0]), float(span[1])

    @property
    def corner_count(self) -> int:
        """How many corners the whole board has."""
        return len(self._points)

    def object_points(self, ids: np.ndarray | None = None) -> np.ndarray:
        """The board's corners (N x 3, m): all of them in OpenCV's order, or those of the ChArUco corner ids."""
        return self._points if ids is None else self._points[np.asarray(ids, int)]

    def charuco_detector(self) -> cv2.aruco.CharucoDetector:
        """OpenCV's detector of this ChArUco board."""
        return self._detector

    def find(self, gray: np.ndarray) -> Corners | str:
        """The board's corners in a mono8 image, or why there are none to use ('no board', 'too few corners')."""
        if self.pattern == 'chessboard':
            found, corners = cv2.findChessboardCornersSB(gray, self.size, flags=cv2.CALIB_CB_ACCURACY
                                                         | cv2.CALIB_CB_NORMALIZE_IMAGE)
            if not found:
                return 'no board'
            return Corners(refine(gray, corners.reshape(-1, 2), self.window), self._points, True)
        corners, ids, _, _ = self._detector.detectBoard(gray)
        if ids is None or len(ids) == 0:
            return 'no board'
        if len(ids) < MIN_CORNERS:
            return f'too few corners ({len(ids)} of {self.corner_count}, at least {MIN_CORNERS})'
        order = np.argsort(ids.ravel())
        return Corners(refine(gray, corners.reshape(-1, 2)[order], self.window), self._points[ids.ravel()[order]],
                       len(ids) == self.corner_count)


def refine(gray: np.ndarray, corners: np.ndarray, window: float) -> np.ndarray:
    """The corners refined to the saddle of their edges (cornerSubPix) in a half-window of `window` times the
    nearest corners' distance: larger windows take in the next square's edges (or a ChArUco marker's) and bias the
    corner (OpenCV's usual 11 px costs a 0.7 px RMS calibration on a board 30 px a square), smaller ones see too
    little edge."""
    points = np.asarray(corners, np.float32).reshape(-1, 2)
    gaps = np.linalg.norm(points[:, None] - points[None], axis=2)
    np.fill_diagonal(gaps, np.inf)
    half = int(np.clip(round(window * float(gaps.min())), 2, 10))
    criteria = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 100, 1e-4)
    return cv2.cornerSubPix(gray, points.reshape(-1, 1, 2).copy(), (half, half), (-1, -1), criteria).reshape(-1, 2)
