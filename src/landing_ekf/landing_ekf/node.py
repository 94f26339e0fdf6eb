"""ROS 2 node: aruco_pose/pose_with_covariance, ardrone/imu, ardrone/velocity, ardrone/sonar -> landing/odom and
landing/pad, with /tf (odom -> base_link, odom -> landing_pad) and the flown path on landing/path.

landing/odom (nav_msgs/Odometry, landing_pad -> base_link) is published at a fixed rate once the filter has seen the
pad: the pose with its covariance (roll and pitch from the IMU), and as REP-105 asks the twist in base_link (the
drone's velocity against the pad under it). landing/pad (odom -> landing_pad) is the pad's own state: where it is,
its velocity (in its own axes) and turn rate, with covariances; a still pad reads still. Every message is checked
first; what fails is counted and warned about (at most once a second per reason), never fused.
"""
from __future__ import annotations

import time

from geometry_msgs.msg import PoseWithCovarianceStamped, TwistStamped
from nav_msgs.msg import Odometry, Path
from rclpy.clock import JumpThreshold
from rclpy.duration import Duration
from rclpy.exceptions import ParameterException
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import Imu, Range
from std_msgs.msg import Float64, Float64MultiArray
from std_srvs.srv import Trigger
from tf2_msgs.msg import TFMessage

from landing_common.node_parameters import NodeParameters
from landing_common.node_process import run_node

from .display import PATH_EVERY, FlownPath, drone_transform, odometry_transform
from .inputs import FilterInputs, filter_config, odometry_message, pad_message, parameter_specs


class LandingEkfNode(Node):
    """The filter as a node: vision, IMU, flow and sonar in, landing/odom, landing/pad, /tf and the path out."""
    def __init__(self, **kwargs):
        super().__init__('landing_ekf', **kwargs)
        self.parameters = NodeParameters(self, parameter_specs(), on_change=self._reconfigure, check=filter_config)
        p = self.parameters.values
        config = filter_config(p)
        self._warned: dict[str, float] = {}
        self.inputs = FilterInputs(config, p['pad_frame'], p['max_future'], p['use_imu_acceleration'], self._warn,
                                   self._time_jumped)
        self.filter = self.inputs.filter
        self.counters = self.inputs.counters
        self.p = p
        self.odom_pub = self.create_publisher(Odometry, 'landing/odom', 10)
        self.pad_pub = self.create_publisher(Odometry, 'landing/pad', 10)
        self.tf_pub = self.create_publisher(TFMessage, '/tf', 100)  # tf2's broadcaster QoS
        self.path_pub = self.create_publisher(Path, 'landing/path', 1)
        self.delay_pub = self.create_publisher(Float64, 'landing_ekf/vision_delay', 10)
        self.path = FlownPath()
        self.create_subscription(PoseWithCovarianceStamped, 'aruco_pose/pose_with_covariance', self.on_vision, 10)
        self.create_subscription(Float64MultiArray, 'aruco_pose/vision_delay', self.on_delay, 10)
        # Best effort as the driver publishes, 0.2 s of navdata deep (at the driver's 50 Hz): while a late fix
        # rewinds the filter (tens of ms on a busy machine) navdata waits; a deeper queue would, on a machine too
        # busy to keep up, hand the filter ever older samples (it fell a second behind with one of a second).
        navdata = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10, reliability=ReliabilityPolicy.BEST_EFFORT)
        self.create_subscription(Imu, 'ardrone/imu', self.on_imu, navdata)
        self.create_subscription(TwistStamped, 'ardrone/velocity', self.on_velocity, navdata)
        self.create_subscription(Range, 'ardrone/sonar', self.on_sonar, navdata)
        if p['carrier_odom']:
            self.create_subscription(Odometry, p['carrier_odom'], self.on_carrier, 10)
        self.create_service(Trigger, 'landing_ekf/reset', self.on_reset)
        self.create_timer(1.0 / p['rate'], self.publish)
        self.create_timer(5.0, lambda: self.get_logger().info(f'counters: {self.all_counters()}'))
        self.create_timer(1.0, self.publish_delay)
        # A replayed bag that loops sends the clock back: the history no longer applies.
        self._jump_handle = self.get_clock().create_jump_callback(
            JumpThreshold(min_forward=None, min_backward=Duration(seconds=-1.0), on_clock_change=True),
            post_callback=self._clock_jumped)

    def _reconfigure(self, values: dict) -> None:
        self.filter.reconfigure(filter_config(values))

    def all_counters(self) -> dict:
        """The filter's outcomes (fused, rejected, late, imu_late...) and the refusals of the inputs."""
        return {**self.filter.counters, **self.counters}

    # Inputs -------------------------------------------------------------------------------------------------------

    def _warn(self, reason: str, text: str) -> None:
        now = time.monotonic()
        if now - self._warned.get(reason, -1e9) > 1.0:
            self._warned[reason] = now
            self.get_logger().warning(f'{text} ({self.counters[reason]} so far)')

    def _time_jumped(self, back: float) -> None:
        self.get_logger().warning(f'time jumped back {back:.1f} s (a replay looping?): filter reset')

    def _clock_jumped(self, jump) -> None:
        self.inputs.time_jumped(-jump.delta.nanoseconds * 1e-9)
        self.path.clear()

    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def on_vision(self, msg: PoseWithCovarianceStamped) -> None:
        """A vision fix (pose with covariance) into the filter."""
        self._guarded('vision', self.inputs.vision, msg)

    def on_delay(self, msg: Float64MultiArray) -> None:
        """aruco_pose's measured vision delay (delay, sigma): a measurement of the filter's delay state."""
        self._guarded('vision_delay', lambda m, _now: self.inputs.delay(m.data), msg)

    def on_imu(self, msg: Imu) -> None:
        """An IMU sample into the filter."""
        self._guarded('imu', self.inputs.imu, msg)

    def on_velocity(self, msg: TwistStamped) -> None:
        """A flow velocity into the filter."""
        self._guarded('velocity', self.inputs.velocity, msg)

    def on_sonar(self, msg: Range) -> None:
        """A sonar reading into the filter."""
        self._guarded('sonar', self.inputs.sonar, msg)

    def on_carrier(self, msg: Odometry) -> None:
        """The pad's carrier's odometry into the filter."""
        self._guarded('carrier', self.inputs.carrier, msg)

    def _guarded(self, what: str, handle, msg) -> None:
        """handle(msg, now); a fault of the filter's own is told and counted, and the filter starts over (no
        estimate until the next fixes: the controller hovers) rather than the node dying with the drone in the air."""
        try:
            handle(msg, self._now())
        except Exception as exc:  # noqa: BLE001 - no message may stop the node
            self.counters['filter_faults'] += 1
            self.filter.reset()
            self.get_logger().error(f'{what}: {type(exc).__name__}: {exc}; the filter starts over '
                                    f'({self.counters["filter_faults"]} so far)')

    def on_reset(self, _request, response):
        """landing_ekf/reset: start the filter over."""
        self.filter.reset()
        self.path.clear()
        response.success, response.message = True, 'filter reset: waiting for the next vision fix'
        return response

    # Output -------------------------------------------------------------------------------------------------------

    def publish(self) -> None:
        """landing/odom, landing/pad, the TF and the path at the output rate."""
        now_time = self.get_clock().now()
        now = now_time.nanoseconds * 1e-9
        odom = self.inputs.odometry(now, self.p['attitude_variance'], self.p['attitude_max_age'])
        if odom is None:
            return
        msg = odometry_message(odom, self.inputs.angular, now_time.to_msg(), self.p['pad_frame'],
                               self.p['base_frame'])
        self.odom_pub.publish(msg)
        pad = self.inputs.pad(now)
        pad_msg = pad_message(pad, msg.header.stamp, self.p['odom_frame'], self.p['pad_frame'])
        self.pad_pub.publish(pad_msg)
        drone = drone_transform(pad_msg.header, self.p['base_frame'], pad.drone_position, pad.drone_orientation)
        self.tf_pub.publish(TFMessage(transforms=[odometry_transform(pad_msg), drone]))
        if self.path.add(msg) and self.path.kept % PATH_EVERY == 1 and self.path_pub.get_subscription_count():
            self.path_pub.publish(self.path.message())


    def publish_delay(self) -> None:
        """landing_ekf/vision_delay at 1 Hz: how late the filter finds the images stamped (the link's latency less
        the 75 ms the driver assumes), once it has started."""
        delay = self.filter.vision_delay
        if delay is not None:
            self.delay_pub.publish(Float64(data=delay))


def main(args=None, stop=None) -> int:
    """Run the node until Ctrl-C or SIGTERM (stop, when the entry point took them before the imports)."""
    return run_node('landing_ekf', LandingEkfNode, (ParameterException,), args, stop,
                    at_stop=lambda node: node.get_logger().info(f'counters at stop: {node.all_counters()}'))
