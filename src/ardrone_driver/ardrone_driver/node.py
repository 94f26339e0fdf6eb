"""ROS 2 node of the AR.Drone 2.0 driver: maps DroneLink's navdata and video onto ardrone_autonomy's topics, and
cmd_vel, takeoff, land, reset and the camera and flat-trim services onto the Controller. The sockets live in
DroneLink's threads; the executor only handles messages, a 5 Hz state timer and the link's /diagnostics at 1 Hz
(navdata packets received and missing, each CONFIG's round trip: what `preflight` measures the link by).

One commander (`commander_only`, which `land` sets): cmd_vel, takeoff and reset are then taken only from publishers
that offer COMMANDER_QOS (the landing controller's), whose liveliness is asserted by each command; any other
publisher (`ros2 topic pub`, a teleop, another graph's controller on the domain) never matches, and is counted and
named in the log. ardrone/land stays open to anyone: landing is always safe. This keeps strays out, not an attacker:
DDS without security lets anyone on the domain choose the same QoS (README, "Who can fly the drone")."""
from __future__ import annotations

import math
import os
import time

from ament_index_python.packages import get_package_share_directory
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Twist, TwistStamped
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.exceptions import ParameterException
from rclpy.node import Node
from rclpy.qos import LivelinessPolicy, qos_profile_sensor_data
from rclpy.time import Time
from sensor_msgs.msg import BatteryState, CameraInfo, Image, Imu, Range
from std_msgs.msg import Empty, String
from std_srvs.srv import SetBool, Trigger

from landing_common.node_parameters import NodeParameters
from landing_common.node_process import run_node
from landing_common.qos import COMMANDER_QOS

from . import conversions
from .at_commands import session_ids
from .camera_switch import CameraSwitch
from .control import Controller
from .conversions import HOVER, pcmd_from_twist
from .drone import Drone
from .link import DroneLink
from .messages import Variances, camera_info_for_image, camera_info_from_yaml, sensor_messages
from .parameters import initial_configs, parameter_specs
from .navdata import Navdata
from .video import CaptureClock, DecodedFrame



class ParameterError(ValueError):
    """A parameter the driver cannot start with; the message names it."""


class ArdroneDriver(Node):
    """The driver node; see the module docstring."""

    def __init__(self, **kwargs):
        super().__init__('ardrone_driver', **kwargs)
        self.p = p = self._declare_parameters()
        self._sim_time = self.get_parameter('use_sim_time').value
        share = get_package_share_directory('ardrone_driver')
        self.calibrations = {
            'front': p['front_calibration'] or os.path.join(share, 'camera', 'ardrone_front.yaml'),
            'bottom': p['bottom_calibration'] or os.path.join(share, 'camera', 'ardrone_bottom.yaml'),
        }
        scales = {'front': 2.0 if p['video_codec'] == '720p' else 1.0, 'bottom': 1.0}
        self.infos = {name: camera_info_from_yaml(path, p[f'{name}_camera_frame'], scales[name])
                      for name, path in self.calibrations.items()}
        self._sized_infos: dict[tuple[str, int, int], CameraInfo] = {}
        self.capture_clock = CaptureClock(p['video_min_latency'])
        self.variances = Variances(p['orientation_variance'], p['angular_velocity_variance'],
                                   p['linear_acceleration_variance'])
        ids = session_ids()
        controller = Controller(ids, p['command_timeout'], p['navdata_timeout'],
                                initial_configs=initial_configs(p, ids))
        self.drone = Drone(controller, CameraSwitch('front', p['switch_settle']))
        self.pub = {
            'imu': self.create_publisher(Imu, 'ardrone/imu', qos_profile_sensor_data),
            'velocity': self.create_publisher(TwistStamped, 'ardrone/velocity', qos_profile_sensor_data),
            'sonar': self.create_publisher(Range, 'ardrone/sonar', qos_profile_sensor_data),
            'battery': self.create_publisher(BatteryState, 'ardrone/battery', 10),
            'state': self.create_publisher(String, 'ardrone/state', 10),
            'image': self.create_publisher(Image, 'ardrone/image_raw', qos_profile_sensor_data),
            'info': self.create_publisher(CameraInfo, 'ardrone/camera_info', qos_profile_sensor_data),
        }
        for name in ('front', 'bottom'):
            self.pub[name + '_image'] = self.create_publisher(Image, f'ardrone/{name}/image_raw',
                                                              qos_profile_sensor_data)
            self.pub[name + '_info'] = self.create_publisher(CameraInfo, f'ardrone/{name}/camera_info',
                                                             qos_profile_sensor_data)
        self.counters = {'navdata': 0, 'navdata_thinned': 0, 'frames': 0, 'frames_dropped_switching': 0,
                         'bad_cmd_vel': 0, 'foreign_commanders': 0, 'before_clock': 0}
        self._command('cmd_vel', Twist, self.on_cmd_vel, liveliness=self._commander_liveliness)
        self._command('ardrone/takeoff', Empty, lambda _: self._do(self.drone.takeoff, 'takeoff'))
        self._command('ardrone/reset', Empty, self.on_reset)
        self.create_subscription(Empty, 'ardrone/land', lambda _: self._do(self.drone.land, 'land'), 10)
        self.create_service(SetBool, 'ardrone/camera', self.on_camera)
        self.create_service(Trigger, 'ardrone/flat_trim', self.on_flat_trim)
        self._state = ''
        self._last_battery = 0.0
        self._last_sensors = -math.inf
        self._warned_bad_cmd = 0.0
        self._link_told = (0, None)  # (gaps, back_at) of the link as last logged
        self._video_back_after: float | None = None  # the link came back at this time: the next frame is told
        self.link = DroneLink(self.drone.controller, p['drone_ip'], p['at_port'], p['navdata_port'], p['video_port'],
                              p['navdata_local_port'], on_navdata=self.on_navdata, on_frame=self.on_frame,
                              on_error=lambda text: self.get_logger().warning(text), video=p['video'],
                              lock=self.drone.lock)
        self.create_timer(0.2, self.publish_state)
        self.diagnostics_pub = self.create_publisher(DiagnosticArray, '/diagnostics', 10)
        self.create_timer(1.0, self.publish_diagnostics)
        self.link.start()
        self.get_logger().info(f"talking to the AR.Drone at {p['drone_ip']} (AT {p['at_port']}, navdata "
                               f"{p['navdata_port']} -> local {self.link.navdata_local_port}, video {p['video_port']})")

    # Parameters ---------------------------------------------------------------------------------------------------

    def _declare_parameters(self) -> dict:
        """Every parameter declared, read-only: the link and the drone's configuration are made from them."""
        values = NodeParameters(self, parameter_specs()).values
        for name in ('front_calibration', 'bottom_calibration'):
            if values[name] and not os.path.isfile(values[name]):
                raise ParameterError(f'parameter {name}: no file {values[name]!r}')
        return values

    # Commands in --------------------------------------------------------------------------------------------------

    def _do(self, action, name: str) -> None:
        action()
        self.get_logger().info(f'{name} requested')

    def on_cmd_vel(self, msg: Twist) -> None:
        """cmd_vel -> the PCMD to send; a bad message is counted and hovers."""
        try:
            pcmd = pcmd_from_twist(msg.linear.x, msg.linear.y, msg.linear.z, msg.angular.x, msg.angular.y,
                                   msg.angular.z)
        except ValueError as exc:
            self.counters['bad_cmd_vel'] += 1
            pcmd = HOVER
            if time.monotonic() - self._warned_bad_cmd > 1.0:
                self._warned_bad_cmd = time.monotonic()
                self.get_logger().warning(f'{exc}: ignored, hovering ({self.counters["bad_cmd_vel"]} so far)')
        self.drone.command(pcmd, time.monotonic())

    def _command(self, topic: str, kind, callback, liveliness=None) -> None:
        """A command topic's subscription: from the commander only (COMMANDER_QOS) if commander_only."""
        events = SubscriptionEventCallbacks(
            incompatible_qos=lambda event: self._foreign(topic, event.total_count), liveliness=liveliness)
        self.create_subscription(kind, topic, callback, COMMANDER_QOS if self.p['commander_only'] else 10,
                                 event_callbacks=events)

    def _foreign(self, topic: str, count: int) -> None:
        """A publisher on a command topic that is not the commander: it never matches, so nothing of it is obeyed."""
        self.counters['foreign_commanders'] += 1
        strangers = [f"{info.node_namespace.rstrip('/')}/{info.node_name}"
                     for info in self.get_publishers_info_by_topic(topic)
                     if info.qos_profile.liveliness != LivelinessPolicy.MANUAL_BY_TOPIC]
        named = ', '.join(strangers) or 'not named in the graph yet'
        self.get_logger().warning(f'{topic}: ignoring a publisher that is not the commander ({named}; {count} on '
                                  'this topic so far)')

    def _commander_liveliness(self, event) -> None:
        if self.p['commander_only']:
            self.get_logger().info(f'commanders alive on cmd_vel: {event.alive_count}'
                                   + (' (more than one: each is obeyed)' if event.alive_count > 1 else ''))

    def on_reset(self, _msg) -> None:
        """landing_ekf/reset: start the filter over."""
        self.drone.emergency(time.monotonic())
        self.get_logger().warning('emergency toggle requested (ardrone/reset)')

    def on_camera(self, request, response):
        """ardrone/camera (true: bottom): switch the video stream."""
        camera = 'bottom' if request.data else 'front'
        self.drone.switch_camera(camera)
        response.success, response.message = True, f'switching the stream to the {camera} camera'
        return response

    def _camera_of(self, frame: DecodedFrame, received: float) -> str | None:
        """The camera frame shows, or None while a switch is in progress (CameraSwitch says why)."""
        camera, changed = self.drone.camera_of(frame.stream_id, received, time.monotonic())
        if changed:
            self.capture_clock.reset()
        return camera

    def on_flat_trim(self, _request, response):
        """ardrone/flat_trim: flat trim, refused in flight."""
        response.success = self.drone.flat_trim()
        response.message = 'flat trim sent' if response.success else 'refused: flat trim only on the ground'
        return response

    # Data out (called from DroneLink's threads) -------------------------------------------------------------------

    def on_navdata(self, packet: Navdata, _received: float) -> None:
        """A navdata packet from the link's thread: published as IMU, velocity, sonar, battery and state."""
        try:
            self._publish_navdata(packet)
        except Exception as exc:  # noqa: BLE001 - one bad packet must not stop the navdata thread
            self.get_logger().error(f'navdata not published: {type(exc).__name__}: {exc}')

    def _publish_navdata(self, packet: Navdata) -> None:
        ros_now = self.get_clock().now()
        if self._before_clock(ros_now):
            return
        self.counters['navdata'] += 1
        stamp = ros_now.to_msg()
        # Thinned on the simulated clock when the run has one (at half real time, 50 Hz of wall time would be 100
        # of the run's), else on the monotonic clock (the system clock may be stepped).
        now = ros_now.nanoseconds * 1e-9 if self._sim_time else time.monotonic()
        # Every packet updates the state; the sensors go out at navdata_rate: 200 Hz on four topics, each taken by
        # three nodes, is a core's worth of Python on a laptop that also decodes and detects 720p.
        if self.p['navdata_rate'] <= 0.0 or now - self._last_sensors >= 0.98 / self.p['navdata_rate']:
            self._last_sensors = now
            self._publish_sensors(packet, stamp)
        else:
            self.counters['navdata_thinned'] += 1
        percent, volts = conversions.battery(packet)
        if percent is not None and now - self._last_battery > 0.2:  # bootstrap packets carry no battery
            self._last_battery = now
            b = BatteryState(present=True, power_supply_technology=BatteryState.POWER_SUPPLY_TECHNOLOGY_LIPO,
                             percentage=percent,
                             voltage=float('nan') if volts is None else volts)
            b.header.stamp, b.header.frame_id = stamp, self.p['base_frame']
            self.pub['battery'].publish(b)
        self._set_state(conversions.state_name(packet))

    def _publish_sensors(self, packet: Navdata, stamp) -> None:
        """ardrone/imu, ardrone/velocity and ardrone/sonar from one packet, those it has."""
        for name, msg in zip(('imu', 'velocity', 'sonar'),
                             sensor_messages(packet, stamp, self.p['base_frame'], self.variances)):
            if msg is not None:
                self.pub[name].publish(msg)

    def on_frame(self, frame: DecodedFrame, received: float) -> None:
        """A decoded video frame from the link's thread: published with its camera's camera_info."""
        try:
            self._publish_frame(frame, received)
        except Exception as exc:  # noqa: BLE001 - one bad frame must not stop the video thread
            self.get_logger().error(f'frame not published: {type(exc).__name__}: {exc}')

    def _publish_frame(self, frame: DecodedFrame, received: float) -> None:
        camera = self._camera_of(frame, received)
        if camera is None:
            self.counters['frames_dropped_switching'] += 1
            return
        ros_now = self.get_clock().now()
        if self._before_clock(ros_now):
            return
        self.counters['frames'] += 1
        if self._video_back_after is not None:
            self.get_logger().info(f'video back {received - self._video_back_after:.1f} s after navdata')
            self._video_back_after = None
        now_ns = ros_now.nanoseconds
        received_ns = now_ns - int((time.monotonic() - received) * 1e9)
        stamp = Time(nanoseconds=self.capture_clock.capture_ns(frame.timestamp_ms, received_ns)).to_msg()
        h, w = frame.image.shape[:2]
        info = self._info_for(camera, w, h)
        msg = Image(height=h, width=w, encoding='rgb8', is_bigendian=0, step=w * 3, data=frame.image.tobytes())
        msg.header.stamp, msg.header.frame_id = stamp, info.header.frame_id
        info.header.stamp = stamp
        for image_topic, info_topic in (('image', 'info'), (camera + '_image', camera + '_info')):
            self.pub[image_topic].publish(msg)
            self.pub[info_topic].publish(info)

    def _before_clock(self, now) -> bool:
        """On simulated time, before the first /clock (time 0): nothing to stamp with yet; counted, not published
        (a frame stamped then would also teach the capture clock an offset 1.8e9 s off)."""
        if self._sim_time and now.nanoseconds == 0:
            self.counters['before_clock'] += 1
            return True
        return False

    def _info_for(self, camera: str, width: int, height: int) -> CameraInfo:
        """The camera_info of an image of this size (the first frames after start come at 360p before the 720p
        configuration lands); one of another aspect ratio keeps the configured camera_info, with an error once."""
        key = (camera, width, height)
        if key not in self._sized_infos:
            info = self.infos[camera]
            try:
                sized = camera_info_for_image(self.calibrations[camera], info.header.frame_id, width, height)
            except ValueError as exc:
                self.get_logger().error(f'{exc}; publishing the configured camera_info')
                sized = info
            self._sized_infos[key] = info if (sized.width, sized.height) == (info.width, info.height) else sized
        return self._sized_infos[key]

    def publish_state(self) -> None:
        """ardrone/state at 5 Hz (disconnected when navdata stopped); a lost link and its return are logged."""
        link = self.drone.link_status()
        if not link.connected:
            self._set_state('disconnected')
        self._tell_link(link)
        self.pub['state'].publish(String(data=self._state))

    def _tell_link(self, link) -> None:
        """One line when navdata stops (the drone hovers by itself 2 s after its last command) and one when it is
        back, with how long it was away; the first frame after it says how long the video took."""
        gaps, back_at = self._link_told
        if link.gaps > gaps:
            self.get_logger().warning(f"link lost: no navdata for {self.p['navdata_timeout']:.1f} s; commanding "
                                      'hover, waking navdata every second')
        if link.back_at is not None and link.back_at != back_at and link.connected:
            self.get_logger().warning(f'link back after {link.last_gap:.1f} s without navdata '
                                      f'({link.gaps} gaps so far); hover until a new command')
            self._video_back_after = link.back_at
        self._link_told = (link.gaps, link.back_at)

    def publish_diagnostics(self) -> None:
        """/diagnostics: the link's counters since the driver started (navdata packets received and missing from
        their sequence numbers, at which rate they should come) and the last CONFIG round trips, in ms."""
        measured, round_trips, failed = self.drone.config_report()
        stats = self.link.stats
        values = {'navdata_packets': stats['navdata'], 'navdata_missing': stats['navdata_missing'],
                  'navdata_expected_hz': 200 if self.p['navdata_full'] else 15,
                  'config_round_trips': measured, 'configs_failed': failed,
                  'config_round_trip_ms': ' '.join(f'{1000 * t:.1f}' for t in round_trips),
                  'video_frames': self.counters['frames']}
        connected = self.drone.connected
        status = DiagnosticStatus(level=DiagnosticStatus.OK if connected else DiagnosticStatus.ERROR,
                                  name='ardrone_driver: link', message='connected' if connected else 'no navdata',
                                  hardware_id=self.p['drone_ip'],
                                  values=[KeyValue(key=k, value=str(v)) for k, v in values.items()])
        array = DiagnosticArray(status=[status])
        array.header.stamp = self.get_clock().now().to_msg()
        self.diagnostics_pub.publish(array)

    def _set_state(self, state: str) -> None:
        if state != self._state:
            self.get_logger().info(f'state: {self._state or "(start)"} -> {state}')
            self._state = state

    def destroy_node(self):
        """Stop the link before the node goes."""
        self.link.stop()
        return super().destroy_node()


def main(args=None, stop=None) -> int:
    """Run the node until Ctrl-C or SIGTERM (stop, when the entry point took them before the imports)."""
    return run_node('ardrone_driver', ArdroneDriver, (ParameterError, ParameterException, OSError), args, stop)
