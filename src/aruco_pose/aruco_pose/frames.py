"""Rigid transforms as 4x4 matrices, and the AR.Drone 2.0 camera mounting (docs/architecture.md, Frames)."""
from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

# Camera optical frames in base_link: (x, y, z) in m, (roll, pitch, yaw) in rad about fixed axes (REP-103).
FRONT_CAMERA_MOUNT = ((0.21, 0.0, 0.0), (-np.pi / 2, 0.0, -np.pi / 2))
BOTTOM_CAMERA_MOUNT = ((0.0, -0.02, 0.0), (np.pi, 0.0, -np.pi / 2))


def transform(xyz, rpy) -> np.ndarray:
    """4x4 pose from a translation and roll, pitch, yaw about fixed axes."""
    T = np.eye(4)
    T[:3, :3] = Rotation.from_euler('xyz', rpy).as_matrix()
    T[:3, 3] = xyz
    return T


def invert(T: np.ndarray) -> np.ndarray:
    """Inverse of a rigid 4x4 transform."""
    Ti = np.eye(4)
    Ti[:3, :3] = T[:3, :3].T
    Ti[:3, 3] = -T[:3, :3].T @ T[:3, 3]
    return Ti


def quaternion_xyzw(R: np.ndarray) -> np.ndarray:
    """Unit quaternion (x, y, z, w) of a rotation matrix, the order of geometry_msgs/Quaternion."""
    return Rotation.from_matrix(R).as_quat()


def up_in_base(q_xyzw) -> np.ndarray:
    """World up in base_link from a unit orientation (x, y, z, w) of base_link in a gravity-aligned frame: the third
    row of its rotation matrix."""
    x, y, z, w = q_xyzw
    return np.array([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)])
