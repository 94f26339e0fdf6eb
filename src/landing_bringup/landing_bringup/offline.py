"""A recorded bag run through aruco_pose's and landing_ekf's cores in the bag's order, without DDS and without a
wall clock: each message is handled at its recorded receive time, odometry is taken at landing_ekf's rate on that
clock. The same bag and parameters give the same estimates on every run and under any load. Pure: no rclpy."""
from __future__ import annotations

from collections import deque
from pathlib import Path

import numpy as np
import yaml
from aruco_pose.frames import quaternion_xyzw
from aruco_pose.pad import PadError
from aruco_pose.stream import PARAMETERS as ARUCO_PARAMETERS
from aruco_pose.stream import ImageStream, ParameterError, stamp_ns
from landing_bag.bagfile import TYPESTORE, Bag, decode
from landing_bag.evaluation import IMAGES, add_message, empty_series
from landing_bag.series import Fix, Odometry
from landing_common.parameters import Spec, problems, unknown
from landing_ekf.inputs import FilterInputs, filter_config, parameter_specs

from .carrier import carrier_parameters

CAMERA_INFO = '/ardrone/camera_info'
IMU_LOOKAHEAD = 1.0  # s of the bag an image waits for the IMU to pass its stamp, at most (the IMU may have stopped)
HANDLED = {IMAGES, CAMERA_INFO, '/ardrone/imu', '/ardrone/velocity', '/ardrone/sonar'}


def node_parameters(params_file: str | Path, node: str, specs: list[Spec], **overrides) -> dict:
    """A node's parameters: the defaults of specs, then the file's `node: ros__parameters`, then overrides; a name
    the node does not have, or a value that does not fit it (type, range, choices), is a ParameterError naming it."""
    try:
        data = yaml.safe_load(Path(params_file).read_text()) or {}
    except (OSError, yaml.YAMLError) as exc:
        raise ParameterError(f'parameters file {params_file}: {exc}') from exc
    given = dict((data.get(node) or {}).get('ros__parameters') or {}, **overrides)
    given.pop('use_sim_time', None)
    strangers = unknown(given, specs)
    if strangers:
        raise ParameterError(f'parameter {strangers[0]}: {node} has no such parameter ({params_file})')
    found = problems(specs, given)
    if found:
        raise ParameterError(f'{found[0]} ({params_file})')
    return {**{s.name: s.default for s in specs}, **given}


class Cores:
    """aruco_pose's ImageStream and landing_ekf's FilterInputs wired as the graph wires them: each pose is a fix.

    Every image is analysed, in the bag's order, once the IMU has passed its stamp (or IMU_LOOKAHEAD later), with the
    IMU sample nearest to it, as the live node waits for it (imu_wait): a starved recorder writes IMU samples after
    the images of their time, and an image analysed on arrival would get an older sample, or none (a replay of a
    flight recorded beside a CPU hog lost one of the live fixes so). Nothing is superseded, as the live node's single
    waiting slot would: the bag holds every frame."""

    def __init__(self, params_file: str | Path, pad_file: str):
        aruco = node_parameters(params_file, 'aruco_pose', ARUCO_PARAMETERS, pad_file=pad_file, imu_wait=0.0)
        try:
            ekf = node_parameters(params_file, 'landing_ekf', parameter_specs(), **carrier_parameters(pad_file))
            config = filter_config(ekf)
        except (PadError, ValueError) as exc:
            raise ParameterError(str(exc)) from exc
        self.stream = ImageStream.from_parameters(aruco)
        self.inputs = FilterInputs(config, ekf['pad_frame'], ekf['max_future'], ekf['use_imu_acceleration'])
        self.pad_frame, self.rate = aruco['pad_frame'], ekf['rate']
        self.carrier_topic = '/' + ekf['carrier_odom'].lstrip('/') if ekf['carrier_odom'] else None
        self.attitude_variance, self.attitude_max_age = ekf['attitude_variance'], ekf['attitude_max_age']
        self._waiting: deque[tuple[float, object]] = deque()  # (received, image) until the IMU passes its stamp
        self._imu_stamp = -1

    def finish(self, now: float) -> list[tuple]:
        """The images still waiting for the IMU at the end, analysed with what there is; their poses."""
        return self._release(now, everything=True)
    def handle(self, topic: str, msg, now: float) -> list[tuple]:
        """Feed one message received at now (s); the poses of the images analysed on it: (stamp in s, x, y, z)."""
        analysed = self.stream.expire(now)
        if topic == CAMERA_INFO:
            self.stream.camera_info(msg)
        elif topic == '/ardrone/imu':
            self.inputs.imu(msg, now)
            analysed += self.stream.imu_sample(msg, now)
            if msg.orientation_covariance[0] >= 0.0:
                self._imu_stamp = max(self._imu_stamp, stamp_ns(msg.header))
        elif topic == '/ardrone/velocity':
            self.inputs.velocity(msg, now)
        elif topic == '/ardrone/sonar':
            self.inputs.sonar(msg, now)
        elif topic == self.carrier_topic:
            self.inputs.carrier(msg, now)
        elif topic == IMAGES:
            self._waiting.append((now, msg))
        return self._fixes(analysed, now) + self._release(now)

    def _release(self, now: float, everything: bool = False) -> list[tuple]:
        """Analyse the waiting images, in order, whose stamp the IMU has passed or that waited IMU_LOOKAHEAD."""
        analysed = []
        while self._waiting and (everything or not self.stream.use_imu or now - self._waiting[0][0] >= IMU_LOOKAHEAD
                                 or self._imu_stamp >= stamp_ns(self._waiting[0][1].header)):
            analysed += self.stream.offer(self._waiting.popleft()[1], now)
        return self._fixes(analysed, now)

    def _fixes(self, analysed: list, now: float) -> list[tuple]:
        """The poses of the images analysed now, each fused as a fix: (stamp in s, x, y, z)."""
        fixes = []
        for image, handled in analysed:
            if handled is not None and handled[1].pose is not None:
                pose = handled[1].pose
                self.inputs.vision(_pose_message(image.header.stamp, self.pad_frame, pose), now)
                fixes.append((stamp_ns(image.header) * 1e-9, *(float(v) for v in pose.position)))
        delay = self.stream.take_delay()
        if delay is not None:  # aruco_pose/vision_delay, as the node publishes it
            self.inputs.delay([delay.delay, delay.sigma])
        return fixes


def _pose_message(stamp, frame: str, pose):
    """aruco_pose/pose_with_covariance as the node publishes it."""
    types = TYPESTORE.types
    position = types['geometry_msgs/msg/Point'](*(float(v) for v in pose.position))
    orientation = types['geometry_msgs/msg/Quaternion'](*(float(v) for v in quaternion_xyzw(pose.rotation)))
    covariance = np.asarray(pose.covariance, float).reshape(-1)
    return types['geometry_msgs/msg/PoseWithCovarianceStamped'](
        types['std_msgs/msg/Header'](stamp, frame),
        types['geometry_msgs/msg/PoseWithCovariance'](types['geometry_msgs/msg/Pose'](position, orientation),
                                                      covariance))


def rerun(bag: Bag, params_file: str | Path, pad_file: str, origin: int | None = None,
          start: float = 0.0) -> tuple[dict, dict, dict, tuple[dict, dict]]:
    """One pass over the bag: (series, latency, counters) of the cores over it from start s into it, keyed like the
    evaluation's (times in s from origin, ns, by default the bag's start: the recorded phases, truth and commands,
    the new vision and odometry), and the whole recording's own (series, latency)."""
    cores = Cores(params_file, pad_file)
    origin = bag.start if origin is None else origin
    recorded, recorded_latency = empty_series()
    series, latency = empty_series()
    step, tick, begin = 1.0 / cores.rate, None, bag.start + int(start * 1e9)
    for m in bag.messages():
        add_message(recorded, recorded_latency, m, origin)
        if m.topic not in HANDLED or m.timestamp < begin:
            continue
        now = m.timestamp * 1e-9
        tick = now if tick is None else tick
        while tick + step <= now:
            tick += step
            _odometry(cores, tick, origin, series)
        for fix in cores.handle(m.topic, decode(m), now):
            series['vision'].append(Fix(fix[0] - origin * 1e-9, *fix[1:]))
            latency['vision'].append(now - fix[0])
    for fix in cores.finish(now if tick is not None else 0.0):
        series['vision'].append(Fix(fix[0] - origin * 1e-9, *fix[1:]))
        latency['vision'].append(now - fix[0])
    series.update(phase=recorded['phase'], truth=recorded['truth'], cmd=recorded['cmd'])
    counters = {'aruco_pose': dict(cores.stream.counters), 'landing_ekf': dict(cores.inputs.counters)}
    return series, latency, counters, (recorded, recorded_latency)


def _odometry(cores: Cores, tick: float, origin: int, series: dict) -> None:
    odom = cores.inputs.odometry(tick, cores.attitude_variance, cores.attitude_max_age)
    if odom is None:
        return
    sigma = float(odom.pose_covariance[0, 0]) ** 0.5
    series['odom'].append(Odometry(tick - origin * 1e-9, *(float(v) for v in odom.position), odom.yaw,
                                   float(odom.linear[0]), float(odom.linear[1]), sigma))
