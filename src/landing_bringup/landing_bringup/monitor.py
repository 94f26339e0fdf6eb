"""The orchestrator's own node during a live landing: it records the phases, the controller's reasons, the estimates,
the vision fixes, the simulator's truth and the commands at their stamps (the report's series), and calls
landing/start."""
from __future__ import annotations

import time

import rclpy
from geometry_msgs.msg import PoseStamped, Twist
from landing_bag.evaluation import odometry_row
from landing_bag.series import Command, Event, Fix, PhaseChange
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import Log
from rclpy.parameter import Parameter
from rclpy.time import Time
from std_msgs.msg import Empty, Float64, String
from std_srvs.srv import Trigger

EVENT_PREFIXES = ('phase ', 'dropout', 'link ')  # the controller's log lines a report keeps (landing_controller.node)


class Monitor:
    """This process's node: records phases, estimates, vision, truth and commands; calls landing/start."""

    def __init__(self, real_time_factor: float | None = None):
        # On the simulator's clock when it has one: the report's times are then simulated seconds.
        self.rate = real_time_factor or 1.0
        overrides = [Parameter('use_sim_time', Parameter.Type.BOOL, real_time_factor is not None)]
        self.node = rclpy.create_node('landing_orchestrator', parameter_overrides=overrides)
        self._sim_time = real_time_factor is not None
        self.series = {'phase': [], 'odom': [], 'vision': [], 'truth': [], 'pad': [], 'cmd': [], 'land': [],
                       'events': [], 'vision_delay': []}
        self.state = None
        self.state_heard = -1e9  # time.monotonic() of the last ardrone/state
        self.started = False  # landing/start accepted: the drone may be flying from now on
        n = self.node
        # Messages without a header are put at the time their publisher sent them (DDS's source timestamp), not
        # at their arrival: this process may fall a second behind on a busy machine, and a late land command once
        # read as ground contact before it.
        n.create_subscription(String, 'landing/phase', lambda m, info: self._phase(m.data, self._sent_at(info)), 10)
        n.create_subscription(String, 'ardrone/state', self._state, 10)
        n.create_subscription(Log, '/rosout', self._log, 100)
        n.create_subscription(Odometry, 'landing/odom', lambda m: self._odometry('odom', m), 10)
        n.create_subscription(Odometry, 'sim/ground_truth', lambda m: self._odometry('truth', m), 10)
        n.create_subscription(Odometry, 'sim/pad', lambda m: self._odometry('pad', m), 10)
        n.create_subscription(PoseStamped, 'aruco_pose/pose', self._vision, 10)
        n.create_subscription(Empty, 'ardrone/land', lambda _, info: self.series['land'].append(self._sent_at(info)),
                              10)
        n.create_subscription(Twist, 'cmd_vel', lambda m, info: self.series['cmd'].append(
            Command(self._sent_at(info), m.linear.x, m.linear.y, m.linear.z, m.angular.z)), 10)
        n.create_subscription(Float64, 'landing_ekf/vision_delay',
                              lambda m: self.series['vision_delay'].append((round(self.now(), 3), m.data)), 10)
        self.start_client = n.create_client(Trigger, 'landing/start')
        self.abort_client = n.create_client(Trigger, 'landing/abort')
        self.land_pub = n.create_publisher(Empty, 'ardrone/land', 10)
        self.t0 = None if self._sim_time else time.monotonic()

    def now(self) -> float:
        """Seconds since this monitor started: of the run's clock (from its first /clock on), else monotonic."""
        if not self._sim_time:
            return time.monotonic() - self.t0
        t = self.node.get_clock().now().nanoseconds * 1e-9
        if self.t0 is None and t > 0.0:
            self.t0 = t
        return 0.0 if self.t0 is None else t - self.t0

    def _state(self, msg: String) -> None:
        self.state, self.state_heard = msg.data, time.monotonic()

    def state_now(self) -> str | None:
        """The drone's state as the driver says it now (5 Hz), None when the driver has been silent for a second."""
        return self.state if time.monotonic() - self.state_heard < 1.0 else None

    def _phase(self, phase: str, t: float) -> None:
        if not self.series['phase'] or self.series['phase'][-1].phase != phase:
            self.series['phase'].append(PhaseChange(t, phase))

    def _log(self, msg: Log) -> None:
        """The controller's phase changes and dropouts, with their reasons, from its log."""
        if msg.name == 'landing_controller' and msg.msg.startswith(EVENT_PREFIXES):
            t = self.now() - (self.node.get_clock().now() - Time.from_msg(msg.stamp)).nanoseconds * 1e-9
            self.series['events'].append(Event(t, msg.msg))

    def _vision(self, msg: PoseStamped) -> None:
        """Recorded at the image's capture time, not its (75-200 ms later) arrival."""
        t = self._at_stamp(msg.header)
        if t is not None:
            p = msg.pose.position
            self.series['vision'].append(Fix(t, p.x, p.y, p.z))

    def _odometry(self, key: str, msg: Odometry) -> None:
        """Position, then yaw, body velocity (x, y) and the position sigma (x), for the report; at the message's
        stamp (as evaluate has it), not its arrival, which a busy machine delays."""
        t = self._at_stamp(msg.header)
        if t is not None:
            self.series[key].append(odometry_row(t, msg))

    def _at_stamp(self, header) -> float | None:
        """A message's stamp on this monitor's time axis (now, less how old the message is); None before this
        monitor has heard the run's clock."""
        now = self.now()
        if self._sim_time and self.t0 is None:
            return None
        return now - (self.node.get_clock().now() - Time.from_msg(header.stamp)).nanoseconds * 1e-9

    def _sent_at(self, info: dict) -> float:
        """When a message was published (its DDS source timestamp, this machine's clock), on this monitor's axis."""
        return self.now() - (time.time_ns() - info['source_timestamp']) * 1e-9 * self.rate

    def wait_for_truth(self, after: float, seconds: float = 3.0) -> None:
        """Spin until the simulator's truth is in up to `after` (so the landing error is where the drone was then,
        not where a late message last put it), at most `seconds`; at once without a simulator."""
        end = time.monotonic() + seconds
        while self.series['truth'] and self.series['truth'][-1].t < after and time.monotonic() < end:
            self.spin(0.05)

    @property
    def phase(self):
        """The controller's phase last heard, or None."""
        return self.series['phase'][-1].phase if self.series['phase'] else None

    def spin(self, seconds: float) -> None:
        """Handle messages for seconds."""
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            rclpy.spin_once(self.node, timeout_sec=max(0.0, end - time.monotonic()))
