"""Bags for the tests, written through rosbags from rclpy-serialised messages (as `ros2 bag record` stores them)."""
from __future__ import annotations

import math
from pathlib import Path

from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry
from rclpy.serialization import serialize_message
from sensor_msgs.msg import Image, Imu
from std_msgs.msg import String

from landing_bag.bagfile import BagWriter

T0 = 1_700_000_000_000_000_000  # ns


def _stamp(msg, t: int):
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(t, 1_000_000_000)
    return msg


def flight(t: float) -> tuple[float, float, float]:
    """The drone's true position at t s: a straight glide to the pad."""
    return -2.0 + 0.2 * t, -1.0 + 0.1 * t, 0.75 - 0.05 * t


def write_flight(path: Path, storage: str = 'mcap', seconds: float = 4.0, vision_offset: float = 0.02,
                 latency: float = 0.1) -> Path:
    """Truth at 50 Hz, IMU at 100 Hz, images at 10 Hz with a pose for every other one (offset along x by
    vision_offset, received latency s after capture), odometry equal to the truth, and the phases."""
    bag = BagWriter(path, storage)
    for k in range(int(seconds * 100)):
        t = T0 + k * 10_000_000
        bag.write('ardrone/imu', 'sensor_msgs/msg/Imu', serialize_message(_stamp(Imu(), t)), t)
        if k % 2 == 0:
            truth = Odometry()
            truth.pose.pose.position.x, truth.pose.pose.position.y, truth.pose.pose.position.z = flight(k / 100)
            bag.write('sim/ground_truth', 'nav_msgs/msg/Odometry', serialize_message(_stamp(truth, t)), t)
            bag.write('landing/odom', 'nav_msgs/msg/Odometry', serialize_message(_stamp(truth, t)), t + 5_000_000)
        if k % 10 == 0:
            bag.write('ardrone/image_raw', 'sensor_msgs/msg/Image',
                      serialize_message(_stamp(Image(height=2, width=2, encoding='mono8', step=2, data=[0] * 4), t)),
                      t + 1_000_000)
        if k % 20 == 0:
            pose = PoseStamped()
            x, y, z = flight(k / 100)
            pose.pose.position.x, pose.pose.position.y, pose.pose.position.z = x + vision_offset, y, z
            bag.write('aruco_pose/pose', 'geometry_msgs/msg/PoseStamped', serialize_message(_stamp(pose, t)),
                      t + int(latency * 1e9))
    for t, phase in ((0.0, 'idle'), (0.5, 'approach'), (3.0, 'landed')):
        bag.write('landing/phase', 'std_msgs/msg/String', serialize_message(String(data=phase)),
                  T0 + int(t * 1e9))
    bag.close()
    return path


def landing_error(t: float) -> float:
    return math.hypot(*flight(t)[:2])
