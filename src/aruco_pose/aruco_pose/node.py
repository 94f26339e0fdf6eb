"""ROS 2 node: ardrone/image_raw + camera_info (+ imu) -> aruco_pose/pose, pose_with_covariance, debug_image; and,
latched, the cameras' mountings on /tf_static and the pad on aruco_pose/pad_markers."""
from __future__ import annotations

import os

import cv2
import numpy as np
from ament_index_python.packages import get_package_share_directory
from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped
from rclpy.exceptions import ParameterException
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
from sensor_msgs.msg import CameraInfo, Image, Imu
from std_msgs.msg import Float64MultiArray
from tf2_msgs.msg import TFMessage
from visualization_msgs.msg import MarkerArray

from landing_common.node_parameters import NodeParameters
from landing_common.node_process import run_node
from landing_common.parameters import specs_of

from .display import mount_transforms, pad_markers
from .frames import quaternion_xyzw
from .stream import ImageStream, ParameterError, PoseConfig


class ArucoPoseNode(Node):
    """Thin ROS wrapper around ImageStream: maps parameters and messages onto it, publishes its poses."""

    def __init__(self, **kwargs):
        super().__init__('aruco_pose', **kwargs)
        p = self._declare_parameters()
        self._warned: set[str] = set()
        self.stream = ImageStream.from_parameters(p, self._warn_once)
        self.estimator = self.stream.estimator
        self.counters = self.stream.counters
        self.pad_frame = p['pad_frame']
        self.pose_pub = self.create_publisher(PoseStamped, 'aruco_pose/pose', 10)
        self.cov_pub = self.create_publisher(PoseWithCovarianceStamped, 'aruco_pose/pose_with_covariance', 10)
        self.delay_pub = self.create_publisher(Float64MultiArray, 'aruco_pose/vision_delay', 10)
        self.debug_pub = self.create_publisher(Image, 'aruco_pose/debug_image', 1)
        self.create_subscription(CameraInfo, 'ardrone/camera_info', self.on_camera_info, qos_profile_sensor_data)
        # Only the newest image: on a busy machine a queue of them would hand the filter fixes ever further behind.
        latest = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)
        self.create_subscription(Image, 'ardrone/image_raw', self.on_image, latest)
        # A second of IMU samples deep (at the driver's 50 Hz): they wait while an image is being analysed instead
        # of being lost.
        imu = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=50, reliability=ReliabilityPolicy.BEST_EFFORT)
        self.create_subscription(Imu, 'ardrone/imu', self.on_imu, imu)
        self.create_timer(0.05, lambda: self._publish_all(self.stream.expire(self._now())))
        self.create_timer(5.0, lambda: self.get_logger().info(
            f'counters: {dict(self.counters)}, '
            f'edge fits replaced by cornerSubPix: {self.estimator.detector.edge_fallbacks}'))
        pad = self.estimator.pad
        self._publish_latched(p['base_frame'])
        self.get_logger().info(f'pad {p["pad_file"]}: {pad.dictionary}, markers {[m.id for m in pad.markers]}')

    def _declare_parameters(self) -> dict:
        """Every parameter declared (refinement, tracking, noise and the IMU's use live; the rest read-only)."""
        default_pad = os.path.join(get_package_share_directory('aruco_pose'), 'pads', 'paper_130mm.yaml')
        self.parameters = NodeParameters(self, specs_of(PoseConfig, pad_file=default_pad),
                                         on_change=lambda values: self.stream.reconfigure(values))
        return self.parameters.values

    def _publish_latched(self, base_frame: str) -> None:
        """The camera mountings and the pad, once: late joiners (RViz, a recorder) get them from the publisher, as
        tf2's static broadcaster does."""
        latched = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
        stamp = self.get_clock().now().to_msg()
        self.tf_static_pub = self.create_publisher(TFMessage, '/tf_static', latched)
        self.tf_static_pub.publish(TFMessage(transforms=mount_transforms(self.stream.mounts, base_frame, stamp)))
        self.pad_pub = self.create_publisher(MarkerArray, 'aruco_pose/pad_markers', latched)
        self.pad_pub.publish(pad_markers(self.estimator.pad, self.pad_frame, stamp))

    def _warn_once(self, key: str, text: str) -> None:
        if key not in self._warned:
            self._warned.add(key)
            self.get_logger().warning(text)

    def on_camera_info(self, msg: CameraInfo) -> None:
        """A camera_info: the camera model of its frame_id."""
        self.stream.camera_info(msg)

    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def on_imu(self, msg: Imu) -> None:
        """An IMU sample: attitude for the images waiting for it."""
        self._publish_all(self.stream.imu_sample(msg, self._now()))

    def on_image(self, msg: Image) -> None:
        """An image: analysed once the IMU has reached its stamp (or after imu_wait)."""
        self._publish_all(self.stream.offer(msg, self._now()))

    def _publish_all(self, analysed: list) -> None:
        """Publish the poses of the images the stream analysed (and their debug images, if anyone listens), and the
        vision delay when a window of them measured it."""
        delay = self.stream.take_delay()
        if delay is not None:
            self.delay_pub.publish(Float64MultiArray(data=[float(delay.delay), float(delay.sigma)]))
        for msg, handled in analysed:
            if handled is None:
                continue
            gray, result = handled
            if result.pose is not None:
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


def main(args=None, stop=None) -> int:
    """Run the node until Ctrl-C or SIGTERM (stop, when the entry point took them before the imports)."""
    return run_node('aruco_pose', ArucoPoseNode, (ParameterError, ParameterException), args, stop)
