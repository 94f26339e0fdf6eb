"""The filter's model, in `odom` (REP-105: the frame the drone's IMU and flow carry it through continuously; x, y on
the floor, z up, its yaw the IMU's own, its origin where the pad was when the filter started). The pad moves in it.

State (18): the drone's position q (3) and velocity v (3) in odom; the pad's position c (x, y: it lies on the floor),
velocity u (2), acceleration e (2), yaw psi and turn rate w in odom (a ground robot speeding up, slowing down to turn
back, or turning at w, its velocity turning with it); the optical-flow velocity's bias b (body x and y); the vision
delay d: how much later than the capture an image is stamped (the driver maps the drone's video clock to ours
assuming the shortest latency, 75 ms; uncorrected, a late stamp makes every fix trail the drone by its speed over
the pad times d); and the flow's scale error s (the drone scales its image motion by its sonar height: a height
error of a few percent scales the horizontal flow by as much, which over a blind metre is centimetres the covariance
must allow for).

Prediction over dt: the IMU's specific force f, turned into odom by roll, pitch and the IMU's yaw, minus gravity, is
the drone's acceleration a (held over dt): q += v dt + a dt^2 / 2, v += a dt. Without an accelerometer a = 0 and the
velocity noise is larger (constant velocity). The pad turns at w: psi += w dt, u turns by w dt and gains e dt, c
moves along the turning u (and e dt^2 / 2); the change of its acceleration and of its turn rate are noise
(pad_jerk_noise, pad_turn_noise), as in PX4's moving-target estimator: a robot that slows down to turn back is
followed through a blind second, not only one that drives steadily; and its acceleration fades (e *= exp(-dt /
pad_accel_time)), so a pad unseen for seconds is taken to drive on, not to speed up for ever. psi also walks by
offset_noise (the IMU's yaw drifts against the pad's); b, d and s are random walks.

Measurements: vision gives the drone in the pad's frame d before its stamp, Rz(psi - w d)^T ((q - v d) - (c - u d))
(z: the height), and its yaw against the IMU's, yaw_vision - yaw_imu = w d - psi; the flow velocity is
(1 + s) Rz(yaw_imu)^T v + (b, 0) horizontally (Rz^T v vertically, the drone levels its velocity estimate), over the
floor, whatever the pad does; the sonar sees q_z / (cos roll cos pitch) over a flat floor; a carrier's own odometry
(its wheels', a TurtleBot's /odom) gives the pad's velocity in the pad's axes, Rz(psi)^T u, and its turn rate w.

The drone seen from the pad (landing/odom) is relative(): its position and yaw in landing_pad, and its velocity
against the pad's surface under it (u + w z x (q - c)), in the pad's axes.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from landing_common.quaternions import roll_pitch_yaw

# The state's symbols above: drone position, velocity; pad position, velocity, yaw, turn rate; bias, delay, scale.
Q, V, C, U, E, PSI, W, B, D, S = (slice(0, 3), slice(3, 6), slice(6, 8), slice(8, 10), slice(10, 12), 12, 13,
                                   slice(14, 16), 16, 17)
N = 18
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


@dataclass(frozen=True)
class Noise:
    """The process noise terms (FilterConfig's), each per square root of a second."""

    accel: float
    offset: float
    bias: float
    delay: float = 0.0
    scale: float = 0.0
    pad_jerk: float = 0.0
    pad_accel_time: float = math.inf  # s: how long the pad's acceleration lasts unseen
    pad_turn: float = 0.0


def rotation(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """R = Rz(yaw) Ry(pitch) Rx(roll): body -> the frame yaw is measured in."""
    cr, sr, cp, sp, cy, sy = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch), math.cos(yaw), \
        math.sin(yaw)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def rz2(angle: float) -> np.ndarray:
    """The 2-D rotation by angle."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s], [s, c]])


def perp(v: np.ndarray) -> np.ndarray:
    """z x v of a horizontal vector: v turned a quarter to the left (the derivative of Rz(a) v by a)."""
    return np.array([-v[1], v[0]])


def wrap(angle: float) -> float:
    """The angle in [-pi, pi)."""
    return (angle + math.pi) % (2 * math.pi) - math.pi


def _white_acceleration(Qm: np.ndarray, pos, vel, q: float, dt: float, n: int) -> None:
    """The noise of a position and velocity driven by white acceleration of spectral density q."""
    Qm[pos, pos] = np.eye(n) * q * dt ** 3 / 3
    Qm[pos, vel] = Qm[vel, pos] = np.eye(n) * q * dt ** 2 / 2
    Qm[vel, vel] = np.eye(n) * q * dt


def _white_jerk(Qm: np.ndarray, q: float, dt: float) -> None:
    """The noise of the pad's position, velocity and acceleration driven by white jerk of spectral density q."""
    blocks = ((C, C, dt ** 5 / 20), (C, U, dt ** 4 / 8), (C, E, dt ** 3 / 6), (U, U, dt ** 3 / 3),
              (U, E, dt ** 2 / 2), (E, E, dt))
    for i, j, k in blocks:
        Qm[i, j] = Qm[j, i] = np.eye(2) * q * k


def transition(x: np.ndarray, dt: float, att: Attitude | None, force: np.ndarray | None,
               noise: Noise) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Predicted state, its Jacobian F and the process noise Q over dt."""
    F = np.eye(N)
    F[Q, V] = np.eye(3) * dt
    x = x.copy()
    a = np.zeros(3) if att is None or force is None else rotation(att.roll, att.pitch, att.yaw) @ force - (0, 0, G)
    x[Q] += x[V] * dt + 0.5 * a * dt * dt
    x[V] += a * dt
    u, e, w = x[U].copy(), x[E].copy(), x[W]
    half, full = rz2(w * dt / 2), rz2(w * dt)
    fade = math.exp(-dt / noise.pad_accel_time)
    x[C] += half @ u * dt + 0.5 * e * dt * dt  # along the chord of the turn
    x[U] = full @ u + e * dt
    x[E] = fade * e
    x[PSI] = wrap(x[PSI] + w * dt)
    F[C, U] = half * dt
    F[C, E] = np.eye(2) * dt * dt / 2
    F[C, W] = perp(half @ u) * dt * dt / 2
    F[U, U] = full
    F[U, E] = np.eye(2) * dt
    F[E, E] = np.eye(2) * fade
    F[U, W] = perp(full @ u) * dt
    F[PSI, W] = dt
    Qm = np.zeros((N, N))
    _white_acceleration(Qm, Q, V, noise.accel ** 2, dt, 3)
    _white_jerk(Qm, noise.pad_jerk ** 2, dt)
    _white_acceleration(Qm, slice(PSI, PSI + 1), slice(W, W + 1), noise.pad_turn ** 2, dt, 1)
    Qm[PSI, PSI] += noise.offset ** 2 * dt
    Qm[B, B] = np.eye(2) * noise.bias ** 2 * dt
    Qm[D, D] = noise.delay ** 2 * dt
    Qm[S, S] = noise.scale ** 2 * dt
    return x, F, Qm


def velocity_model(x: np.ndarray, att: Attitude) -> tuple[np.ndarray, np.ndarray]:
    """Predicted flow velocity and its Jacobian. The AR.Drone reports it in its heading frame (x forward, y left,
    z up: turned by yaw only, not tilted), over the floor, as tum_ardrone and the emulator have it."""
    R = rotation(0.0, 0.0, att.yaw)
    heading = R.T @ x[V]
    scale = np.array([1.0 + x[S], 1.0 + x[S], 1.0])  # the optical flow is horizontal only
    h = scale * heading
    h[:2] += x[B]
    H = np.zeros((3, N))
    H[:, V] = scale[:, None] * R.T
    H[0, B.start] = H[1, B.start + 1] = 1.0
    H[0:2, S] = heading[:2]
    return h, H


def sonar_model(x: np.ndarray, att: Attitude) -> tuple[np.ndarray, np.ndarray]:
    """The sonar's expected range (height over the tilt) and its Jacobian."""
    tilt = math.cos(att.roll) * math.cos(att.pitch)
    H = np.zeros((1, N))
    H[0, 2] = 1.0 / tilt
    return np.array([x[2] / tilt]), H


def vision_model(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Vision measures the drone in the pad's frame d before its stamp, and its yaw against the IMU's."""
    d, w = x[D], x[W]
    theta = x[PSI] - w * d
    Rt = rz2(theta).T
    apart = (x[0:2] - x[3:5] * d) - (x[C] - x[U] * d)
    h_xy = Rt @ apart
    dtheta = np.array([h_xy[1], -h_xy[0]])  # d(Rz(theta)^T apart) / d theta
    H = np.zeros((4, N))
    H[0:2, 0:2] = Rt
    H[0:2, 3:5] = -d * Rt
    H[0:2, C] = -Rt
    H[0:2, U] = d * Rt
    H[0:2, PSI] = dtheta
    H[0:2, W] = -d * dtheta
    H[0:2, D] = Rt @ (x[U] - x[3:5]) - w * dtheta
    H[2, 2], H[2, 5], H[2, D] = 1.0, -d, -x[5]
    H[3, PSI], H[3, W], H[3, D] = -1.0, d, w
    return np.array([*h_xy, x[2] - x[5] * d, w * d - x[PSI]]), H


def carrier_model(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The carrier's odometry: the pad's velocity in its own axes and its turn rate, with their Jacobian."""
    h_xy = rz2(x[PSI]).T @ x[U]
    H = np.zeros((3, N))
    H[0:2, U] = rz2(x[PSI]).T
    H[0:2, PSI] = (h_xy[1], -h_xy[0])
    H[2, W] = 1.0
    return np.array([*h_xy, x[W]]), H


def relative(x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The drone seen from the pad now: position (3, landing_pad), velocity against the pad's surface under it (3, in
    the pad's axes), and their Jacobians (3 x N each)."""
    Rt = rz2(x[PSI]).T
    apart = x[0:2] - x[C]
    moving = x[U] + x[W] * perp(apart)  # the pad's surface under the drone
    p_xy, v_xy = Rt @ apart, Rt @ (x[3:5] - moving)
    Hp, Hv = np.zeros((3, N)), np.zeros((3, N))
    Hp[0:2, 0:2], Hp[0:2, C], Hp[0:2, PSI], Hp[2, 2] = Rt, -Rt, (p_xy[1], -p_xy[0]), 1.0
    turn = x[W] * np.array([[0.0, -1.0], [1.0, 0.0]])  # d(w z x apart) / d apart
    Hv[0:2, 0:2], Hv[0:2, C] = -Rt @ turn, Rt @ turn
    Hv[0:2, 3:5], Hv[0:2, U], Hv[0:2, W] = Rt, -Rt, -Rt @ perp(apart)
    Hv[0:2, PSI], Hv[2, 5] = (v_xy[1], -v_xy[0]), 1.0
    return np.array([*p_xy, x[2]]), np.array([*v_xy, x[5]]), Hp, Hv
