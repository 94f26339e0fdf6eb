"""Gathers preflight's Observations from the driver over ROS, on a node it is given: the battery, state and IMU as they
come; flat trim through ardrone/flat_trim; each camera selected in turn through ardrone/camera (the front one last:
the landing starts with it), its frames counted; the link's counters from two of the driver's /diagnostics, a few
seconds apart."""
from __future__ import annotations

import time

import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from landing_common.quaternions import roll_pitch_yaw
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import BatteryState, CameraInfo, Image, Imu
from std_msgs.msg import String
from std_srvs.srv import SetBool, Trigger

from .preflight import CAMERAS, Observations

LINK_STATUS = 'ardrone_driver: link'
SERVICE_WAIT = 3.0  # s for each of the driver's services
FIRST_FRAME_WAIT = 4.0  # s after a switch for the camera's first frame (the driver drops frames while it settles)


def _tilt(msg: Imu) -> float:
    """The larger of roll and pitch (rad) of an Imu's orientation."""
    q = msg.orientation
    roll, pitch, _ = roll_pitch_yaw(q.x, q.y, q.z, q.w)
    return max(abs(roll), abs(pitch))


class Preflight:
    """The driver's topics and services as preflight reads them, on node."""

    def __init__(self, node: Node, camera_seconds: float = 2.0):
        self.node, self.camera_seconds = node, camera_seconds
        self.o = Observations()
        self.diagnostics: list[tuple[float, dict[str, str]]] = []  # (time.monotonic(), the link's values)
        self.frames = {c: 0 for c in CAMERAS}
        self.last_size: dict[str, tuple[int, int]] = {}
        self.last_info: dict[str, tuple[int, int]] = {}
        node.create_subscription(BatteryState, 'ardrone/battery', self._battery, 10)
        node.create_subscription(String, 'ardrone/state', lambda m: self.o.states.add(m.data), 10)
        node.create_subscription(Imu, 'ardrone/imu', self._imu, qos_profile_sensor_data)
        node.create_subscription(DiagnosticArray, '/diagnostics', self._diagnostics, 10)
        for camera in CAMERAS:
            node.create_subscription(Image, f'ardrone/{camera}/image_raw',
                                     lambda m, c=camera: self._image(c, m), qos_profile_sensor_data)
            node.create_subscription(CameraInfo, f'ardrone/{camera}/camera_info',
                                     lambda m, c=camera: self.last_info.__setitem__(c, (m.width, m.height)),
                                     qos_profile_sensor_data)
        self.camera_client = node.create_client(SetBool, 'ardrone/camera')
        self.trim_client = node.create_client(Trigger, 'ardrone/flat_trim')

    def _battery(self, msg: BatteryState) -> None:
        self.o.battery = float(msg.percentage)

    def _imu(self, msg: Imu) -> None:
        self.o.tilt = max(self.o.tilt or 0.0, _tilt(msg))

    def _image(self, camera: str, msg: Image) -> None:
        self.frames[camera] += 1
        self.last_size[camera] = (msg.width, msg.height)

    def _diagnostics(self, msg: DiagnosticArray) -> None:
        for status in msg.status:
            if status.name == LINK_STATUS:
                self.diagnostics.append((time.monotonic(), {kv.key: kv.value for kv in status.values}))

    def spin(self, seconds: float, until=lambda: False) -> bool:
        """Handle messages for up to seconds, or until until() holds (then True)."""
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            if until():
                return True
            rclpy.spin_once(self.node, timeout_sec=min(0.05, max(0.0, end - time.monotonic())))
        return until()

    def _call(self, client, request, seconds: float = SERVICE_WAIT):
        """A service's response, or None when it did not answer within seconds."""
        if not client.wait_for_service(timeout_sec=seconds):
            return None
        future = client.call_async(request)
        self.spin(seconds, future.done)
        return future.result() if future.done() else None

    def run(self, ready_timeout: float = 10.0) -> Observations:
        """The whole check: about 2 x camera_seconds plus the switches (6-10 s)."""
        o = self.o
        self.spin(ready_timeout, lambda: self.diagnostics and o.battery is not None and o.states)
        first = self.diagnostics[-1] if self.diagnostics else None
        trim = self._call(self.trim_client, Trigger.Request())
        o.flat_trim = None if trim is None else trim.message
        o.flat_trim_sent = trim is not None and trim.success
        for camera in ('bottom', 'front'):
            self._watch(camera)
        count = len(self.diagnostics)
        self.spin(2.5, lambda: len(self.diagnostics) > count)  # the link's counters after the window
        if first is not None and len(self.diagnostics) > count:
            (t0, a), (t1, b) = first, self.diagnostics[-1]
            o.navdata_packets = int(b['navdata_packets']) - int(a['navdata_packets'])
            o.navdata_missing = int(b['navdata_missing']) - int(a['navdata_missing'])
            o.navdata_seconds = t1 - t0
            o.navdata_expected_hz = float(b['navdata_expected_hz'])
            o.round_trips = [float(v) / 1000 for v in b['config_round_trip_ms'].split()]
        return o

    def _watch(self, camera: str) -> None:
        """Select camera, wait for its first frame, then count its frames for camera_seconds."""
        answer = self._call(self.camera_client, SetBool.Request(data=camera == 'bottom'))
        if answer is None or not answer.success:
            return
        before = self.frames[camera]
        if not self.spin(FIRST_FRAME_WAIT, lambda: self.frames[camera] > before):
            return
        start, counted = time.monotonic(), self.frames[camera]
        self.spin(self.camera_seconds)
        seen = self.o.cameras[camera]
        seen.frames, seen.seconds = self.frames[camera] - counted, time.monotonic() - start
        seen.size, seen.calibration = self.last_size.get(camera), self.last_info.get(camera)
