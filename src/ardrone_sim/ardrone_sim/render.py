"""Renders what a camera sees of a landing pad lying on a textured floor, with the exact pose as ground truth.

Every sample ray of the (supersampled) image is undistorted once per camera, turned into the pad frame and cut with the
floor plane z = 0. Marker cells are looked up exactly from the dictionary's bits, so edges are where the geometry puts
them; supersampling gives the antialiased edge a real lens would. Optional blur and noise follow.
"""
from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Protocol, Sequence

import cv2
import numpy as np

BLACK = 30.0
WHITE = 225.0
SKY = 180.0


class Camera(Protocol):
    """What the renderer needs of a camera (aruco_pose.camera.CameraModel has it): size, K, plumb_bob D."""

    width: int
    height: int
    K: np.ndarray
    D: np.ndarray


class PadMarker(Protocol):
    """One marker of a pad (aruco_pose.pad.PadMarker has it): id, edge length (m), centre (m), yaw (rad)."""

    id: int
    size: float
    position: Sequence[float]
    yaw: float


class Pad(Protocol):
    """What the renderer needs of a pad: its dictionary and its markers."""
    dictionary: str
    markers: Sequence[PadMarker]


def marker_corners(marker: PadMarker) -> np.ndarray:
    """The marker's corners in the pad frame, in OpenCV's order (top-left, top-right, bottom-right, bottom-left)."""
    h = marker.size / 2.0
    c, s = np.cos(marker.yaw), np.sin(marker.yaw)
    local = np.array([[-h, h], [h, h], [h, -h], [-h, -h]])
    xy = local @ np.array([[c, s], [-s, c]]) + np.asarray(marker.position, float)
    return np.column_stack([xy, np.zeros(4)])


@dataclass(frozen=True)
class _MarkerCells:
    centre: np.ndarray
    cos_yaw: float
    sin_yaw: float
    size: float
    cells: np.ndarray  # (n+2, n+2) of intensities, row 0 at the marker's top edge (+y)


def _marker_cells(pad: Pad, marker: PadMarker) -> _MarkerCells:
    dictionary = cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, pad.dictionary))
    n = dictionary.markerSize + 2
    bits = cv2.aruco.generateImageMarker(dictionary, int(marker.id), n, borderBits=1)
    cells = np.where(bits > 127, WHITE, BLACK).astype(np.float32)
    return _MarkerCells(np.asarray(marker.position, float), float(np.cos(marker.yaw)), float(np.sin(marker.yaw)),
                        float(marker.size), cells)


@functools.lru_cache(maxsize=4)
def _floor_texture(seed: int, size: int = 2048) -> np.ndarray:
    """A mid-grey, low-contrast random texture (like carpet or concrete) that tiles seamlessly, size x size texels;
    made once per seed (0.6 s) and shared, read-only, by every renderer of the process."""
    rng = np.random.default_rng(seed)
    f = np.fft.fftfreq(size)
    radius = np.hypot(f[:, None], f[None, :])
    radius[0, 0] = 1.0
    spectrum = np.fft.fft2(rng.normal(0.0, 1.0, (size, size))) / radius ** 0.9
    spectrum[0, 0] = 0.0
    tex = np.real(np.fft.ifft2(spectrum))
    tex *= 22.0 / tex.std()
    texture = np.clip(110.0 + tex, 40.0, 175.0).astype(np.float32)
    texture.flags.writeable = False
    return texture


class PadRenderer:
    """Renders grey images of a pad on a floor through one camera; render() takes the camera's pose in landing_pad."""

    def __init__(self, camera: Camera, pad: Pad, supersample: int = 2, pad_margin: float | None = None,
                 floor_seed: int = 0, floor_texel: float = 0.005):
        self.camera = camera
        self.supersample = supersample
        self._markers = [_marker_cells(pad, m) for m in pad.markers]
        corners = np.vstack([marker_corners(m)[:, :2] for m in pad.markers])
        margin = pad_margin if pad_margin is not None else 0.3 * max(m.size for m in pad.markers)
        self._pad_lo = corners.min(axis=0) - margin
        self._pad_hi = corners.max(axis=0) + margin
        self._floor = _floor_texture(floor_seed)
        self._floor_texel = floor_texel
        self._rays = self._sample_rays()

    def _sample_rays(self) -> tuple[np.ndarray, np.ndarray]:
        """Unit-depth rays (x, y, 1) in the optical frame for every sample of the supersampled image, as x and y
        planes (float32: the floor cut then costs a few milliseconds at 720p, not tens)."""
        s = self.supersample
        offsets = (np.arange(s) + 0.5) / s - 0.5
        us = (np.arange(self.camera.width)[:, None] + offsets).reshape(-1)
        vs = (np.arange(self.camera.height)[:, None] + offsets).reshape(-1)
        uu, vv = np.meshgrid(us, vs)
        pixels = np.stack([uu.ravel(), vv.ravel()], axis=1).reshape(-1, 1, 2)
        criteria = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 100, 1e-12)
        xy = cv2.undistortPoints(pixels, self.camera.K, self.camera.D, criteria=criteria).reshape(-1, 2)
        return np.ascontiguousarray(xy[:, 0], np.float32), np.ascontiguousarray(xy[:, 1], np.float32)

    def render(self, T_pad_camera: np.ndarray, noise_sigma: float = 0.0, blur_sigma: float = 0.0,
               rng: np.random.Generator | None = None, markers: bool = True) -> np.ndarray:
        """A mono8 image of the scene seen by an optical frame at pose T_pad_camera (4x4, camera in landing_pad);
        markers=False draws the pad blank, as when something covers its markers."""
        image = self.render_float(T_pad_camera, markers)
        if blur_sigma > 0.0:
            image = cv2.GaussianBlur(image, (0, 0), blur_sigma)
        if noise_sigma > 0.0:
            image = image + (rng or np.random.default_rng()).normal(0.0, noise_sigma, image.shape)
        return np.clip(np.rint(image), 0, 255).astype(np.uint8)

    def render_float(self, T_pad_camera: np.ndarray, markers: bool = True) -> np.ndarray:
        """The scene as float32 grey levels before any sensor effect (for a caller that adds its own)."""
        x, y, hits = self.floor_points(T_pad_camera)
        value = self._shade_floor(x, y)
        on_pad = (hits & (x >= self._pad_lo[0]) & (x <= self._pad_hi[0])
                  & (y >= self._pad_lo[1]) & (y <= self._pad_hi[1]))
        value[on_pad] = WHITE
        idx = np.flatnonzero(on_pad)
        for marker in self._markers if markers else ():
            self._shade_marker(marker, x[idx].astype(np.float64), y[idx].astype(np.float64), idx, value)
        value[~hits] = SKY
        s = self.supersample
        if s == 1:
            return value.reshape(self.camera.height, self.camera.width)
        return value.reshape(self.camera.height, s, self.camera.width, s).mean(axis=(1, 3))

    def floor_points(self, T_pad_camera: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Where each sample ray meets the floor: x, y in landing_pad (m) and whether it meets it at all."""
        R, origin = T_pad_camera[:3, :3].astype(np.float32), T_pad_camera[:3, 3]
        if origin[2] <= 0.0:
            raise ValueError(f'camera at height {origin[2]:.3f} m is not above the pad plane')
        rx, ry = self._rays
        dz = R[2, 0] * rx + R[2, 1] * ry + R[2, 2]
        hits = dz < -1e-9
        lam = np.float32(-origin[2]) / np.where(hits, dz, np.float32(-1.0))
        lam[~hits] = 0.0
        x = (R[0, 0] * rx + R[0, 1] * ry + R[0, 2]) * lam + np.float32(origin[0])
        y = (R[1, 0] * rx + R[1, 1] * ry + R[1, 2]) * lam + np.float32(origin[1])
        return x, y, hits

    def _shade_floor(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        size = self._floor.shape[0]
        shape = (self.camera.height * self.supersample, self.camera.width * self.supersample)
        tu = np.mod(x * np.float32(1.0 / self._floor_texel) + np.float32(size / 2), np.float32(size)).reshape(shape)
        tv = np.mod(np.float32(size / 2) - y * np.float32(1.0 / self._floor_texel), np.float32(size)).reshape(shape)
        return cv2.remap(self._floor, tu, tv, cv2.INTER_LINEAR, borderMode=cv2.BORDER_WRAP).reshape(-1)

    @staticmethod
    def _shade_marker(marker: _MarkerCells, x: np.ndarray, y: np.ndarray, idx: np.ndarray, value: np.ndarray) -> None:
        dx, dy = x - marker.centre[0], y - marker.centre[1]
        a = marker.cos_yaw * dx + marker.sin_yaw * dy
        b = -marker.sin_yaw * dx + marker.cos_yaw * dy
        n = marker.cells.shape[0]
        col = np.floor((a / marker.size + 0.5) * n).astype(np.int64)
        row = np.floor((0.5 - b / marker.size) * n).astype(np.int64)
        inside = (col >= 0) & (col < n) & (row >= 0) & (row < n)
        value[idx[inside]] = marker.cells[row[inside], col[inside]]
