"""Which views of the board to calibrate from, as cameracalibrator chooses them: each view is placed by four numbers
in [0, 1] (x and y of the board in the image, its size, its skew), a view too near one already taken is a duplicate,
and the spread of the views taken along each of the four is the coverage shown while collecting."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import cv2
import numpy as np

from .board import Board, Corners

# How far apart (sum of the four) two views must be to both count, and the spread along x, y, size and skew
# that counts as full coverage: cameracalibrator's figures.
DUPLICATE_DISTANCE = 0.2
FULL_SPREAD = (0.7, 0.7, 0.4, 0.5)
ENOUGH_VIEWS = 40  # live collection stops here, or once every spread is full
MAX_BLUR = 3.0  # px: a corner's edge rising over more than this (estimateChessboardSharpness) is a blurred view


@dataclass(frozen=True)
class View:
    """One view taken: its name (file, or bag time), the corners, and where it places the board."""

    name: str
    corners: Corners
    placement: tuple[float, float, float, float]  # x, y, size, skew


def placement(board: Board, corners: Corners, width: int, height: int) -> tuple[float, float, float, float]:
    """x, y, size and skew of the board in a width x height image, each in [0, 1]: where its outline lies (its
    outer corners through the homography, so a board seen in part counts as a whole), how much of the image it
    covers, and how far its top-left angle is from square."""
    h, _ = cv2.findHomography(corners.object_points[:, :2], corners.image_points)
    w_m, h_m = board.extent
    low = corners.object_points.min(axis=0)
    outline = np.array([[0, 0], [w_m, 0], [w_m, h_m], [0, h_m]], np.float32) + low[:2]
    quad = cv2.perspectiveTransform(outline.reshape(-1, 1, 2), h).reshape(-1, 2)
    area = abs(cv2.contourArea(quad.astype(np.float32)))
    border = math.sqrt(area)
    x = float(np.clip((quad[:, 0].mean() - border / 2) / max(width - border, 1.0), 0.0, 1.0))
    y = float(np.clip((quad[:, 1].mean() - border / 2) / max(height - border, 1.0), 0.0, 1.0))
    size = math.sqrt(area / (width * height))
    a, b = quad[1] - quad[0], quad[3] - quad[0]
    angle = math.acos(float(np.clip(a @ b / (np.linalg.norm(a) * np.linalg.norm(b)), -1.0, 1.0)))
    skew = min(1.0, 2.0 * abs(math.pi / 2 - angle))
    return x, y, float(min(size, 1.0)), skew


def blur(board: Board, corners: Corners, gray: np.ndarray) -> float | None:
    """How many pixels a corner's edge takes to rise (OpenCV's estimateChessboardSharpness) on a chessboard; None
    for a ChArUco board, whose markers cross the lines between corners that the estimate scans."""
    if board.pattern != 'chessboard':
        return None
    result, _ = cv2.estimateChessboardSharpness(gray, board.grid, corners.image_points.reshape(-1, 1, 2))
    return float(result[0])


@dataclass
class Collection:
    """The views taken so far and those refused, with why; add() decides for each new one."""

    board: Board
    max_blur: float = MAX_BLUR
    size: tuple[int, int] | None = None  # width, height of the first image
    views: list[View] = field(default_factory=list)
    refused: list[tuple[str, str]] = field(default_factory=list)

    def add(self, name: str, gray: np.ndarray) -> View | None:
        """Take this image's view if the board is in it, sharp and not a near duplicate; else say why it was not.
        An image of another size than the first is an error: the calibration is of one image size."""
        height, width = gray.shape[:2]
        if self.size is None:
            self.size = (width, height)
        elif self.size != (width, height):
            raise ValueError(f'{name}: {width}x{height}, while the first image was {self.size[0]}x{self.size[1]} '
                             f'(a calibration is for one image size)')
        corners = self.board.find(gray)
        if isinstance(corners, str):
            return self._refuse(name, corners)
        edge = blur(self.board, corners, gray)
        if edge is not None and edge > self.max_blur:
            return self._refuse(name, f'blurred (edges {edge:.1f} px wide, at most {self.max_blur:.1f})')
        where = placement(self.board, corners, width, height)
        nearest = min((sum(abs(a - b) for a, b in zip(where, v.placement)) for v in self.views), default=math.inf)
        if nearest < DUPLICATE_DISTANCE:
            return self._refuse(name, f'a near duplicate (placement {nearest:.2f} from a view taken, at least '
                                      f'{DUPLICATE_DISTANCE})')
        view = View(name, corners, where)
        self.views.append(view)
        return view

    def _refuse(self, name: str, why: str) -> None:
        self.refused.append((name, why))
        return None

    def coverage(self) -> dict[str, float]:
        """How much of the full spread along x, y, size and skew the views taken have, each in [0, 1]."""
        names = ('x', 'y', 'size', 'skew')
        if not self.views:
            return dict.fromkeys(names, 0.0)
        spread = np.ptp(np.array([v.placement for v in self.views]), axis=0)
        return {n: float(min(s / full, 1.0)) for n, s, full in zip(names, spread, FULL_SPREAD)}

    def full(self) -> bool:
        """Every spread full: enough to stop collecting (or at ENOUGH_VIEWS views)."""
        return all(c >= 1.0 for c in self.coverage().values())

    def progress(self) -> str:
        """One line of the coverage so far, as the collector prints it."""
        bars = ' '.join(f'{n} {"#" * round(10 * c):.<10}' for n, c in self.coverage().items())
        return f'{len(self.views)} views taken, {len(self.refused)} refused; {bars}'
