"""Euler angles of a unit quaternion (x, y, z, w), REP-103's roll-pitch-yaw about fixed x, y, z: written once for
every package (messages' orientations, the filter's attitude, the reports' yaw)."""
from __future__ import annotations

import math


def yaw(x: float, y: float, z: float, w: float) -> float:
    """The heading about z, in (-pi, pi]."""
    return math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


def roll_pitch_yaw(x: float, y: float, z: float, w: float) -> tuple[float, float, float]:
    """Roll about x, pitch about y (clamped at +-pi/2 for a quaternion a rounding off unit), and yaw about z."""
    roll = math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x))))
    return roll, pitch, yaw(x, y, z, w)


def yaw_of(q) -> float:
    """The yaw of a quaternion message (anything with x, y, z, w: rclpy's or rosbags')."""
    return yaw(q.x, q.y, q.z, q.w)
