"""What landing_ekf shows to tf2, RViz and Foxglove, built without rclpy: one /tf tree rooted at odom (REP-105: the
continuous frame the drone's IMU and flow carry it through), with the drone (odom -> base_link) and the pad, which
may move (odom -> landing_pad), as its two children, so tf2 gives landing_pad -> base_link as landing/odom has it;
and the flown path as a nav_msgs/Path in landing_pad."""
from __future__ import annotations

from collections import deque

from geometry_msgs.msg import PoseStamped, TransformStamped
from nav_msgs.msg import Odometry, Path

PATH_SPACING = 0.1   # s between the path's poses: 10 Hz draws a landing's curves, far below landing/odom's rate
PATH_LENGTH = 3000   # poses kept: five minutes of flight, then the oldest go
PATH_EVERY = 10      # the path goes out every this many poses kept (1 Hz): each message carries all of them


def odometry_transform(msg: Odometry) -> TransformStamped:
    """An odometry's pose as a transform: header.frame_id -> child_frame_id (landing/pad's: odom -> landing_pad)."""
    t = TransformStamped(header=msg.header, child_frame_id=msg.child_frame_id)
    position, translation = msg.pose.pose.position, t.transform.translation
    translation.x, translation.y, translation.z = position.x, position.y, position.z
    t.transform.rotation = msg.pose.pose.orientation
    return t


def drone_transform(header, base_frame: str, position, orientation: tuple) -> TransformStamped:
    """odom -> base_link: the drone's position in odom and its attitude (x, y, z, w)."""
    t = TransformStamped(header=header, child_frame_id=base_frame)
    translation, rotation = t.transform.translation, t.transform.rotation
    translation.x, translation.y, translation.z = (float(v) for v in position)
    rotation.x, rotation.y, rotation.z, rotation.w = orientation
    return t


class FlownPath:
    """The poses of landing/odom, one per PATH_SPACING of their stamps, the newest PATH_LENGTH of them."""

    def __init__(self, spacing: float = PATH_SPACING, length: int = PATH_LENGTH):
        self.spacing = spacing
        self.poses: deque[PoseStamped] = deque(maxlen=length)
        self._last: float | None = None
        self.kept = 0  # poses kept since the start, the dropped oldest included

    def add(self, msg: Odometry) -> bool:
        """Keep msg's pose if it is spacing after the last one kept (a millisecond short counts: a timer's stamps
        jitter), or the clock went back; True when kept."""
        t = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
        if self._last is not None and 0.0 <= t - self._last < self.spacing - 1e-3:
            return False
        self._last = t
        self.poses.append(PoseStamped(header=msg.header, pose=msg.pose.pose))
        self.kept += 1
        return True

    def clear(self) -> None:
        """Forget the path so far."""
        self.poses.clear()
        self._last = None

    def message(self) -> Path:
        """The path so far, stamped and framed as its newest pose."""
        path = Path(poses=list(self.poses))
        if self.poses:
            path.header = self.poses[-1].header
        return path
