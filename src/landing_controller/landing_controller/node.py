"""ROS 2 node: landing/odom, ardrone/state, ardrone/battery, ardrone/sonar, ardrone/velocity, ardrone/imu -> cmd_vel,
ardrone/takeoff, ardrone/land, the ardrone/camera service, landing/phase; offers landing/start and landing/abort. All
the logic is phases.py's."""
from __future__ import annotations

import dataclasses
import math
import signal

import numpy as np
import rclpy
from geometry_msgs.msg import Twist, TwistStamped
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.duration import Duration
from rclpy.exceptions import ParameterException
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import LivelinessPolicy, QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
from rclpy.signals import SignalHandlerOptions
from rclpy.time import Time
from sensor_msgs.msg import BatteryState, Imu, Range
from std_msgs.msg import Empty, String
from std_srvs.srv import SetBool, Trigger

from .guidance import DroneLimits
from .phases import ControllerConfig, Estimate, LandingController

# The commander's QoS, the one ardrone_driver's commander_only obeys (ardrone_driver/node.py has the same): each
# command asserts the liveliness, which the control rate renews many times within the lease.
COMMANDER_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                           liveliness=LivelinessPolicy.MANUAL_BY_TOPIC,
                           liveliness_lease_duration=Duration(seconds=1.0))

RANGES = {  # parameter: (low, high); every float and int field of ControllerConfig has one
    'approach_altitude': (0.3, 3.0), 'search_altitude': (0.3, 5.0), 'switch_distance': (0.1, 5.0),
    'acceptance_radius': (0.01, 1.0), 'retreat_radius': (0.02, 2.0), 'still_speed': (0.01, 1.0),
    'still_time': (0.0, 10.0), 'descent_rate': (0.05, 1.5), 'cutoff_height': (0.05, 1.0),
    'approach_speed': (0.1, 3.0), 'kp': (0.0, 20.0), 'ki': (0.0, 10.0), 'kd': (0.0, 20.0),
    'integral_limit': (0.0, 5.0), 'integral_zone': (0.0, 10.0), 'max_accel': (0.1, 10.0), 'kp_z': (0.0, 10.0),
    'kp_yaw': (0.0, 10.0),
    'search_yaw_rate': (0.05, 3.0), 'search_climb_time': (0.0, 30.0), 'search_look_time': (0.0, 30.0),
    'search_wide_altitude': (0.3, 3.0), 'search_wide_yaw_rate': (0.05, 3.0), 'search_brake': (0.0, 10.0),
    'search_hold_kp': (0.0, 10.0), 'search_hold_reach': (0.05, 10.0),
    'touchdown_radius': (0.005, 0.5), 'touchdown_speed': (0.005, 1.0), 'touchdown_lead': (0.0, 2.0),
    'touchdown_sigma': (0.001, 1.0), 'centre_timeout': (0.5, 60.0), 'final_descent_rate': (0.05, 1.5),
    'vz_response': (0.05, 5.0), 'response_lag': (0.0, 1.0), 'land_height': (0.0, 1.0), 'land_lead': (0.0, 1.0),
    'switch_speed': (0.05, 3.0), 'slow_distance': (0.0, 5.0), 'front_view_down': (0.05, 1.0),
    'front_view_side': (0.05, 1.2), 'dropout_time': (0.0, 30.0),
    'view_ahead': (-0.5, 0.5), 'transit_kp': (0.0, 20.0), 'transit_ki': (0.0, 10.0), 'transit_kd': (0.0, 20.0),
    'search_kp_z': (0.05, 5.0), 'search_step_time': (0.05, 10.0), 'search_pause_time': (0.0, 10.0),
    'search_low_altitude': (0.25, 3.0), 'search_mid_altitude': (0.25, 3.0), 'search_far_altitude': (0.25, 3.0),
    'sigma_known': (0.01, 5.0),
    'descend_sigma_max': (0.005, 1.0), 'lost_sigma': (0.01, 5.0), 'lost_hold': (0.0, 30.0),
    'unseen_sigma': (0.005, 1.0), 'bottom_view': (0.01, 2.0), 'blind_time': (0.1, 30.0), 'relocate_step': (0.05, 2.0),
    'relocate_leg_time': (0.5, 30.0), 'relocate_look_time': (0.0, 60.0),
    'max_retries': (0, 20), 'estimate_timeout': (0.05, 5.0), 'takeoff_timeout': (1.0, 120.0),
    'search_timeout': (1.0, 600.0), 'approach_timeout': (1.0, 600.0), 'align_timeout': (1.0, 600.0),
    'relocate_timeout': (1.0, 600.0), 'descend_timeout': (1.0, 600.0), 'touchdown_timeout': (0.5, 60.0),
    'battery_min': (0.0, 0.9), 'command_rate_limit': (0.1, 100.0), 'geofence': (0.5, 100.0),
}
LIMIT_RANGES = {'euler_angle_max': (0.05, 0.52), 'control_vz_max': (0.2, 2.0), 'control_yaw': (0.7, 6.11),
                'c1': (0.1, 5.0)}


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
    return Estimate(Time.from_msg(msg.header.stamp).nanoseconds * 1e-9, np.array([p.x, p.y, p.z]),
                    R @ np.array([v.x, v.y, v.z]), yaw_of(q), sigma)


def yaw_of(q) -> float:
    """The yaw (about z, REP-103) of a unit quaternion message."""
    return math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))


class LandingControllerNode(Node):
    def __init__(self, **kwargs):
        super().__init__('landing_controller', **kwargs)
        config = self._declare_parameters()
        self.controller = LandingController(config)
        self.estimate: Estimate | None = None
        self.drone_state: str | None = None
        self.battery: float | None = None
        self.altitude: float | None = None
        self.flow: np.ndarray | None = None
        self.heading: float | None = None
        self.cmd_pub = self.create_publisher(Twist, 'cmd_vel', COMMANDER_QOS)
        self.takeoff_pub = self.create_publisher(Empty, 'ardrone/takeoff', COMMANDER_QOS)
        self.land_pub = self.create_publisher(Empty, 'ardrone/land', 10)
        self.phase_pub = self.create_publisher(String, 'landing/phase', 10)
        self.camera = self.create_client(SetBool, 'ardrone/camera')
        self.create_subscription(Odometry, 'landing/odom', self.on_odom, 10)
        self.create_subscription(String, 'ardrone/state', lambda m: setattr(self, 'drone_state', m.data), 10)
        self.create_subscription(BatteryState, 'ardrone/battery', self.on_battery, 10)
        self.create_subscription(Range, 'ardrone/sonar', self.on_sonar, qos_profile_sensor_data)
        self.create_subscription(TwistStamped, 'ardrone/velocity', self.on_velocity, qos_profile_sensor_data)
        self.create_subscription(Imu, 'ardrone/imu', self.on_imu, qos_profile_sensor_data)
        self.create_service(Trigger, 'landing/start', self.on_start)
        self.create_service(Trigger, 'landing/abort', self.on_abort)
        self.create_timer(1.0 / self.get_parameter('rate').value, self.tick)
        self._phase = None
        self.camera_requests: list[bool] = []

    def _declare_parameters(self) -> ControllerConfig:
        defaults = ControllerConfig()
        values = {}
        specs = {f.name: getattr(defaults, f.name) for f in dataclasses.fields(defaults) if f.name != 'limits'}
        for name, default in specs.items():
            values[name] = self._declare(name, default, RANGES.get(name))
        limits = {f.name: self._declare(f.name, getattr(defaults.limits, f.name), LIMIT_RANGES[f.name])
                  for f in dataclasses.fields(defaults.limits)}
        self._declare('rate', 25.0, (1.0, 200.0))
        if values['failsafe'] not in ('land', 'hover'):
            raise ParameterException(f"parameter failsafe: {values['failsafe']!r} is not land or hover", [])
        if values['retreat_radius'] <= values['acceptance_radius']:
            raise ParameterException('parameter retreat_radius: must exceed acceptance_radius', [])
        return ControllerConfig(**values, limits=DroneLimits(**limits))

    def _declare(self, name, default, bounds):
        descriptor = ParameterDescriptor(description=f'landing controller: {name.replace("_", " ")}')
        if isinstance(default, bool) or bounds is None:
            pass
        elif isinstance(default, int):
            descriptor.integer_range = [IntegerRange(from_value=bounds[0], to_value=bounds[1], step=1)]
        else:
            descriptor.floating_point_range = [FloatingPointRange(from_value=float(bounds[0]),
                                                                  to_value=float(bounds[1]))]
        return self.declare_parameter(name, default, descriptor).value

    def on_odom(self, msg: Odometry) -> None:
        estimate = estimate_from_odometry(msg)
        if estimate is None:
            self.get_logger().warning('landing/odom with NaN or inf ignored', throttle_duration_sec=1.0)
            return
        self.estimate = estimate

    def on_battery(self, msg: BatteryState) -> None:
        if math.isfinite(msg.percentage):
            self.battery = msg.percentage

    def on_sonar(self, msg: Range) -> None:
        valid = math.isfinite(msg.range) and msg.min_range <= msg.range <= msg.max_range
        self.altitude = msg.range if valid else None

    def on_velocity(self, msg: TwistStamped) -> None:
        """The drone's own flow velocity (body forward, left), to brake on while searching."""
        v = msg.twist.linear
        self.flow = np.array([v.x, v.y]) if math.isfinite(v.x) and math.isfinite(v.y) else None

    def on_imu(self, msg: Imu) -> None:
        """The drone's heading (the IMU's yaw), to hold position on the flow while searching."""
        q = msg.orientation
        known = all(math.isfinite(v) for v in (q.x, q.y, q.z, q.w)) and msg.orientation_covariance[0] >= 0
        self.heading = yaw_of(q) if known else None

    def on_start(self, _request, response):
        response.success = self.controller.start()
        response.message = 'landing started' if response.success else f'busy: {self.controller.phase}'
        return response

    def on_abort(self, _request, response):
        self.controller.abort('abort requested (landing/abort)')
        response.success, response.message = True, 'aborting'
        return response

    def tick(self) -> None:
        now = self.get_clock().now().nanoseconds * 1e-9
        decision = self.controller.step(now, self.estimate, self.drone_state, self.battery, self.altitude, self.flow,
                                        self.heading)
        for action in decision.actions:
            if action == 'takeoff':
                self.takeoff_pub.publish(Empty())
            elif action == 'land':
                self.land_pub.publish(Empty())
            elif action.startswith('camera_'):
                bottom = action == 'camera_bottom'
                self.camera_requests.append(bottom)
                if self.camera.service_is_ready():
                    self.camera.call_async(SetBool.Request(data=bottom))
                else:
                    self.get_logger().warning('ardrone/camera is not available: camera not switched')
        c = decision.command
        twist = Twist()
        twist.linear.x, twist.linear.y, twist.linear.z, twist.angular.z = c.forward, c.left, c.up, c.turn_left
        self.cmd_pub.publish(twist)
        if decision.phase != self._phase:
            self.get_logger().info(f'phase {self._phase} -> {decision.phase}: {decision.reason}')
            self._phase = decision.phase
        self.phase_pub.publish(String(data=decision.phase))


def main(args=None) -> int:
    # Ctrl-C and SIGTERM stop this node before ROS shuts down (rclpy's own handler would shut the context down
    # first, under threads and callbacks still publishing: 'publisher's context is invalid'). Both are set here,
    # as rclpy's would be: a process started in the background of a script inherits SIGINT ignored.
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    signal.signal(signal.SIGINT, signal.default_int_handler)
    signal.signal(signal.SIGTERM, signal.default_int_handler)
    try:
        node = LandingControllerNode()
    except ParameterException as exc:
        print(f'landing_controller: cannot start: {exc}', flush=True)
        rclpy.try_shutdown()
        return 2
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    try:
        while rclpy.ok():
            executor.spin_once(timeout_sec=0.1)  # a Ctrl-C is taken within 0.1 s
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        executor.remove_node(node)
        node.destroy_node()
        rclpy.try_shutdown()
    return 0
