"""What landing_ekf does with its messages, without ROS: each one checked (NaN, covariances, frames, stamps from the
future or long before the filter, time running backwards) and fused, or counted and told why not; and the estimate
as landing/odom's fields. The node feeds it live messages on its clock; the offline evaluation a bag's, on the
bag's receive times. Messages are taken by their standard field names (rclpy's or rosbags')."""
from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass
from typing import Callable

import numpy as np
from nav_msgs.msg import Odometry
from scipy.spatial.transform import Rotation

from landing_common import quaternions
from landing_common.parameters import Spec, build, param, specs_of

from . import model
from .filter import Estimate, FilterConfig, ImuSample, LandingFilter
from .model import Attitude


@dataclass
class NodeConfig:
    """landing_ekf's parameters beside the filter's (FilterConfig): the output's rate and frames, the inputs' checks;
    read-only."""

    rate: float = param(50.0, 'landing/odom rate', unit='Hz', low=1.0, high=500.0)
    max_future: float = param(0.2, 'stamps this far ahead of now are rejected', unit='s', low=0.0, high=5.0)
    use_imu_acceleration: bool = param(True, 'predict with the accelerometer (else constant velocity)')
    attitude_variance: float = param(1e-4, 'roll and pitch variance reported in the pose', unit='rad^2', low=1e-9,
                                     high=1.0)
    pad_frame: str = param('landing_pad', 'frame of the pose')
    odom_frame: str = param('odom', "frame the drone and the pad move in (landing/pad's, the root of /tf)")
    base_frame: str = param('base_link', 'child frame of landing/odom')
    carrier_odom: str = param('', "the pad's carrier's odometry topic (nav_msgs/Odometry, its twist in its own "
                              "frame: a TurtleBot's odom), fused as the pad's velocity; '': none (the pad YAML's "
                              'carrier block may name it)')


def parameter_specs() -> list[Spec]:
    """landing_ekf's parameters, in declaration order."""
    return specs_of(FilterConfig) + specs_of(NodeConfig)


def filter_config(p: dict) -> FilterConfig:
    """The FilterConfig of landing_ekf's parameters (by their node names; missing ones keep their defaults);
    ValueError names a parameter that does not fit or contradicts another."""
    return build(FilterConfig, p)


def stamp_s(header) -> float:
    """A std_msgs/Header's stamp in seconds."""
    return int(header.stamp.sec) + int(header.stamp.nanosec) * 1e-9


def _finite(*values) -> bool:
    return all(math.isfinite(v) for v in values)


@dataclass
class OdometryFields:
    """landing/odom's content: pose (landing_pad) with covariance, twist (base_link) with covariance."""

    position: np.ndarray
    orientation: tuple    # x, y, z, w
    pose_covariance: np.ndarray
    linear: np.ndarray    # base_link
    twist_covariance: np.ndarray

    @property
    def yaw(self) -> float:
        """The sample's yaw (rad)."""
        return quaternions.yaw(*self.orientation)


class FilterInputs:
    """Messages in (each with `now`, the receiving clock's time in s), estimates out. `reject(reason)` is told every
    refusal (its counter's name and its text); `counters` counts them and every filter outcome."""

    def __init__(self, config: FilterConfig, pad_frame: str = 'landing_pad', max_future: float = 0.2,
                 use_imu_acceleration: bool = True, reject: Callable[[str, str], None] = lambda reason, text: None,
                 on_time_jump: Callable[[float], None] = lambda back: None):
        self.filter = LandingFilter(config)
        self.pad_frame, self.max_future, self.use_imu_acceleration = pad_frame, max_future, use_imu_acceleration
        self._tell, self._on_time_jump = reject, on_time_jump
        self.counters: Counter = Counter()
        self.angular, self._angular_t = (0.0, 0.0, 0.0), -math.inf
        self._last_now: float | None = None

    def _reject(self, reason: str, detail: str = '') -> None:
        """Counted under reason, told with the detail (a value) appended."""
        self.counters[reason] += 1
        self._tell(reason, reason + detail)

    def _stamp(self, header, what: str, now: float) -> float | None:
        """The message's stamp in seconds, or None (counted) if it is in the future or long before the filter."""
        t = stamp_s(header)
        self.check_clock(now)
        if t > now + self.max_future:
            self._reject(f'{what}: stamp in the future, rejected', f' ({t - now:.3f} s ahead)')
            return None
        history = self.filter.config.history
        if self.filter.t is not None and t < self.filter.t - max(2.0, 4 * history):
            self._reject(f'{what}: stamp long before the filter, rejected', f' ({self.filter.t - t:.1f} s)')
            return None
        return t

    def check_clock(self, now: float) -> None:
        """Time running backwards by more than a second (a replay looping) resets the filter."""
        if self._last_now is not None and now < self._last_now - 1.0:
            return self.time_jumped(self._last_now - now)
        self._last_now = now

    def time_jumped(self, back: float) -> None:
        """The clock went back by `back` s: the history no longer applies."""
        self.filter.reset()
        self.counters['time_jumps'] += 1
        self._last_now, self._angular_t = None, -math.inf
        self._on_time_jump(back)

    def _count(self, outcome: str) -> None:
        self.counters[outcome] += 1
        if outcome in ('too_old', 'sonar_out_of_range'):
            self._reject(f'measurement {outcome.replace("_", " ")}, dropped')

    def vision(self, msg, now: float) -> None:
        """A geometry_msgs/PoseWithCovarianceStamped fix."""
        if msg.header.frame_id != self.pad_frame:
            return self._reject(f'vision: frame is not {self.pad_frame!r}, rejected', f' ({msg.header.frame_id!r})')
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        cov = np.array(msg.pose.covariance, float).reshape(6, 6)
        if not (_finite(p.x, p.y, p.z, q.x, q.y, q.z, q.w) and np.all(np.isfinite(cov))):
            return self._reject('vision: NaN or inf in the pose or covariance, rejected')
        block = cov[np.ix_([0, 1, 2, 5], [0, 1, 2, 5])]
        if not np.allclose(block, block.T, atol=1e-12, rtol=1e-6):
            return self._reject('vision: covariance not symmetric, rejected')
        if np.linalg.eigvalsh(block).min() <= 0.0:
            return self._reject('vision: covariance not positive definite, rejected')
        norm = math.sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w)
        if abs(norm - 1.0) > 0.01:
            return self._reject('vision: orientation is not a unit quaternion, rejected')
        t = self._stamp(msg.header, 'vision', now)
        if t is not None:
            yaw = Attitude.from_quaternion(q.x / norm, q.y / norm, q.z / norm, q.w / norm).yaw
            self._count(self.filter.add_vision(t, (p.x, p.y, p.z), yaw, block))

    def delay(self, data) -> None:
        """aruco_pose/vision_delay (std_msgs/Float64MultiArray): the delay and its standard deviation, s."""
        values = list(data)
        if len(values) != 2 or not _finite(*values) or not 0.0 <= values[0] <= 1.0 or values[1] <= 0.0:
            return self._reject('vision_delay: expected [delay in 0-1 s, sigma > 0], rejected', f' ({values})')
        self._count(self.filter.add_delay(values[0], values[1]))

    def imu(self, msg, now: float) -> None:
        """A sensor_msgs/Imu sample: attitude, and the specific force if it has one and it is used."""
        q, a, w = msg.orientation, msg.linear_acceleration, msg.angular_velocity
        if msg.orientation_covariance[0] < 0 or not _finite(q.x, q.y, q.z, q.w, a.x, a.y, a.z):
            return self._reject('imu: no orientation, or NaN or inf, rejected')
        norm = math.sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w)
        if abs(norm - 1.0) > 0.01:
            return self._reject('imu: orientation is not a unit quaternion, rejected')
        t = self._stamp(msg.header, 'imu', now)
        if t is None:
            return
        force = None
        if self.use_imu_acceleration and msg.linear_acceleration_covariance[0] >= 0:
            force = np.array([a.x, a.y, a.z])
        if _finite(w.x, w.y, w.z) and t >= self._angular_t:  # the newest rate, not a late sample's
            self.angular, self._angular_t = (w.x, w.y, w.z), t
        self.filter.add_imu(ImuSample(t, Attitude.from_quaternion(q.x / norm, q.y / norm, q.z / norm, q.w / norm),
                                      force))

    def velocity(self, msg, now: float) -> None:
        """A geometry_msgs/TwistStamped flow velocity."""
        v = msg.twist.linear
        if not _finite(v.x, v.y, v.z):
            return self._reject('velocity: NaN or inf, rejected')
        t = self._stamp(msg.header, 'velocity', now)
        if t is not None:
            self._count(self.filter.add_velocity(t, (v.x, v.y, v.z)))

    def carrier(self, msg, now: float) -> None:
        """A nav_msgs/Odometry of the pad's carrier: its twist in its own frame (forward, left, turn rate)."""
        v, w = msg.twist.twist.linear, msg.twist.twist.angular
        if not _finite(v.x, v.y, w.z):
            return self._reject('carrier odometry: NaN or inf, rejected')
        t = self._stamp(msg.header, 'carrier', now)
        if t is not None:
            self._count(self.filter.add_carrier(t, (v.x, v.y), w.z))

    def sonar(self, msg, now: float) -> None:
        """A sensor_msgs/Range."""
        if not _finite(msg.range):
            return self._reject('sonar: NaN or inf, rejected')
        if not msg.min_range <= msg.range <= msg.max_range:
            return self._reject('sonar: outside the sensor\'s range, rejected',
                                f' ({msg.range:.2f} m, not {msg.min_range:.2f}-{msg.max_range:.2f} m)')
        t = self._stamp(msg.header, 'sonar', now)
        if t is not None:
            self._count(self.filter.add_sonar(t, msg.range))

    def odometry(self, now: float, attitude_variance: float, attitude_max_age: float) -> OdometryFields | None:
        """landing/odom at now, or None: no pad seen yet, or (counted, told) no IMU attitude recent enough, since the
        yaw would then be the offset alone, off by the IMU's yaw: better no estimate (the controller hovers)."""
        self.check_clock(now)
        est = self.filter.estimate(now)
        if est is None:
            return None
        if est.attitude is None:
            self._reject(f'no IMU attitude for {attitude_max_age} s: landing/odom not published')
            return None
        return odometry_fields(est, attitude_variance)

    def pad(self, now: float) -> PadFields | None:
        """landing/pad at now, or None when landing/odom has none either (not started, no recent attitude)."""
        est = self.filter.estimate(now)
        return None if est is None or est.attitude is None else pad_fields(est)


def odometry_fields(est: Estimate, attitude_variance: float) -> OdometryFields:
    """The estimate as REP-105 odometry of the drone in landing_pad: the pose in the pad's frame, the twist (against
    the pad under it) in base_link."""
    att = est.attitude
    yaw = model.wrap(att.yaw - est.x[model.PSI])
    R = model.rotation(att.roll, att.pitch, yaw)
    position, velocity = est.position, est.velocity
    p_cov, v_cov, p_yaw = est.relative_covariance()
    cov = np.zeros((6, 6))
    cov[0:3, 0:3] = p_cov
    cov[0:3, 5] = cov[5, 0:3] = p_yaw
    cov[3, 3] = cov[4, 4] = attitude_variance
    cov[5, 5] = est.P[model.PSI, model.PSI]
    tcov = np.zeros((6, 6))
    tcov[0:3, 0:3] = R.T @ v_cov @ R
    tcov[3, 3] = tcov[4, 4] = tcov[5, 5] = 1e-4
    orientation = tuple(float(v) for v in Rotation.from_matrix(R).as_quat())
    return OdometryFields(np.asarray(position, float), orientation, cov, R.T @ velocity, tcov)


@dataclass
class PadFields:
    """landing/pad's content: the pad in odom (x, y on the floor, yaw) with covariance, its velocity in its own axes
    and turn rate with covariance; and the drone in odom (the odom -> base_link transform)."""

    position: np.ndarray        # odom, z = 0
    yaw: float
    pose_covariance: np.ndarray
    linear: np.ndarray          # landing_pad's axes
    turn_rate: float
    twist_covariance: np.ndarray
    drone_position: np.ndarray  # odom
    drone_orientation: tuple    # x, y, z, w


def pad_fields(est: Estimate) -> PadFields:
    """The pad's state as REP-105 odometry of landing_pad in odom, and the drone's place in odom."""
    x, P = est.x, est.P
    psi = float(x[model.PSI])
    Rt = model.rz2(psi).T
    cov = np.zeros((6, 6))
    cov[0:2, 0:2] = P[model.C, model.C]
    cov[0:2, 5] = cov[5, 0:2] = P[model.C, model.PSI]
    cov[2, 2] = cov[3, 3] = cov[4, 4] = 1e-6  # on the floor, level
    cov[5, 5] = P[model.PSI, model.PSI]
    tcov = np.zeros((6, 6))
    tcov[0:2, 0:2] = Rt @ P[model.U, model.U] @ Rt.T
    tcov[0:2, 5] = tcov[5, 0:2] = Rt @ P[model.U, model.W]
    tcov[2, 2] = tcov[3, 3] = tcov[4, 4] = 1e-6
    tcov[5, 5] = P[model.W, model.W]
    att = est.attitude
    drone = model.rotation(att.roll, att.pitch, att.yaw)  # odom's yaw is the IMU's
    return PadFields(np.array([*x[model.C], 0.0]), psi, cov, np.array([*(Rt @ x[model.U]), 0.0]), float(x[model.W]),
                     tcov, np.asarray(x[model.Q], float).copy(),
                     tuple(float(v) for v in Rotation.from_matrix(drone).as_quat()))


def odometry_message(odom: OdometryFields, angular: tuple, stamp, pad_frame: str, base_frame: str) -> Odometry:
    """landing/odom as the node publishes it: the fields, the newest angular rate, stamped and framed."""
    msg = Odometry()
    msg.header.stamp, msg.header.frame_id, msg.child_frame_id = stamp, pad_frame, base_frame
    pose = msg.pose.pose
    pose.position.x, pose.position.y, pose.position.z = (float(v) for v in odom.position)
    pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w = odom.orientation
    msg.pose.covariance = [float(v) for v in odom.pose_covariance.reshape(-1)]
    msg.twist.twist.linear.x, msg.twist.twist.linear.y, msg.twist.twist.linear.z = (float(v) for v in odom.linear)
    msg.twist.twist.angular.x, msg.twist.twist.angular.y, msg.twist.twist.angular.z = angular
    msg.twist.covariance = [float(v) for v in odom.twist_covariance.reshape(-1)]
    return msg


def pad_message(pad: PadFields, stamp, odom_frame: str, pad_frame: str) -> Odometry:
    """landing/pad as the node publishes it: the pad in odom, its twist in its own axes, stamped and framed."""
    msg = Odometry()
    msg.header.stamp, msg.header.frame_id, msg.child_frame_id = stamp, odom_frame, pad_frame
    pose = msg.pose.pose
    pose.position.x, pose.position.y, pose.position.z = (float(v) for v in pad.position)
    pose.orientation.z, pose.orientation.w = math.sin(pad.yaw / 2), math.cos(pad.yaw / 2)
    msg.pose.covariance = [float(v) for v in pad.pose_covariance.reshape(-1)]
    msg.twist.twist.linear.x, msg.twist.twist.linear.y, msg.twist.twist.linear.z = (float(v) for v in pad.linear)
    msg.twist.twist.angular.z = pad.turn_rate
    msg.twist.covariance = [float(v) for v in pad.twist_covariance.reshape(-1)]
    return msg
