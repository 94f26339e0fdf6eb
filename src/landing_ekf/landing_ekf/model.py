"""The filter's model, in landing_pad (x, y along the marker, z up).

State (11): position p (3), velocity v (3), yaw offset o (the pad's yaw minus the drone's own IMU yaw, whose zero is
arbitrary), the optical-flow velocity's bias b (body x and y), the vision delay d: how much later than the
capture an image is stamped (the driver maps the drone's video clock to ours assuming the shortest latency, 75 ms;
the real one is 75-200 ms; uncorrected, a late stamp makes every fix trail the drone by v d, and fixes taken while
it speeds up teach the filter a wrong flow bias), and the flow's scale error s (the drone scales its image motion by
its sonar height: a height error of a few percent scales the horizontal flow by as much, which over a blind metre
is centimetres the covariance must allow for).

Prediction over dt: the IMU's specific force f, turned into landing_pad by roll, pitch and (IMU yaw + o), minus gravity,
is the acceleration a (held over dt): p += v dt + a dt^2 / 2, v += a dt; o, b, d and s are random walks. Without an
accelerometer a = 0 and the velocity noise is larger (constant velocity).

Measurements: vision gives p - v d (where the drone was d before the stamp) and the pad yaw, i.e.
o = yaw_vision - yaw_imu; the flow velocity is (1 + s) Rz^T v + (b, 0) horizontally (Rz^T v vertically) in
the heading frame, Rz = Rz(yaw_imu + o) (the drone levels its velocity estimate); the sonar sees
p_z / (cos roll cos pitch) over a flat floor.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from landing_common.quaternions import roll_pitch_yaw

P, V, O, B, D, S = slice(0, 3), slice(3, 6), 6, slice(7, 9), 9, 10  # noqa: E741 (the state's symbols above)
N = 11
G = 9.80665


@dataclass(frozen=True)
class Attitude:
    """Roll, pitch and the drone's own yaw (rad) at one instant, from the IMU."""

    roll: float
    pitch: float
    yaw: float

    @classmethod
    def from_quaternion(cls, x: float, y: float, z: float, w: float) -> Attitude:
        """The attitude of a quaternion (x, y, z, w)."""
        return cls(*roll_pitch_yaw(x, y, z, w))


def rotation(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """R = Rz(yaw) Ry(pitch) Rx(roll): body -> landing_pad."""
    cr, sr, cp, sp, cy, sy = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch), math.cos(yaw), \
        math.sin(yaw)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def wrap(angle: float) -> float:
    """The angle in [-pi, pi)."""
    return (angle + math.pi) % (2 * math.pi) - math.pi


def transition(x: np.ndarray, dt: float, att: Attitude | None, force: np.ndarray | None,
               accel_noise: float, offset_noise: float, bias_noise: float,
               delay_noise: float = 0.0, scale_noise: float = 0.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Predicted state, its Jacobian F and the process noise Q over dt."""
    F = np.eye(N)
    F[P, V] = np.eye(3) * dt
    x = x.copy()
    if att is not None and force is not None:
        turned = rotation(att.roll, att.pitch, att.yaw + x[O]) @ force
        a = turned - (0.0, 0.0, G)
        da_do = np.array([-turned[1], turned[0], 0.0])  # d(Rz(yaw) w)/d yaw = z x (Rz w)
        F[P, O] = 0.5 * dt * dt * da_do
        F[V, O] = dt * da_do
    else:
        a = np.zeros(3)
    x[P] += x[V] * dt + 0.5 * a * dt * dt
    x[V] += a * dt
    q = accel_noise ** 2
    Q = np.zeros((N, N))
    Q[P, P] = np.eye(3) * q * dt ** 3 / 3
    Q[P, V] = Q[V, P] = np.eye(3) * q * dt ** 2 / 2
    Q[V, V] = np.eye(3) * q * dt
    Q[O, O] = offset_noise ** 2 * dt
    Q[B, B] = np.eye(2) * bias_noise ** 2 * dt
    Q[D, D] = delay_noise ** 2 * dt
    Q[S, S] = scale_noise ** 2 * dt
    return x, F, Q


def velocity_model(x: np.ndarray, att: Attitude) -> tuple[np.ndarray, np.ndarray]:
    """Predicted flow velocity and its Jacobian. The AR.Drone reports it in its heading frame (x forward, y left,
    z up: turned by yaw only, not tilted), as tum_ardrone and the emulator have it."""
    R = rotation(0.0, 0.0, att.yaw + x[O])
    v = x[V]
    heading = R.T @ v
    scale = np.array([1.0 + x[S], 1.0 + x[S], 1.0])  # the optical flow is horizontal only
    h = scale * heading
    h[:2] += x[B]
    H = np.zeros((3, N))
    H[:, V] = scale[:, None] * R.T
    H[:, O] = scale * (R.T @ np.array([v[1], -v[0], 0.0]))
    H[0, 7] = H[1, 8] = 1.0
    H[0:2, S] = heading[:2]
    return h, H


def sonar_model(x: np.ndarray, att: Attitude) -> tuple[np.ndarray, np.ndarray]:
    """The sonar's expected range (height over the tilt) and its Jacobian."""
    tilt = math.cos(att.roll) * math.cos(att.pitch)
    H = np.zeros((1, N))
    H[0, 2] = 1.0 / tilt
    return np.array([x[2] / tilt]), H


def vision_model(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Vision measures the position d before its stamp and, through the IMU yaw, the yaw offset."""
    H = np.zeros((4, N))
    H[0:3, P] = np.eye(3)
    H[0:3, V] = -x[D] * np.eye(3)
    H[0:3, D] = -x[V]
    H[3, O] = 1.0
    return np.array([*(x[P] - x[V] * x[D]), x[O]]), H
