"""Poses for rendering: an optical frame looking at a point."""
from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation


def look_at(eye, target, up=(0.0, 0.0, 1.0), roll: float = 0.0) -> np.ndarray:
    """Pose of an optical frame (z forward, x right, y down) at eye looking at target, turned by roll about its axis."""
    z = np.asarray(target, float) - np.asarray(eye, float)
    z /= np.linalg.norm(z)
    up = np.asarray(up, float)
    if abs(z @ up) > 0.999:
        up = np.array([0.0, 1.0, 0.0])
    x = np.cross(z, up)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    T = np.eye(4)
    T[:3, :3] = np.column_stack([x, y, z]) @ Rotation.from_euler('z', roll).as_matrix()
    T[:3, 3] = eye
    return T
