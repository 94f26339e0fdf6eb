"""What the emulator's cameras look at: a pad YAML and the camera calibrations, rendered from the drone's state."""
from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import numpy as np
import yaml
from scipy.spatial.transform import Rotation

from .render import PadRenderer

# Optical frames in base_link (docs/architecture.md, Frames): front at (0.21, 0, 0) looking forward, bottom at (0, -0.02, 0) looking down.
MOUNTS = {0: ((0.21, 0.0, 0.0), (-np.pi / 2, 0.0, -np.pi / 2)), 1: ((0.0, -0.02, 0.0), (np.pi, 0.0, -np.pi / 2))}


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


class CameraScene:
    """frame_source for DroneEmulator: renders channel 0 (front) or 1 (bottom) from the drone's state (markers=False:
    occluded)."""

    def __init__(self, pad, front, bottom, noise: float = 2.0, supersample: int = 1, seed: int = 0, front_hd=None,
                 codec=lambda: 129):
        self.renderers = {0: PadRenderer(front, pad, supersample), 1: PadRenderer(bottom, pad, supersample)}
        self.front_hd = None if front_hd is None else PadRenderer(front_hd, pad, supersample)
        self.codec = codec  # video:video_codec as the driver configured it: 131 = 720p
        self.mounts = {k: _transform(*v) for k, v in MOUNTS.items()}
        self.noise = noise
        self.rng = np.random.default_rng(seed)

    def __call__(self, channel: int, state, markers: bool = True) -> np.ndarray | None:
        T = np.eye(4)
        # Drone conventions -> REP-103: roll = phi, pitch = -theta, yaw = -psi.
        T[:3, :3] = Rotation.from_euler('xyz', (state.phi, -state.theta, -state.psi)).as_matrix()
        T[:3, 3] = state.position + (0.0, 0.0, 0.05)  # the cameras sit 5 cm above the skids
        renderer = self.renderers[channel]
        if channel == 0 and self.front_hd is not None and self.codec() == 131:
            renderer = self.front_hd
        gray = renderer.render(T @ self.mounts[channel], noise_sigma=self.noise, rng=self.rng, markers=markers)
        return np.repeat(gray[..., None], 3, axis=2)
