"""What aruco_pose does with its input messages, without ROS: calibrations per camera frame, IMU orientations kept
for the images to come, and each image turned into a pose. The node feeds it live messages; the offline evaluation
feeds it a bag's, in the bag's order. Messages are taken by their standard field names (rclpy's or rosbags')."""
from __future__ import annotations

from collections import Counter, deque
from dataclasses import dataclass
from typing import Callable

import numpy as np

from landing_common.parameters import Spec, param, problems, specs_of

from .camera import CameraModel
from .delay import DelayEstimate, TiltDelay
from .detector import REFINEMENTS
from .estimator import FrameResult, PadPoseEstimator
from .frames import BOTTOM_CAMERA_MOUNT, FRONT_CAMERA_MOUNT, transform
from .image import ImageError, to_gray
from .pad import PadError, load_pad
from .pose import SolverConfig


class ParameterError(ValueError):
    """A parameter aruco_pose cannot start with; the message names it."""


@dataclass
class PoseConfig:
    """aruco_pose's parameters, the one source of each default, unit, range and meaning; the ones that apply to the
    next image are live (`ros2 param set`), the pad, frames and mountings read-only."""

    pad_file: str = param('', 'landing pad YAML (dictionary and markers); the node defaults to the installed paper '
                          'pad')
    corner_refinement: str = param('edges', 'how marker corners are refined', choices=tuple(REFINEMENTS), live=True)
    tracking: bool = param(True, 'search a window around the last detection first', live=True)
    track_margin: float = param(0.6, "tracking window margin, as a fraction of the markers' extent", low=0.05,
                                high=5.0, live=True)
    corner_sigma_px: float = param(0.3, 'corner noise floor of the covariance', unit='px', low=0.01, high=20.0,
                                   live=True)
    use_imu: bool = param(True, "use roll and pitch from ardrone/imu to fix the marker's tilt", live=True)
    imu_tilt_sigma_deg: float = param(0.5, 'how much to trust the IMU: its attitude prior\'s standard deviation',
                                      unit='deg', low=0.01, high=30.0, live=True)
    imu_max_age: float = param(0.1, 'largest gap between an image and the IMU sample used for it', unit='s',
                               low=0.001, high=5.0, live=True)
    imu_wait: float = param(0.2, 'longest an image waits for IMU samples up to its stamp (a busy node takes them '
                            'late; without the tilt prior a far marker\'s pose can come out mirrored)', unit='s',
                            low=0.0, high=2.0, live=True)
    pad_frame: str = param('landing_pad', 'frame of the published pose')
    base_frame: str = param('base_link', "the drone's body frame, parent of the camera mountings on /tf_static")
    front_camera_frame: str = param('ardrone_front_optical', 'frame_id of front camera images')
    bottom_camera_frame: str = param('ardrone_bottom_optical', 'frame_id of bottom camera images')
    front_camera_xyz: list = param(list(FRONT_CAMERA_MOUNT[0]), 'front optical frame in base_link', unit='m')
    front_camera_rpy: list = param(list(FRONT_CAMERA_MOUNT[1]), 'front optical frame in base_link', unit='rad')
    bottom_camera_xyz: list = param(list(BOTTOM_CAMERA_MOUNT[0]), 'bottom optical frame in base_link', unit='m')
    bottom_camera_rpy: list = param(list(BOTTOM_CAMERA_MOUNT[1]), 'bottom optical frame in base_link', unit='rad')


PARAMETERS = specs_of(PoseConfig)


def parameter_specs() -> list[Spec]:
    """aruco_pose's parameters, in declaration order."""
    return PARAMETERS


def _estimator(pad, p: dict) -> PadPoseEstimator:
    solver = SolverConfig(p['corner_sigma_px'], np.radians(p['imu_tilt_sigma_deg']))
    return PadPoseEstimator(pad, p['corner_refinement'], p['tracking'], solver, track_margin=p['track_margin'])


def stamp_ns(header) -> int:
    """A std_msgs/Header's stamp in nanoseconds."""
    return int(header.stamp.sec) * 1_000_000_000 + int(header.stamp.nanosec)


class ImageStream:
    """Messages in, poses out; what it drops is counted in `counters` and told once per kind to `warn(key, text)`."""

    def __init__(self, estimator: PadPoseEstimator, mounts: dict[str, np.ndarray], use_imu: bool = True,
                 imu_max_age: float = 0.1, warn: Callable[[str, str], None] = lambda key, text: None,
                 imu_wait: float = 0.2):
        self.estimator = estimator
        self.mounts = mounts
        self.use_imu, self.imu_max_age, self.imu_wait, self.warn = use_imu, imu_max_age, imu_wait, warn
        self.cameras: dict[str, CameraModel] = {}
        self.imu: deque[tuple[int, tuple]] = deque(maxlen=400)
        self.counters = Counter(images=0, dropped=0, rescaled=0, no_camera_info=0, detected=0, poses=0,
                                held=0, superseded=0)
        self._active_frame: str | None = None
        self._held: tuple | None = None     # (image, when it (or the image it replaced) began waiting, s)
        self._imu_heard: float | None = None
        self.delay = TiltDelay()  # how late images are stamped: their IMU sample is taken that much before the stamp
        self._delay_update: DelayEstimate | None = None

    @classmethod
    def from_parameters(cls, p: dict, warn: Callable[[str, str], None] = lambda key, text: None) -> ImageStream:
        """The stream aruco_pose's parameters (by their node names) describe; ParameterError names a bad one."""
        try:
            pad = load_pad(p['pad_file'])
        except PadError as exc:
            raise ParameterError(f'parameter pad_file: {exc}') from exc
        for problem in problems(PARAMETERS, p):
            raise ParameterError(problem)
        for name in ('front_camera_xyz', 'front_camera_rpy', 'bottom_camera_xyz', 'bottom_camera_rpy'):
            if len(p[name]) != 3 or not np.all(np.isfinite(p[name])):
                raise ParameterError(f'parameter {name}: expected 3 finite numbers, got {list(p[name])}')
        mounts = {p['front_camera_frame']: transform(p['front_camera_xyz'], p['front_camera_rpy']),
                  p['bottom_camera_frame']: transform(p['bottom_camera_xyz'], p['bottom_camera_rpy'])}
        return cls(_estimator(pad, p), mounts, p['use_imu'], p['imu_max_age'], warn, p['imu_wait'])

    def reconfigure(self, p: dict) -> None:
        """The live parameters changed (refinement, tracking, noise, IMU use): the next image is analysed with them;
        the pad, frames and mountings stay (they are read-only)."""
        for problem in problems(PARAMETERS, p):
            raise ParameterError(problem)
        self.estimator = _estimator(self.estimator.pad, p)
        self.use_imu, self.imu_max_age, self.imu_wait = p['use_imu'], p['imu_max_age'], p['imu_wait']

    def camera_info(self, msg) -> None:
        """Keep the camera model of a camera_info message; a bad one is counted."""
        try:
            self.cameras[msg.header.frame_id] = CameraModel.from_fields(
                msg.header.frame_id, msg.width, msg.height, msg.k, msg.d)
        except ValueError as exc:
            self.warn('camera_info:' + msg.header.frame_id, f'camera_info rejected: {exc}')

    def imu_sample(self, msg, now: float) -> list:
        """An IMU sample received at now (s); the held image it completes, analysed, as offer() gives it."""
        if msg.orientation_covariance[0] < 0.0:
            return []  # REP-145: no orientation estimate
        q = msg.orientation
        self.imu.append((stamp_ns(msg.header), (q.x, q.y, q.z, q.w)))
        self.delay.add_imu(stamp_ns(msg.header) * 1e-9, (q.x, q.y, q.z, q.w))
        self._imu_heard = now
        if self._held is not None and self.imu[-1][0] >= stamp_ns(self._held[0].header):
            return self._release()
        return []

    def offer(self, msg, now: float) -> list:
        """An image received at now (s): [(image, (mono8, result) or None)] for the images analysed now. It waits
        while the IMU is heard but has not reached its stamp yet: a busy node takes its IMU queue late, and
        without the tilt prior a far marker's pose can come out mirrored. When a newer image comes, the waiting
        one is analysed if an IMU sample within imu_max_age of it has come meanwhile, else it is dropped (counted
        as superseded) and the newer one waits on in its place: never longer than imu_wait after the first of
        them (a replay at 4x, whose IMU stayed a few frames behind, once had each image replace the last and
        nearly none analysed)."""
        released = self.expire(now)
        since = now
        if self._held is not None:
            if self._imu_at(stamp_ns(self._held[0].header)) is not None:
                released += self._release()
            else:
                self.counters['superseded'] += 1
                since, self._held = self._held[1], None
        waiting = self.use_imu and self._imu_heard is not None and now - self._imu_heard <= self.imu_wait and (
            not self.imu or self.imu[-1][0] < stamp_ns(msg.header))
        if waiting and self.imu_wait > 0:
            self.counters['held'] += 1
            self._held = (msg, since)
            released += self.expire(now)
            return released
        return released + [(msg, self._analyse(msg))]

    def take_delay(self) -> DelayEstimate | None:
        """The delay measured since the last call (delay.py), once; None if no window has completed since."""
        update, self._delay_update = self._delay_update, None
        return update

    def expire(self, now: float) -> list:
        """The held image, analysed with what IMU there is, once it has waited imu_wait; else nothing."""
        if self._held is not None and now - self._held[1] >= self.imu_wait:
            return self._release()
        return []

    def _release(self) -> list:
        msg, self._held = self._held[0], None
        return [(msg, self._analyse(msg))]

    def _analyse(self, msg) -> tuple[np.ndarray, FrameResult] | None:
        """image(), with any failure dropping this image (counted, told), never the caller."""
        try:
            return self.image(msg)
        except Exception as exc:  # noqa: BLE001 - one bad frame is dropped, not the node
            return self._drop('error:' + type(exc).__name__, f'image dropped: {type(exc).__name__}: {exc}')

    def image(self, msg) -> tuple[np.ndarray, FrameResult] | None:
        """The image in mono8 and what the estimator made of it, or None (counted, told) if it cannot be used."""
        self.counters['images'] += 1
        frame = msg.header.frame_id
        camera = self.cameras.get(frame)
        if frame not in self.mounts:
            return self._drop('frame:' + frame, f'image frame_id {frame!r} is neither camera frame; dropped')
        if camera is None:
            self.counters['no_camera_info'] += 1
            self.warn('info:' + frame, f'no camera_info for {frame!r} yet; waiting')
            return None
        try:
            gray = to_gray(msg.encoding, msg.width, msg.height, msg.step, msg.data)
        except ImageError as exc:
            key = 'encoding:' + msg.encoding if 'encoding' in str(exc) else 'image:' + str(exc)
            return self._drop(key, f'image dropped ({self.counters["dropped"] + 1} so far): {exc}')
        if (camera.width, camera.height) != gray.shape[::-1]:
            try:
                sized = camera.for_image(gray.shape[1], gray.shape[0])
            except ValueError as exc:
                return self._drop(f'size:{frame}:{gray.shape}', f'image dropped: {exc}')
            self.counters['rescaled'] += 1
            self.warn(f'scaled:{frame}:{gray.shape}', f'image {gray.shape[1]}x{gray.shape[0]} with camera_info '
                                                      f'{camera.width}x{camera.height}: calibration scaled by '
                                                      f'{sized.width / camera.width:g}')
            camera = sized
        if frame != self._active_frame:
            self.estimator.reset()
            self.delay.break_window()  # the link's latency stays; the new camera's views start a window
            self._active_frame = frame
        result = self.estimator.process(gray, camera, self.mounts[frame], self._imu_at(stamp_ns(msg.header)))
        if len(result.detection):
            self.counters['detected'] += 1
        if result.pose is not None:
            self.counters['poses'] += 1
            measured = self.delay.add_view(stamp_ns(msg.header) * 1e-9, *result.tilt) if self.use_imu else None
            if measured is not None:
                self.counters['delay_windows'] += 1
                self.counters['delay_ms'] = round(measured.delay * 1000)
                self._delay_update = measured
        return gray, result

    def _drop(self, key: str, text: str) -> None:
        self.counters['dropped'] += 1
        self.warn(key, text)
        return None

    def _imu_at(self, stamp: int):
        if not self.use_imu or not self.imu:
            return None
        stamp -= int(self.delay.measured() * 1e9)  # captured then
        t, q = min(self.imu, key=lambda item: abs(item[0] - stamp))
        return q if abs(t - stamp) <= self.imu_max_age * 1e9 else None
