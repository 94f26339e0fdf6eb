"""ROS 2 node: aruco_pose/pose_with_covariance, ardrone/imu, ardrone/velocity, ardrone/sonar -> landing/odom.

landing/odom (nav_msgs/Odometry, landing_pad -> base_link) is published at a fixed rate once the filter has seen the
pad: the pose with its covariance (roll and pitch from the IMU), and as REP-105 asks the twist in base_link. Every
message is checked first; what fails is counted and warned about (at most once a second per reason), never fused.
"""
from __future__ import annotations

import math
import time
from collections import Counter

import numpy as np
import rclpy
from geometry_msgs.msg import PoseWithCovarianceStamped, TwistStamped
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.clock import JumpThreshold
from rclpy.duration import Duration
from rclpy.exceptions import ParameterException
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.time import Time
from sensor_msgs.msg import Imu, Range
from std_srvs.srv import Trigger

from . import model
from .filter import FilterConfig, ImuSample, LandingFilter
from .model import Attitude

FILTER_PARAMETERS = {  # name: (description, range)
    'history': ('measurements kept for late fusion, s', (0.5, 5.0)),
    'accel_noise': ('acceleration noise with the IMU force, m/s^2/sqrt(Hz)', (0.01, 20.0)),
    'accel_noise_without_imu': ('acceleration noise without it, m/s^2/sqrt(Hz)', (0.01, 50.0)),
    'offset_noise': ('yaw offset random walk, rad/sqrt(s)', (1e-6, 1.0)),
    'bias_noise': ('flow bias random walk, m/s/sqrt(s)', (1e-6, 1.0)),
    'initial_scale_sigma': ("the flow's scale error at the start (fraction)", (1e-4, 1.0)),
    'scale_noise': ("random walk of the flow's scale error, 1/sqrt(s)", (0.0, 1.0)),
    'velocity_noise': ('flow velocity noise (x, y), m/s', (1e-4, 5.0)),
    'vertical_velocity_noise': ('flow velocity noise (z), m/s', (1e-4, 5.0)),
    'sonar_noise': ('sonar noise, m', (1e-4, 1.0)),
    'sonar_min': ('shortest sonar range used, m', (0.0, 10.0)),
    'sonar_max': ('longest sonar range used, m', (0.1, 20.0)),
    'velocity_min_interval': ('flow velocity fused at most this often, s', (0.0, 1.0)),
    'sonar_min_interval': ('sonar fused at most this often, s', (0.0, 1.0)),
    'vision_delay': ('initial guess of how late images are stamped after their capture, s', (0.0, 1.0)),
    'vision_delay_sigma': ('its uncertainty, s', (1e-4, 1.0)),
    'delay_noise': ('random walk of the vision delay, s/sqrt(s)', (0.0, 1.0)),
    'gate_probability': ('chi-square probability of the Mahalanobis gate', (0.5, 0.99999)),
    'max_rejections': ('rejections in a row before a measurement is accepted anyway', (1, 1000)),
    'attitude_max_age': ('oldest IMU attitude the published estimate may use (none: nothing published), s',
                         (0.01, 5.0)),
}


def _finite(*values) -> bool:
    return all(math.isfinite(v) for v in values)


class LandingEkfNode(Node):
    def __init__(self, **kwargs):
        super().__init__('landing_ekf', **kwargs)
        p = self._declare_parameters()
        if p['sonar_min'] >= p['sonar_max']:
            raise ParameterException('parameter sonar_min: must be below sonar_max', [])
        self.filter = LandingFilter(FilterConfig(**{k: p[k] for k in FILTER_PARAMETERS}))
        self.p = p
        self.counters: Counter = Counter()
        self._warned: dict[str, float] = {}
        self._last_now: float | None = None
        self._angular = (0.0, 0.0, 0.0)
        self.odom_pub = self.create_publisher(Odometry, 'landing/odom', 10)
        self.create_subscription(PoseWithCovarianceStamped, 'aruco_pose/pose_with_covariance', self.on_vision, 10)
        # Best effort as the driver publishes, 0.2 s of navdata deep (at the driver's 50 Hz): while a late fix
        # rewinds the filter (tens of ms on a busy machine) navdata waits; a deeper queue would, on a machine too
        # busy to keep up, hand the filter ever older samples (it fell a second behind with one of a second).
        navdata = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10, reliability=ReliabilityPolicy.BEST_EFFORT)
        self.create_subscription(Imu, 'ardrone/imu', self.on_imu, navdata)
        self.create_subscription(TwistStamped, 'ardrone/velocity', self.on_velocity, navdata)
        self.create_subscription(Range, 'ardrone/sonar', self.on_sonar, navdata)
        self.create_service(Trigger, 'landing_ekf/reset', self.on_reset)
        self.create_timer(1.0 / p['rate'], self.publish)
        self.create_timer(5.0, lambda: self.get_logger().info(f'counters: {dict(self.filter.counters)}'))
        # A replayed bag that loops sends the clock back: the history no longer applies.
        self._jump_handle = self.get_clock().create_jump_callback(
            JumpThreshold(min_forward=None, min_backward=Duration(seconds=-1.0), on_clock_change=True),
            post_callback=lambda jump: self._time_jumped(-jump.delta.nanoseconds * 1e-9))

    def _declare_parameters(self) -> dict:
        defaults = FilterConfig()
        specs = {name: (getattr(defaults, name), text, bounds) for name, (text, bounds) in FILTER_PARAMETERS.items()}
        specs.update({
            'rate': (50.0, 'landing/odom rate, Hz', (1.0, 500.0)),
            'max_future': (0.2, 'stamps this far ahead of now are rejected, s', (0.0, 5.0)),
            'use_imu_acceleration': (True, 'predict with the accelerometer (else constant velocity)', None),
            'attitude_variance': (1e-4, 'roll and pitch variance reported in the pose, rad^2', (1e-9, 1.0)),
            'pad_frame': ('landing_pad', 'frame of the pose', None),
            'base_frame': ('base_link', 'child frame of landing/odom', None),
        })
        values = {}
        for name, (default, text, bounds) in specs.items():
            descriptor = ParameterDescriptor(description=text)
            if isinstance(default, int) and not isinstance(default, bool) and bounds:
                descriptor.integer_range = [IntegerRange(from_value=bounds[0], to_value=bounds[1], step=1)]
            elif bounds:
                descriptor.floating_point_range = [FloatingPointRange(from_value=float(bounds[0]),
                                                                      to_value=float(bounds[1]))]
            values[name] = self.declare_parameter(name, default, descriptor).value
        return values

    # Checks -------------------------------------------------------------------------------------------------------

    def _reject(self, reason: str) -> None:
        self.counters[reason] += 1
        now = time.monotonic()
        if now - self._warned.get(reason, -1e9) > 1.0:
            self._warned[reason] = now
            self.get_logger().warning(f'{reason} ({self.counters[reason]} so far)')

    def _stamp(self, header, what: str) -> float | None:
        """The message's stamp in seconds, or None (counted) if it is in the future or time ran backwards."""
        t = Time.from_msg(header.stamp).nanoseconds * 1e-9
        now = self.get_clock().now().nanoseconds * 1e-9
        self._check_clock(now)
        if t > now + self.p['max_future']:
            self._reject(f'{what}: stamp {t - now:.3f} s in the future, rejected')
            return None
        if self.filter.t is not None and t < self.filter.t - max(2.0, 4 * self.p['history']):
            self._reject(f'{what}: stamp {self.filter.t - t:.1f} s before the filter, rejected')
            return None
        return t

    def _check_clock(self, now: float) -> None:
        if self._last_now is not None and now < self._last_now - 1.0:
            self._time_jumped(self._last_now - now)
        self._last_now = now

    def _time_jumped(self, back: float) -> None:
        self.get_logger().warning(f'time jumped back {back:.1f} s (a replay looping?): filter reset')
        self.filter.reset()
        self.counters['time_jumps'] += 1
        self._last_now = None

    # Inputs -------------------------------------------------------------------------------------------------------

    def on_vision(self, msg: PoseWithCovarianceStamped) -> None:
        if msg.header.frame_id != self.p['pad_frame']:
            return self._reject(f'vision: frame {msg.header.frame_id!r} is not {self.p["pad_frame"]!r}, rejected')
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
        t = self._stamp(msg.header, 'vision')
        if t is not None:
            yaw = Attitude.from_quaternion(q.x / norm, q.y / norm, q.z / norm, q.w / norm).yaw
            self._count(self.filter.add_vision(t, (p.x, p.y, p.z), yaw, block))

    def on_imu(self, msg: Imu) -> None:
        q, a, w = msg.orientation, msg.linear_acceleration, msg.angular_velocity
        if msg.orientation_covariance[0] < 0 or not _finite(q.x, q.y, q.z, q.w, a.x, a.y, a.z):
            return self._reject('imu: no orientation, or NaN or inf, rejected')
        norm = math.sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w)
        if abs(norm - 1.0) > 0.01:
            return self._reject('imu: orientation is not a unit quaternion, rejected')
        t = self._stamp(msg.header, 'imu')
        if t is None:
            return
        force = None
        if self.p['use_imu_acceleration'] and msg.linear_acceleration_covariance[0] >= 0:
            force = np.array([a.x, a.y, a.z])
        if _finite(w.x, w.y, w.z):
            self._angular = (w.x, w.y, w.z)
        self.filter.add_imu(ImuSample(t, Attitude.from_quaternion(q.x / norm, q.y / norm, q.z / norm, q.w / norm),
                                      force))

    def on_velocity(self, msg: TwistStamped) -> None:
        v = msg.twist.linear
        if not _finite(v.x, v.y, v.z):
            return self._reject('velocity: NaN or inf, rejected')
        t = self._stamp(msg.header, 'velocity')
        if t is not None:
            self._count(self.filter.add_velocity(t, (v.x, v.y, v.z)))

    def on_sonar(self, msg: Range) -> None:
        if not _finite(msg.range):
            return self._reject('sonar: NaN or inf, rejected')
        if not msg.min_range <= msg.range <= msg.max_range:
            return self._reject(f'sonar: {msg.range:.2f} m outside the sensor\'s {msg.min_range}-{msg.max_range} m')
        t = self._stamp(msg.header, 'sonar')
        if t is not None:
            self._count(self.filter.add_sonar(t, msg.range))

    def _count(self, outcome: str) -> None:
        self.counters[outcome] += 1
        if outcome in ('too_old', 'sonar_out_of_range'):
            self._reject(f'measurement {outcome.replace("_", " ")}, dropped')

    def on_reset(self, _request, response):
        self.filter.reset()
        response.success, response.message = True, 'filter reset: waiting for the next vision fix'
        return response

    # Output -------------------------------------------------------------------------------------------------------

    def publish(self) -> None:
        now_time = self.get_clock().now()
        now = now_time.nanoseconds * 1e-9
        self._check_clock(now)
        est = self.filter.estimate(now)
        if est is None:
            return
        att = est.attitude
        if att is None:  # the yaw would be the offset alone, off by the IMU's yaw: better no estimate (hover)
            return self._reject(f'no IMU attitude for {self.p["attitude_max_age"]} s: landing/odom not published')
        yaw = model.wrap(att.yaw + est.x[model.O])
        R = model.rotation(att.roll, att.pitch, yaw)
        msg = Odometry()
        msg.header.stamp, msg.header.frame_id, msg.child_frame_id = now_time.to_msg(), self.p['pad_frame'], \
            self.p['base_frame']
        pose = msg.pose.pose
        pose.position.x, pose.position.y, pose.position.z = (float(v) for v in est.position)
        pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w = _quaternion(R)
        cov = np.zeros((6, 6))
        cov[0:3, 0:3] = est.P[0:3, 0:3]
        cov[0:3, 5] = cov[5, 0:3] = est.P[0:3, model.O]
        cov[3, 3] = cov[4, 4] = self.p['attitude_variance']
        cov[5, 5] = est.P[model.O, model.O]
        msg.pose.covariance = [float(v) for v in cov.reshape(-1)]
        body = R.T @ est.velocity
        msg.twist.twist.linear.x, msg.twist.twist.linear.y, msg.twist.twist.linear.z = (float(v) for v in body)
        msg.twist.twist.angular.x, msg.twist.twist.angular.y, msg.twist.twist.angular.z = self._angular
        tcov = np.zeros((6, 6))
        tcov[0:3, 0:3] = R.T @ est.P[model.V, model.V] @ R
        tcov[3, 3] = tcov[4, 4] = tcov[5, 5] = 1e-4
        msg.twist.covariance = [float(v) for v in tcov.reshape(-1)]
        self.odom_pub.publish(msg)


def _quaternion(R: np.ndarray) -> tuple[float, float, float, float]:
    from scipy.spatial.transform import Rotation
    return tuple(float(v) for v in Rotation.from_matrix(R).as_quat())


def main(args=None) -> int:
    rclpy.init(args=args)
    try:
        node = LandingEkfNode()
    except ParameterException as exc:
        print(f'landing_ekf: cannot start: {exc}', flush=True)
        rclpy.try_shutdown()
        return 2
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0
