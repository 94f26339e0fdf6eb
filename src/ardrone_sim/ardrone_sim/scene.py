"""What the emulator's cameras look at: a pad YAML and the camera calibrations, rendered from the drone's state, with
what a real camera adds: motion blur over the exposure, a drifting gain, and sensor noise."""
from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import cv2
import numpy as np
import yaml
from scipy.spatial.transform import Rotation

from .render import PadRenderer, marker_corners
from .room import Banded

# Optical frames in base_link (docs/architecture.md, Frames): front at (0.21, 0, 0) looking forward, bottom at
# (0, -0.02, 0) looking down.
MOUNTS = {0: ((0.21, 0.0, 0.0), (-np.pi / 2, 0.0, -np.pi / 2)), 1: ((0.0, -0.02, 0.0), (np.pi, 0.0, -np.pi / 2))}
# The longest smear a 12 ms exposure gets on the drone: a 5 rad/s turn sweeps about 70 px of the 720p front image.
MAX_BLUR_PX = 80.0


def load_pad(path: str | Path) -> SimpleNamespace:
    """A pad YAML (the format of docs/architecture.md) as the renderer needs it."""
    data = yaml.safe_load(Path(path).read_text())
    markers = [SimpleNamespace(id=int(m['id']), size=float(m['size']), position=tuple(m.get('position', (0, 0))),
                               yaw=float(m.get('yaw', 0.0))) for m in data['markers']]
    return SimpleNamespace(dictionary=data.get('dictionary', 'DICT_ARUCO_ORIGINAL'), markers=markers)


def load_camera(path: str | Path, scale: float = 1.0) -> SimpleNamespace:
    """A camera_calibration_parsers YAML, optionally scaled (2 for the 720p stream of a 360p calibration)."""
    data = yaml.safe_load(Path(path).read_text())
    K = np.array(data['camera_matrix']['data'], float).reshape(3, 3)
    K[:2] *= scale
    K[0, 2], K[1, 2] = (K[0, 2] / scale + 0.5) * scale - 0.5, (K[1, 2] / scale + 0.5) * scale - 0.5
    return SimpleNamespace(width=round(data['image_width'] * scale), height=round(data['image_height'] * scale), K=K,
                           D=np.array(data['distortion_coefficients']['data'], float))


def _transform(xyz, rpy) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = Rotation.from_euler('xyz', rpy).as_matrix()
    T[:3, 3] = xyz
    return T


def body_pose(position, phi: float, theta: float, psi: float) -> np.ndarray:
    """base_link in landing_pad from the drone's state (drone conventions: roll = phi, pitch = -theta, yaw = -psi)."""
    T = np.eye(4)
    T[:3, :3] = Rotation.from_euler('xyz', (phi, -theta, -psi)).as_matrix()
    T[:3, 3] = np.asarray(position) + (0.0, 0.0, 0.05)  # the cameras sit 5 cm above the skids
    return T


def motion_blur(image: np.ndarray, shift: np.ndarray) -> np.ndarray:
    """Smear image along shift (px, the image motion during the exposure) with a line kernel."""
    length = float(np.hypot(*shift))
    if length < 0.5:
        return image
    if length > MAX_BLUR_PX:
        shift, length = np.asarray(shift, float) * (MAX_BLUR_PX / length), MAX_BLUR_PX
    size = 2 * int(np.ceil(length / 2)) + 1
    kernel = np.zeros((size, size), np.float32)
    centre = (size - 1) / 2
    steps = max(2, int(np.ceil(2 * length)))
    for f in np.linspace(-0.5, 0.5, steps):  # sub-pixel samples along the line, bilinearly spread
        x, y = centre + f * shift[0], centre + f * shift[1]
        x0, y0 = int(np.floor(x)), int(np.floor(y))
        ax, ay = x - x0, y - y0
        for dx, dy, w in ((0, 0, (1 - ax) * (1 - ay)), (1, 0, ax * (1 - ay)), (0, 1, (1 - ax) * ay), (1, 1, ax * ay)):
            if 0 <= x0 + dx < size and 0 <= y0 + dy < size:
                kernel[y0 + dy, x0 + dx] += w
    return cv2.filter2D(image, -1, kernel / kernel.sum(), borderType=cv2.BORDER_REPLICATE)


class CameraScene:
    """frame_source for DroneEmulator: renders channel 0 (front) or 1 (bottom) from the drone's state (markers=False:
    occluded). `exposure` (s) blurs each frame by the pad's image motion during it; the gain drifts within
    `gain_range` (correlation time 3 s, stepped once a frame of `frame_period`); `noise` is the sensor's, in grey
    levels, added last."""

    def __init__(self, pad, front, bottom, noise: float = 2.0, supersample: int = 1, seed: int = 0, front_hd=None,
                 codec=lambda: 129, exposure: float = 0.0, gain_range=(1.0, 1.0), frame_period: float = 1 / 15):
        self.renderers = {0: PadRenderer(front, pad, supersample), 1: PadRenderer(bottom, pad, supersample)}
        self.front_hd = None if front_hd is None else PadRenderer(front_hd, pad, supersample)
        self.codec = codec  # video:video_codec as the driver configured it: 131 = 720p
        self.mounts = {k: _transform(*v) for k, v in MOUNTS.items()}
        self.noise = noise
        self.exposure = exposure
        self.frame_period = frame_period
        self.rng = np.random.default_rng(seed)
        self._noise_bank: dict[tuple[int, int], np.ndarray] = {}
        self._reach: dict[int, np.ndarray] = {}
        self.gain = Banded(*gain_range, tau=3.0, rng=np.random.default_rng([seed, 3]))
        self.pad_points = np.vstack([np.column_stack([marker_corners(m)[:, :2], np.zeros(4), np.ones(4)])
                                     for m in pad.markers])

    def __call__(self, channel: int, state, markers: bool = True) -> np.ndarray | None:
        """The frame camera channel (0 front, 1 bottom) takes of state (markers False: occluded), as RGB."""
        renderer = self.renderers[channel]
        if channel == 0 and self.front_hd is not None and self.codec() == 131:
            renderer = self.front_hd
        T = body_pose(state.position, state.phi, state.theta, state.psi) @ self.mounts[channel]
        image = renderer.render_float(T, markers=markers)
        if self.exposure > 0.0:
            image = motion_blur(image, self.image_motion(renderer.camera, state, channel, T))
        image = image * np.float32(self.gain.step(self.frame_period))
        if self.noise > 0.0:
            image += self._noise(image.shape)
        gray = np.clip(image + np.float32(0.5), 0, 255).astype(np.uint8)
        return np.repeat(gray[..., None], 3, axis=2)

    def _noise(self, shape: tuple[int, int]) -> np.ndarray:
        """Sensor noise for one frame: a random window of a few stored noise fields (a fresh field per frame cost
        35 ms at 720p, a quarter of the frame's budget)."""
        margin = 64
        bank = self._noise_bank.get(shape)
        if bank is None:
            bank = self.rng.standard_normal((4, shape[0] + margin, shape[1] + margin), dtype=np.float32) * \
                np.float32(self.noise)
            self._noise_bank[shape] = bank
        k, dy, dx = self.rng.integers(0, (4, margin, margin))
        return bank[k, dy:dy + shape[0], dx:dx + shape[1]]

    def image_motion(self, camera, state, channel: int, T_end: np.ndarray) -> np.ndarray:
        """Mean image motion (px) of the pad's corners from the start of the exposure to its end; zero unless every
        corner is in view at both ends (outside the view the lens model folds back and gives any pixel at all: a
        pad beside the view once asked for a kernel of 10^5 px and stopped the video)."""
        e = self.exposure
        T_start = body_pose(state.position - e * state.velocity, state.phi - e * state.phi_rate,
                             state.theta - e * state.theta_rate, state.psi - e * state.yaw_rate) @ self.mounts[channel]
        reach = self._view_reach(camera)
        ends = []
        for T in (T_start, T_end):
            in_camera = (np.linalg.inv(T) @ self.pad_points.T)[:3].T
            if np.any(in_camera[:, 2] <= 0.05):
                return np.zeros(2)
            rays = in_camera[:, :2] / in_camera[:, 2:3]
            if np.any(np.abs(rays) > reach):
                return np.zeros(2)
            pixels, _ = cv2.projectPoints(in_camera, np.zeros(3), np.zeros(3), camera.K, camera.D)
            ends.append(pixels.reshape(-1, 2))
        return (ends[1] - ends[0]).mean(axis=0)

    def _view_reach(self, camera) -> np.ndarray:
        """The largest |x/z| and |y/z| of a ray the camera images (its corners and edge midpoints, undistorted)."""
        key = id(camera)
        if key not in self._reach:
            w, h = camera.width - 1, camera.height - 1
            rim = np.array([[0, 0], [w, 0], [0, h], [w, h], [w / 2, 0], [w / 2, h], [0, h / 2], [w, h / 2]], float)
            rays = cv2.undistortPoints(rim.reshape(-1, 1, 2), camera.K, camera.D).reshape(-1, 2)
            self._reach[key] = np.abs(rays).max(axis=0)
        return self._reach[key]
