"""A rendered approach: the drone flies at constant height towards the pad on its front camera, then descends over it
on its bottom camera. Each frame comes with the exact pose it was rendered from. No ROS here."""
from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from aruco_pose.camera import CameraModel
from aruco_pose.frames import BOTTOM_CAMERA_MOUNT, FRONT_CAMERA_MOUNT, invert, transform
from aruco_pose.pad import Pad

MOUNTS = {'front': transform(*FRONT_CAMERA_MOUNT), 'bottom': transform(*BOTTOM_CAMERA_MOUNT)}


@dataclass(frozen=True)
class Frame:
    """One moment of the flight: time (s), the streaming camera, and base_link's true pose in landing_pad."""

    time: float
    camera: str
    T_pad_base: np.ndarray


def approach_frames(rate: float = 10.0, front_seconds: float = 4.0, bottom_seconds: float = 3.0,
                    start=(-2.3, -1.5, 0.75), hover=(-0.07, 0.03, 0.75), end=(-0.015, 0.0, 0.32)) -> list[Frame]:
    """Front camera from the paper's start to 45 % of the way in (nose slightly down, facing the pad; the marker
    leaves the front view on the way: the blind stretch), then the bottom camera from hover down to end."""
    start, hover, end = (np.asarray(p, float) for p in (start, hover, end))
    heading = float(np.arctan2(-start[1], -start[0]))
    frames = []
    n_front = int(round(front_seconds * rate))
    for k in range(n_front):
        s = k / n_front
        position = start + s * (np.array([*(0.45 * start[:2]), start[2]]) - start)
        frames.append(Frame(k / rate, 'front', transform(position, (0.01 * np.sin(3 * s), 0.06, heading))))
    n_bottom = int(round(bottom_seconds * rate))
    for k in range(n_bottom):
        s = k / max(n_bottom - 1, 1)
        position = hover + s * (end - hover)
        rpy = (0.02 * np.sin(5 * s), -0.015 * np.cos(4 * s), heading + 0.3 * s)
        frames.append(Frame((n_front + k) / rate, 'bottom', transform(position, rpy)))
    return frames


def marker_visible(camera: CameraModel, pad: Pad, T_pad_camera: np.ndarray, margin: float = 3.0) -> bool:
    """True when every corner of some marker projects inside the image (so a detector should find it)."""
    T = invert(T_pad_camera)
    rvec = cv2.Rodrigues(T[:3, :3])[0]
    for marker in pad.markers:
        corners = marker.corners()
        if np.any((corners @ T[:3, :3].T + T[:3, 3])[:, 2] <= 0.05):
            continue
        pixels = cv2.projectPoints(corners, rvec, T[:3, 3], camera.K, camera.D)[0].reshape(-1, 2)
        if np.all((pixels >= margin) & (pixels <= [camera.width - 1 - margin, camera.height - 1 - margin])):
            return True
    return False
