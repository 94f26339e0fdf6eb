"""What the controller reads from its messages: landing/odom as an Estimate in the pad frame, landing/pad's motion of
the pad, and the drone's own sonar altitude, flow velocity and IMU heading. Without rclpy, so the lockstep run reads
them as the node does."""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from geometry_msgs.msg import TwistStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import Imu, Range

from landing_common.quaternions import yaw_of

from .estimate import Estimate


def estimate_from_odometry(msg: Odometry) -> Estimate | None:
    """Position, pad-frame velocity (the twist is in base_link), yaw and horizontal sigma; None if not finite."""
    p, q, v = msg.pose.pose.position, msg.pose.pose.orientation, msg.twist.twist.linear
    values = (p.x, p.y, p.z, q.x, q.y, q.z, q.w, v.x, v.y, v.z)
    cov = np.array(msg.pose.covariance, float).reshape(6, 6)
    if not all(math.isfinite(x) for x in values) or not np.all(np.isfinite(cov)):
        return None
    x, y, z, w = q.x, q.y, q.z, q.w
    R = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                  [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                  [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
    sigma = float(math.sqrt(max(np.linalg.eigvalsh(cov[0:2, 0:2]).max(), 0.0)))
    return Estimate((msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec) * 1e-9, np.array([p.x, p.y, p.z]),
                    R @ np.array([v.x, v.y, v.z]), yaw_of(q), sigma)


@dataclass(frozen=True)
class PadMotion:
    """landing/pad's twist: the pad's velocity in its own axes (m/s) and its turn rate (rad/s), at a stamp (s)."""

    t: float
    velocity: np.ndarray
    turn_rate: float


def pad_motion_of(msg: Odometry) -> PadMotion | None:
    """landing/pad's twist (in landing_pad's axes, as REP-105 has a child frame's twist); None if not finite."""
    v, w = msg.twist.twist.linear, msg.twist.twist.angular.z
    if not all(math.isfinite(x) for x in (v.x, v.y, w)):
        return None
    return PadMotion((msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec) * 1e-9, np.array([v.x, v.y]),
                     float(w))


def with_pad(estimate: Estimate, pad: PadMotion | None, max_age: float) -> Estimate:
    """The estimate with the pad's motion at the drone's place: the surface under it moves at the pad's velocity
    plus its turn about the centre (w z x r), and the pad's velocity bends at w (w z x v). A pad motion more than
    max_age from the estimate's stamp (or none: an estimator without landing/pad) counts as a still pad."""
    if pad is None or abs(pad.t - estimate.t) > max_age:
        return estimate
    r, w = estimate.position[:2], pad.turn_rate
    surface = pad.velocity + w * np.array([-r[1], r[0]])
    return replace(estimate, pad_velocity=surface, pad_accel=w * np.array([-pad.velocity[1], pad.velocity[0]]))


def altitude_of(msg: Range) -> float | None:
    """The sonar range, None outside its valid span (no echo reads 0)."""
    valid = math.isfinite(msg.range) and msg.min_range <= msg.range <= msg.max_range
    return msg.range if valid else None


def flow_of(msg: TwistStamped) -> np.ndarray | None:
    """The drone's own flow velocity (body forward, left), to brake on while searching."""
    v = msg.twist.linear
    return np.array([v.x, v.y]) if math.isfinite(v.x) and math.isfinite(v.y) else None


def heading_of(msg: Imu) -> float | None:
    """The drone's heading (the IMU's yaw), to hold position on the flow while searching; None if unknown."""
    q = msg.orientation
    known = all(math.isfinite(v) for v in (q.x, q.y, q.z, q.w)) and msg.orientation_covariance[0] >= 0
    return yaw_of(q) if known else None
