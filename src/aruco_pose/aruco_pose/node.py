"""ROS 2 node: ardrone/image_raw + camera_info (+ imu) -> aruco_pose/pose, pose_with_covariance, debug_image."""
from __future__ import annotations

import os
from collections import deque

import cv2
import numpy as np
import rclpy
from ament_index_python.packages import get_package_share_directory
from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor
from rclpy.exceptions import ParameterException
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
from rclpy.time import Time
from sensor_msgs.msg import CameraInfo, Image, Imu

from .camera import CameraModel
from .detector import REFINEMENTS
from .estimator import PadPoseEstimator
from .frames import BOTTOM_CAMERA_MOUNT, FRONT_CAMERA_MOUNT, quaternion_xyzw, transform
from .image import ImageError, to_gray
from .pad import PadError, load_pad
from .pose import SolverConfig


class ParameterError(ValueError):
    """A parameter the node cannot start with; the message names it."""


class ArucoPoseNode(Node):
    """Thin ROS wrapper around PadPoseEstimator: maps messages and parameters, counts what it drops."""

    def __init__(self, **kwargs):
        super().__init__('aruco_pose', **kwargs)
        p = self._declare_parameters()
        try:
            pad = load_pad(p['pad_file'])
        except PadError as exc:
            raise ParameterError(f'parameter pad_file: {exc}') from exc
        if p['corner_refinement'] not in REFINEMENTS:
            raise ParameterError(f"parameter corner_refinement: {p['corner_refinement']!r} is not one of "
                                 f"{', '.join(REFINEMENTS)}")
        solver = SolverConfig(p['corner_sigma_px'], np.radians(p['imu_tilt_sigma_deg']))
        self.estimator = PadPoseEstimator(pad, p['corner_refinement'], p['tracking'], solver,
                                          track_margin=p['track_margin'])
        self.pad_frame = p['pad_frame']
        self.use_imu = p['use_imu']
        self.imu_max_age = p['imu_max_age']
        self.mounts = {
            p['front_camera_frame']: transform(p['front_camera_xyz'], p['front_camera_rpy']),
            p['bottom_camera_frame']: transform(p['bottom_camera_xyz'], p['bottom_camera_rpy']),
        }
        self.cameras: dict[str, CameraModel] = {}
        self.imu: deque[tuple[int, tuple]] = deque(maxlen=400)
        self.counters = {'images': 0, 'dropped': 0, 'rescaled': 0, 'no_camera_info': 0, 'detected': 0, 'poses': 0}
        self._warned: set[str] = set()
        self._active_frame = None
        self.pose_pub = self.create_publisher(PoseStamped, 'aruco_pose/pose', 10)
        self.cov_pub = self.create_publisher(PoseWithCovarianceStamped, 'aruco_pose/pose_with_covariance', 10)
        self.debug_pub = self.create_publisher(Image, 'aruco_pose/debug_image', 1)
        self.create_subscription(CameraInfo, 'ardrone/camera_info', self.on_camera_info, qos_profile_sensor_data)
        # Only the newest image: on a busy machine a queue of them would hand the filter fixes ever further behind.
        latest = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)
        self.create_subscription(Image, 'ardrone/image_raw', self.on_image, latest)
        # A second of IMU samples deep (at the driver's 50 Hz): they wait while an image is being analysed instead
        # of being lost.
        imu = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=50, reliability=ReliabilityPolicy.BEST_EFFORT)
        self.create_subscription(Imu, 'ardrone/imu', self.on_imu, imu)
        self.create_timer(5.0, lambda: self.get_logger().info(
            f'counters: {self.counters}, edge fits replaced by cornerSubPix: {self.estimator.detector.edge_fallbacks}'))
        self.get_logger().info(f'pad {p["pad_file"]}: {pad.dictionary}, markers {[m.id for m in pad.markers]}')

    def _declare_parameters(self) -> dict:
        default_pad = os.path.join(get_package_share_directory('aruco_pose'), 'pads', 'paper_130mm.yaml')
        specs = {
            'pad_file': (default_pad, 'landing pad YAML (dictionary and markers)', None),
            'corner_refinement': ('edges', 'edges, none, subpix, contour or apriltag', None),
            'tracking': (True, 'search a window around the last detection first', None),
            'track_margin': (0.6, 'tracking window margin, as a fraction of the markers\' extent', (0.05, 5.0)),
            'corner_sigma_px': (0.3, 'corner noise floor for the covariance, px', (0.01, 20.0)),
            'use_imu': (True, 'use roll and pitch from ardrone/imu to fix the marker\'s tilt', None),
            'imu_tilt_sigma_deg': (0.5, 'attitude prior standard deviation, deg', (0.01, 30.0)),
            'imu_max_age': (0.1, 'largest gap between image and IMU stamps to use the IMU, s', (0.001, 5.0)),
            'pad_frame': ('landing_pad', 'frame of the published pose', None),
            'front_camera_frame': ('ardrone_front_optical', 'frame_id of front camera images', None),
            'bottom_camera_frame': ('ardrone_bottom_optical', 'frame_id of bottom camera images', None),
            'front_camera_xyz': (list(FRONT_CAMERA_MOUNT[0]), 'front optical frame in base_link, m', None),
            'front_camera_rpy': (list(FRONT_CAMERA_MOUNT[1]), 'front optical frame in base_link, rad', None),
            'bottom_camera_xyz': (list(BOTTOM_CAMERA_MOUNT[0]), 'bottom optical frame in base_link, m', None),
            'bottom_camera_rpy': (list(BOTTOM_CAMERA_MOUNT[1]), 'bottom optical frame in base_link, rad', None),
        }
        values = {}
        for name, (default, text, bounds) in specs.items():
            descriptor = ParameterDescriptor(description=text)
            if bounds is not None:
                descriptor.floating_point_range = [FloatingPointRange(from_value=bounds[0], to_value=bounds[1])]
            values[name] = self.declare_parameter(name, default, descriptor).value
        for name in ('front_camera_xyz', 'front_camera_rpy', 'bottom_camera_xyz', 'bottom_camera_rpy'):
            if len(values[name]) != 3 or not np.all(np.isfinite(values[name])):
                raise ParameterError(f'parameter {name}: expected 3 finite numbers, got {list(values[name])}')
        return values

    def _warn_once(self, key: str, text: str) -> None:
        if key not in self._warned:
            self._warned.add(key)
            self.get_logger().warning(text)

    def on_camera_info(self, msg: CameraInfo) -> None:
        try:
            self.cameras[msg.header.frame_id] = CameraModel.from_fields(
                msg.header.frame_id, msg.width, msg.height, msg.k, msg.d)
        except ValueError as exc:
            self._warn_once('camera_info:' + msg.header.frame_id, f'camera_info rejected: {exc}')

    def on_imu(self, msg: Imu) -> None:
        if msg.orientation_covariance[0] < 0.0:
            return  # REP-145: no orientation estimate
        q = msg.orientation
        self.imu.append((Time.from_msg(msg.header.stamp).nanoseconds, (q.x, q.y, q.z, q.w)))

    def _imu_at(self, stamp_ns: int):
        if not self.use_imu or not self.imu:
            return None
        t, q = min(self.imu, key=lambda item: abs(item[0] - stamp_ns))
        return q if abs(t - stamp_ns) <= self.imu_max_age * 1e9 else None

    def on_image(self, msg: Image) -> None:
        """Estimate and publish; a failure drops this image (counted and logged), never the node."""
        self.counters['images'] += 1
        try:
            self._handle_image(msg)
        except Exception as exc:  # noqa: BLE001 - a callback must not die on one bad frame
            self.counters['dropped'] += 1
            self.get_logger().error(f'image dropped: {type(exc).__name__}: {exc}')

    def _handle_image(self, msg: Image) -> None:
        frame = msg.header.frame_id
        camera = self.cameras.get(frame)
        mount = self.mounts.get(frame)
        if mount is None:
            self.counters['dropped'] += 1
            self._warn_once('frame:' + frame, f'image frame_id {frame!r} is neither camera frame; dropped')
            return
        if camera is None:
            self.counters['no_camera_info'] += 1
            self._warn_once('info:' + frame, f'no camera_info for {frame!r} yet; waiting')
            return
        try:
            gray = to_gray(msg.encoding, msg.width, msg.height, msg.step, msg.data)
        except ImageError as exc:
            self.counters['dropped'] += 1
            key = 'encoding:' + msg.encoding if 'encoding' in str(exc) else 'image:' + str(exc)
            self._warn_once(key, f'image dropped ({self.counters["dropped"]} so far): {exc}')
            return
        if (camera.width, camera.height) != gray.shape[::-1]:
            try:
                sized = camera.for_image(gray.shape[1], gray.shape[0])
            except ValueError as exc:
                self.counters['dropped'] += 1
                self._warn_once(f'size:{frame}:{gray.shape}', f'image dropped: {exc}')
                return
            self.counters['rescaled'] += 1
            self._warn_once(f'scaled:{frame}:{gray.shape}', f'image {gray.shape[1]}x{gray.shape[0]} with camera_info '
                                                            f'{camera.width}x{camera.height}: calibration scaled by '
                                                            f'{sized.width / camera.width:g}')
            camera = sized
        if frame != self._active_frame:
            self.estimator.reset()
            self._active_frame = frame
        stamp_ns = Time.from_msg(msg.header.stamp).nanoseconds
        result = self.estimator.process(gray, camera, mount, self._imu_at(stamp_ns))
        if len(result.detection):
            self.counters['detected'] += 1
        if result.pose is not None:
            self.counters['poses'] += 1
            self._publish(msg.header.stamp, result.pose)
        if self.debug_pub.get_subscription_count() > 0:
            self._publish_debug(msg, gray, result)

    def _publish(self, stamp, pose) -> None:
        out = PoseWithCovarianceStamped()
        out.header.stamp = stamp
        out.header.frame_id = self.pad_frame
        p = out.pose.pose
        p.position.x, p.position.y, p.position.z = (float(v) for v in pose.position)
        p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w = (
            float(v) for v in quaternion_xyzw(pose.rotation))
        out.pose.covariance = [float(v) for v in pose.covariance.reshape(-1)]
        self.cov_pub.publish(out)
        self.pose_pub.publish(PoseStamped(header=out.header, pose=p))

    def _publish_debug(self, msg: Image, gray: np.ndarray, result) -> None:
        canvas = cv2.cvtColor(gray, cv2.COLOR_GRAY2BGR)
        if len(result.detection):
            cv2.aruco.drawDetectedMarkers(canvas, result.detection.corners.astype(np.float32).reshape(-1, 1, 4, 2),
                                          result.detection.ids.reshape(-1, 1).astype(np.int32))
        out = Image(header=msg.header, height=canvas.shape[0], width=canvas.shape[1], encoding='bgr8',
                    is_bigendian=0, step=canvas.shape[1] * 3, data=canvas.tobytes())
        self.debug_pub.publish(out)


def main(args=None) -> int:
    rclpy.init(args=args)
    try:
        node = ArucoPoseNode()
    except (ParameterError, ParameterException) as exc:
        print(f'aruco_pose: cannot start: {exc}', flush=True)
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
