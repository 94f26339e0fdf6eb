"""Renders a printed calibration board (a chessboard or a ChArUco board) through a known lens, as ground truth for
calibrating a camera: every supersampled pixel's ray is undistorted exactly (plumb_bob), cut with the board's plane
and looked up in the board's printed image, so the lens that made the views is known to the last digit.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

PAPER = 235.0  # the white of the sheet around the board
BACKGROUND = 90.0  # what lies behind the sheet
INK = 25.0


@dataclass(frozen=True)
class Lens:
    """A pinhole camera with plumb_bob distortion: image size, K, D (k1, k2, p1, p2, k3)."""

    width: int
    height: int
    K: np.ndarray
    D: np.ndarray


# Two lenses with strong plumb_bob distortion that calibrate is tested and benchmarked on: a wide 4:3 one with barrel
# distortion, and a 16:9 one like the AR.Drone's front camera, decentred.
LENSES = {
    'wide': Lens(640, 480, np.array([[560.0, 0, 322.5], [0, 558.0, 238.2], [0, 0, 1]]),
                 np.array([-0.38, 0.16, 0.0012, -0.0008, 0.0])),
    'front': Lens(640, 360, np.array([[575.0, 0, 309.4], [0, 573.5, 187.6], [0, 0, 1]]),
                  np.array([-0.52, 0.31, -0.0015, 0.0021, 0.0])),
}


@dataclass(frozen=True)
class PrintedBoard:
    """A board's printed image: grey levels, the metres per texel, and where the board's object point (0, 0, 0) lies
    in the image, in texels from its top-left corner."""

    image: np.ndarray
    texel: float
    origin: tuple[float, float]


def printed_chessboard(columns: int, rows: int, square: float, texels_per_square: int = 40) -> PrintedBoard:
    """A chessboard of columns x rows interior corners (OpenCV's pattern size) on a sheet one square wider each way."""
    n = texels_per_square
    cells = np.indices((rows + 3, columns + 3)).sum(axis=0) % 2 == 1
    cells[[0, -1], :] = cells[:, [0, -1]] = False  # the sheet's white margin
    image = np.where(np.kron(cells, np.ones((n, n), bool)), INK, PAPER).astype(np.float32)
    return PrintedBoard(image, square / n, (2.0 * n, 2.0 * n))


def printed_charuco(board: cv2.aruco.CharucoBoard, texels_per_square: int = 60) -> PrintedBoard:
    """A ChArUco board as OpenCV draws it, on a sheet one square wider each way; object points as the board's."""
    columns, rows = board.getChessboardSize()
    n = texels_per_square
    drawn = board.generateImage((columns * n, rows * n), marginSize=0, borderBits=1)
    image = np.full(((rows + 2) * n, (columns + 2) * n), PAPER, np.float32)
    image[n:-n, n:-n] = np.where(drawn > 127, PAPER, INK)
    return PrintedBoard(image, board.getSquareLength() / n, (float(n), float(n)))  # its outer corner: (0, 0, 0)


class BoardRenderer:
    """Grey images of one printed board seen through one lens from a given pose (board to camera: rvec, tvec)."""

    def __init__(self, lens: Lens, board: PrintedBoard, supersample: int = 3):
        self.lens, self.board, self.supersample = lens, board, supersample
        s = supersample
        offsets = (np.arange(s) + 0.5) / s - 0.5
        us = (np.arange(lens.width)[:, None] + offsets).reshape(-1)
        vs = (np.arange(lens.height)[:, None] + offsets).reshape(-1)
        uu, vv = np.meshgrid(us, vs)
        rays = undistorted(uu.ravel(), vv.ravel(), lens.K, lens.D)
        self._rx, self._ry = (np.ascontiguousarray(rays[:, k], np.float32) for k in (0, 1))  # (x, y, 1) each

    def render(self, rvec: np.ndarray, tvec: np.ndarray, noise_sigma: float = 0.0, blur_sigma: float = 0.0,
               rng: np.random.Generator | None = None) -> np.ndarray:
        """A mono8 view of the board placed at rvec, tvec (OpenCV's: a board point X goes to R X + t)."""
        R = cv2.Rodrigues(np.asarray(rvec, float))[0]
        origin = -R.T @ np.asarray(tvec, float).reshape(3)
        rx, ry, f = self._rx, self._ry, R.astype(np.float32)
        dz = f[0, 2] * rx + f[1, 2] * ry + f[2, 2]  # each ray turned into the board's frame: R^T (x, y, 1)
        hits = dz * np.float32(-origin[2]) > 0
        lam = np.float32(-origin[2]) / np.where(hits, dz, np.float32(1.0))
        x = (f[0, 0] * rx + f[1, 0] * ry + f[2, 0]) * lam + np.float32(origin[0])
        y = (f[0, 1] * rx + f[1, 1] * ry + f[2, 1]) * lam + np.float32(origin[1])
        b = self.board
        u = np.where(hits, x / b.texel + b.origin[0] - 0.5, -10.0).astype(np.float32)
        v = np.where(hits, y / b.texel + b.origin[1] - 0.5, -10.0).astype(np.float32)
        s, shape = self.supersample, (self.lens.height * self.supersample, self.lens.width * self.supersample)
        value = cv2.remap(b.image, u.reshape(shape), v.reshape(shape), cv2.INTER_LINEAR,
                          borderMode=cv2.BORDER_CONSTANT, borderValue=BACKGROUND)
        image = value.reshape(self.lens.height, s, self.lens.width, s).mean(axis=(1, 3))
        if blur_sigma > 0.0:
            image = cv2.GaussianBlur(image, (0, 0), blur_sigma)
        if noise_sigma > 0.0:
            image = image + (rng or np.random.default_rng()).normal(0.0, noise_sigma, image.shape)
        return np.clip(np.rint(image), 0, 255).astype(np.uint8)


def undistorted(u: np.ndarray, v: np.ndarray, K: np.ndarray, D: np.ndarray) -> np.ndarray:
    """The unit-depth rays (x, y) that plumb_bob D and K put at pixels (u, v), solved by Newton's method to 1e-12
    (cv2.undistortPoints' fixed point needs hundreds of rounds, and seconds, at a strong lens's corners);
    ValueError where it does not converge (past where the lens folds back)."""
    k1, k2, p1, p2, k3 = (float(c) for c in np.pad(np.ravel(D), (0, 5))[:5])
    yd = (v - K[1, 2]) / K[1, 1]
    xd = (u - K[0, 2] - K[0, 1] * yd) / K[0, 0]
    x, y = xd.copy(), yd.copy()
    for _ in range(30):
        r2 = x * x + y * y
        radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3))
        g = k1 + r2 * (2 * k2 + 3 * k3 * r2)  # d radial / d r2
        ex = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x) - xd
        ey = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y - yd
        a = radial + 2 * g * x * x + 2 * p1 * y + 6 * p2 * x
        b = 2 * g * x * y + 2 * p1 * x + 2 * p2 * y
        d = radial + 2 * g * y * y + 6 * p1 * y + 2 * p2 * x
        det = a * d - b * b
        x, y = x - (d * ex - b * ey) / det, y - (a * ey - b * ex) / det
        if max(np.abs(ex).max(), np.abs(ey).max()) < 1e-12:
            return np.column_stack([x, y])
    raise ValueError('the lens does not map back to rays over the whole image (it folds back inside it)')


def rendered_views(lens: Lens, board: PrintedBoard, extent: tuple[float, float], count: int, seed: int = 0,
                   **pose_options) -> list[np.ndarray]:
    """count views of a board (extent: its corners' span, m) through lens, held as view_poses holds it (its
    options), with a real sensor's blur (0.5 px) and noise (1.5 grey levels)."""
    rng = np.random.default_rng(seed)
    renderer = BoardRenderer(lens, board)
    return [renderer.render(r, t, noise_sigma=1.5, blur_sigma=0.5, rng=rng)
            for r, t in view_poses(lens, extent, count, rng, **pose_options)]


def view_poses(lens: Lens, extent: tuple[float, float], count: int, rng: np.random.Generator,
               distance: tuple[float, float] = (0.35, 0.8), max_tilt: float = 0.7,
               centre: tuple[float, float] = (0.1, 0.9)) -> list[tuple[np.ndarray, np.ndarray]]:
    """count board poses (rvec, tvec) as a person holds a board before a camera: at a random distance, tilted up
    to max_tilt rad, its centre (extent: the board's width and height in m) anywhere in the centre share of the
    image (fractions of its width and height) where its whole face stays in view."""
    poses: list[tuple[np.ndarray, np.ndarray]] = []
    w, h = extent
    outline = np.array([[0, 0, 0], [w, 0, 0], [w, h, 0], [0, h, 0]], float)
    while len(poses) < count:
        tilt, direction, spin = rng.uniform(0, max_tilt), rng.uniform(-math.pi, math.pi), rng.uniform(-0.4, 0.4)
        axis = np.array([math.cos(direction), math.sin(direction), 0.0])
        R = cv2.Rodrigues(axis * tilt)[0] @ cv2.Rodrigues(np.array([0.0, 0.0, spin]))[0]
        z = rng.uniform(*distance)
        centre_px = rng.uniform(centre[0], centre[1], 2) * [lens.width, lens.height]
        ray = cv2.undistortPoints(centre_px.reshape(1, 1, 2), lens.K, lens.D).reshape(2)
        t = np.array([ray[0] * z, ray[1] * z, z]) - R @ np.array([w / 2, h / 2, 0.0])
        rvec = cv2.Rodrigues(R)[0].reshape(3)
        corners, _ = cv2.projectPoints(outline, rvec, t, lens.K, lens.D)
        corners = corners.reshape(-1, 2)
        inside = np.all((corners > 5) & (corners < [lens.width - 5, lens.height - 5]))
        if inside and np.all((R @ outline.T).T[:, 2] + t[2] > 0.1):
            poses.append((rvec, t))
    return poses
