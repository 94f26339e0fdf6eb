"""ROS 2 node: landing/odom, landing/pad, ardrone/state, ardrone/battery, ardrone/sonar, ardrone/velocity, ardrone/imu
-> cmd_vel, ardrone/takeoff, ardrone/land, the ardrone/camera service, landing/phase; offers landing/start and
landing/abort. All the logic is phases.py's (and the modules it is split into)."""
from __future__ import annotations

import math

import numpy as np
from geometry_msgs.msg import Twist, TwistStamped
from nav_msgs.msg import Odometry
from rclpy.exceptions import ParameterException
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import BatteryState, Imu, Range
from std_msgs.msg import Empty, String
from std_srvs.srv import SetBool, Trigger

from landing_common.node_parameters import NodeParameters
from landing_common.node_process import run_node
from landing_common.qos import COMMANDER_QOS

from .readings import PadMotion, altitude_of, estimate_from_odometry, flow_of, heading_of, pad_motion_of, with_pad
from .parameters import controller_config, parameter_specs
from .config import ControllerConfig
from .estimate import Estimate
from .phases import LandingController
from .states import Action



PAD_MAX_AGE = 0.1  # s between landing/odom's stamp and landing/pad's for the pad's motion to apply (both at 50 Hz)


class LandingControllerNode(Node):
    """The landing state machine as a node: estimates and drone state in, cmd_vel and phases out."""
    def __init__(self, **kwargs):
        super().__init__('landing_controller', **kwargs)
        config = self._declare_parameters()
        self.controller = LandingController(config)
        self.estimate: Estimate | None = None
        self.pad: PadMotion | None = None
        self.drone_state: str | None = None
        self.battery: float | None = None
        self.altitude: float | None = None
        self.flow: np.ndarray | None = None
        self.heading: float | None = None
        self.imu_at: float | None = None  # when the last ardrone/imu came (the controller's clock)
        self.cmd_pub = self.create_publisher(Twist, 'cmd_vel', COMMANDER_QOS)
        self.takeoff_pub = self.create_publisher(Empty, 'ardrone/takeoff', COMMANDER_QOS)
        self.land_pub = self.create_publisher(Empty, 'ardrone/land', 10)
        self.phase_pub = self.create_publisher(String, 'landing/phase', 10)
        self.camera = self.create_client(SetBool, 'ardrone/camera')
        self.create_subscription(Odometry, 'landing/odom', self.on_odom, 10)
        self.create_subscription(Odometry, 'landing/pad', self.on_pad, 10)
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
        """Every parameter declared (the gains and thresholds live, the rate and the drone's limits read-only)."""
        self.parameters = NodeParameters(self, parameter_specs(), on_change=self._reconfigure, check=controller_config)
        return controller_config(self.parameters.values)

    def _reconfigure(self, values: dict) -> None:
        self.controller.reconfigure(controller_config(values))

    def on_odom(self, msg: Odometry) -> None:
        """landing/odom: the estimate the next tick flies on (NaN or inf ignored)."""
        estimate = estimate_from_odometry(msg)
        if estimate is None:
            self.get_logger().warning('landing/odom with NaN or inf ignored', throttle_duration_sec=1.0)
            return
        self.estimate = estimate

    def on_pad(self, msg: Odometry) -> None:
        """landing/pad: the pad's motion, fed forward (NaN or inf ignored: a still pad)."""
        pad = pad_motion_of(msg)
        if pad is None:
            self.get_logger().warning('landing/pad with NaN or inf ignored', throttle_duration_sec=1.0)
        self.pad = pad

    def on_battery(self, msg: BatteryState) -> None:
        """ardrone/battery: the charge left."""
        if math.isfinite(msg.percentage):
            self.battery = msg.percentage

    def on_sonar(self, msg: Range) -> None:
        """ardrone/sonar: the height above the floor."""
        self.altitude = altitude_of(msg)

    def on_velocity(self, msg: TwistStamped) -> None:
        """ardrone/velocity: the drone's own flow velocity."""
        self.flow = flow_of(msg)

    def on_imu(self, msg: Imu) -> None:
        """ardrone/imu: the heading, for the search's dead reckoning."""
        self.heading = heading_of(msg)
        self.imu_at = self.get_clock().now().nanoseconds * 1e-9

    def on_start(self, _request, response):
        """landing/start: begin a landing (refused while one runs)."""
        response.success = self.controller.start()
        response.message = 'landing started' if response.success else f'busy: {self.controller.phase}'
        return response

    def on_abort(self, _request, response):
        """landing/abort: abort now (the failsafe lands or hovers)."""
        self.controller.abort('abort requested (landing/abort)')
        response.success, response.message = True, 'aborting'
        return response

    def tick(self) -> None:
        """One control step: the decision's command, actions and phase published."""
        now = self.get_clock().now().nanoseconds * 1e-9
        age = None if self.imu_at is None else now - self.imu_at
        estimate = None if self.estimate is None else with_pad(self.estimate, self.pad, PAD_MAX_AGE)
        decision = self.controller.step(now, estimate, self.drone_state, self.battery, self.altitude, self.flow,
                                        self.heading, age)
        for action in decision.actions:
            if action is Action.TAKEOFF:
                self.takeoff_pub.publish(Empty())
            elif action is Action.LAND:
                self.land_pub.publish(Empty())
            elif action in (Action.CAMERA_FRONT, Action.CAMERA_BOTTOM):
                bottom = action is Action.CAMERA_BOTTOM
                self.camera_requests.append(bottom)
                if self.camera.service_is_ready():
                    self.camera.call_async(SetBool.Request(data=bottom))
                else:
                    self.get_logger().warning('ardrone/camera is not available: camera not switched')
        c = decision.command
        twist = Twist()
        twist.linear.x, twist.linear.y, twist.linear.z, twist.angular.z = c.forward, c.left, c.up, c.turn_left
        self.cmd_pub.publish(twist)
        for event in decision.events:
            self.get_logger().info(event)
        if decision.phase != self._phase:
            self.get_logger().info(f'phase {self._phase} -> {decision.phase}: {decision.reason}')
            self._phase = decision.phase
        self.phase_pub.publish(String(data=decision.phase))


def main(args=None, stop=None) -> int:
    """Run the node until Ctrl-C or SIGTERM (stop, when the entry point took them before the imports)."""
    return run_node('landing_controller', LandingControllerNode, (ParameterException,), args, stop)
