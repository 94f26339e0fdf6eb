"""What landing_ekf shows: its odometry as a /tf transform, and the flown path, thinned and capped."""
from builtin_interfaces.msg import Time
from nav_msgs.msg import Odometry

from landing_ekf.display import FlownPath, odometry_transform


def _odometry(t: float, x: float = 0.0) -> Odometry:
    msg = Odometry(child_frame_id='base_link')
    msg.header.frame_id = 'landing_pad'
    msg.header.stamp = Time(sec=int(t), nanosec=round((t - int(t)) * 1e9))
    msg.pose.pose.position.x, msg.pose.pose.position.y, msg.pose.pose.position.z = x, -0.5, 0.75
    msg.pose.pose.orientation.z, msg.pose.pose.orientation.w = 0.6, 0.8
    return msg


def test_the_transform_is_the_odometry_pose_between_its_frames():
    msg = _odometry(12.25, 0.3)
    t = odometry_transform(msg)
    assert (t.header.frame_id, t.child_frame_id, t.header.stamp) == ('landing_pad', 'base_link', msg.header.stamp)
    assert (t.transform.translation.x, t.transform.translation.y, t.transform.translation.z) == (0.3, -0.5, 0.75)
    assert t.transform.rotation == msg.pose.pose.orientation


def test_the_path_keeps_a_pose_per_spacing_the_newest_length_and_starts_over_when_the_clock_goes_back():
    path = FlownPath(spacing=0.1, length=5)
    kept = [path.add(_odometry(10.0 + 0.02 * k, k)) for k in range(50)]  # 50 Hz for a second
    assert sum(kept) == 10 and path.kept == 10
    message = path.message()
    assert len(message.poses) == 5 and message.header == message.poses[-1].header
    assert [p.pose.position.x for p in message.poses] == [25, 30, 35, 40, 45]
    assert path.add(_odometry(3.0))  # a replay looped: the clock went back
    path.clear()
    assert not path.message().poses and path.add(_odometry(3.01))
