"""What aruco_pose shows to RViz and Foxglove, built without rclpy: the cameras' mountings as the transforms of
/tf_static (base_link -> each optical frame, the very mountings the estimator uses), and the pad's markers as a
MarkerArray in landing_pad (each marker a thin black square with its id above it)."""
from __future__ import annotations

import numpy as np
from builtin_interfaces.msg import Time
from geometry_msgs.msg import TransformStamped
from visualization_msgs.msg import Marker, MarkerArray

from .frames import quaternion_xyzw
from .pad import Pad

MARKER_THICKNESS = 0.002  # m: a printed sheet, seen from above and from the side


def mount_transforms(mounts: dict[str, np.ndarray], base_frame: str, stamp: Time) -> list[TransformStamped]:
    """One transform per camera: its optical frame (child) in base_frame, from the 4x4 mounting."""
    transforms = []
    for frame, T in mounts.items():
        t = TransformStamped()
        t.header.stamp, t.header.frame_id, t.child_frame_id = stamp, base_frame, frame
        t.transform.translation.x, t.transform.translation.y, t.transform.translation.z = (float(v) for v in T[:3, 3])
        r = t.transform.rotation
        r.x, r.y, r.z, r.w = (float(v) for v in quaternion_xyzw(T[:3, :3]))
        transforms.append(t)
    return transforms


def pad_markers(pad: Pad, pad_frame: str, stamp: Time) -> MarkerArray:
    """The pad as RViz markers: a CUBE per ArUco marker (its size, lying at z = 0 with its yaw) and its id as text."""
    out = MarkerArray()
    for k, m in enumerate(pad.markers):
        square = Marker(ns='pad', id=2 * k, type=Marker.CUBE, action=Marker.ADD, frame_locked=True)
        square.header.stamp, square.header.frame_id = stamp, pad_frame
        square.pose.position.x, square.pose.position.y = (float(v) for v in m.position)
        square.pose.position.z = -MARKER_THICKNESS / 2
        square.pose.orientation.z, square.pose.orientation.w = float(np.sin(m.yaw / 2)), float(np.cos(m.yaw / 2))
        square.scale.x = square.scale.y = float(m.size)
        square.scale.z = MARKER_THICKNESS
        square.color.r = square.color.g = square.color.b = 0.1
        square.color.a = 1.0
        label = Marker(ns='pad_ids', id=2 * k + 1, type=Marker.TEXT_VIEW_FACING, action=Marker.ADD,
                       frame_locked=True, text=f'{m.id}')
        label.header = square.header
        label.pose.position.x, label.pose.position.y = square.pose.position.x, square.pose.position.y
        label.pose.position.z = 0.05
        label.pose.orientation.w = 1.0
        label.scale.z = max(0.03, float(m.size) / 3)
        label.color.r, label.color.g, label.color.b, label.color.a = 1.0, 0.6, 0.0, 1.0
        out.markers.extend([square, label])
    return out
