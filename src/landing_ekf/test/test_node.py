"""The node over real DDS: a generated flight published in real time by synthetic publishers, odometry checked."""
import math
import time

import numpy as np
import pytest
import rclpy
from geometry_msgs.msg import PoseWithCovarianceStamped, TwistStamped
from nav_msgs.msg import Odometry, Path
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from rclpy.qos import qos_profile_sensor_data
from rclpy.time import Time
from scipy.spatial.transform import Rotation
from sensor_msgs.msg import Imu, Range
from std_srvs.srv import Trigger
from tf2_msgs.msg import TFMessage

from landing_common.testing import peer_node, process_domain_id, set_parameter, spun_nodes, wait_until
from landing_ekf.flights import SensorConfig, cruise_flight, sensor_events
from landing_ekf.model import rotation
from landing_ekf.node import LandingEkfNode


@pytest.fixture
def graph():
    with spun_nodes(process_domain_id(3), lambda context: LandingEkfNode(context=context), peer_node) as nodes:
        yield nodes


def _stamp(t):
    return Time(nanoseconds=int(t * 1e9)).to_msg()


def _level(stamp):
    """An IMU sample of a level drone at stamp: the attitude a fix needs to initialise the filter."""
    msg = Imu()
    msg.header.stamp, msg.orientation.w = _stamp(stamp), 1.0
    return msg


def _publishers(peer):
    return {
        'vision': peer.create_publisher(PoseWithCovarianceStamped, 'aruco_pose/pose_with_covariance', 10),
        'imu': peer.create_publisher(Imu, 'ardrone/imu', qos_profile_sensor_data),
        'velocity': peer.create_publisher(TwistStamped, 'ardrone/velocity', qos_profile_sensor_data),
        'sonar': peer.create_publisher(Range, 'ardrone/sonar', qos_profile_sensor_data),
    }


def _message(event, t0):
    stamp = _stamp(t0 + event.stamp)
    if event.kind == 'imu':
        (roll, pitch, yaw), force = event.data
        msg = Imu()
        msg.orientation.x, msg.orientation.y, msg.orientation.z, msg.orientation.w = \
            Rotation.from_matrix(rotation(roll, pitch, yaw)).as_quat()
        msg.linear_acceleration.x, msg.linear_acceleration.y, msg.linear_acceleration.z = (float(v) for v in force)
    elif event.kind == 'velocity':
        msg = TwistStamped()
        msg.twist.linear.x, msg.twist.linear.y, msg.twist.linear.z = (float(v) for v in event.data[0])
    elif event.kind == 'sonar':
        msg = Range(min_range=0.2, max_range=6.0, range=float(event.data[0]))
    else:
        position, yaw, cov4 = event.data
        msg = PoseWithCovarianceStamped()
        msg.header.frame_id = 'landing_pad'
        p = msg.pose.pose
        p.position.x, p.position.y, p.position.z = (float(v) for v in position)
        p.orientation.z, p.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
        cov = np.zeros((6, 6))
        idx = [0, 1, 2, 5]
        cov[np.ix_(idx, idx)] = cov4
        cov[3, 3] = cov[4, 4] = 1e-4
        msg.pose.covariance = [float(v) for v in cov.reshape(-1)]
    msg.header.stamp = stamp
    return msg


def test_live_flight_gives_odometry_close_to_the_truth(graph):
    node, peer = graph
    pubs = _publishers(peer)
    odom, tf, paths, pads = [], [], [], []
    peer.create_subscription(Odometry, 'landing/odom', odom.append, 50)
    peer.create_subscription(Odometry, 'landing/pad', pads.append, 50)
    peer.create_subscription(TFMessage, '/tf', tf.append, 100)
    peer.create_subscription(Path, 'landing/path', paths.append, 10)
    assert wait_until(lambda: pubs['vision'].get_subscription_count() > 0, 10.0)
    trajectory = cruise_flight(speed=0.5)
    config = SensorConfig(imu_rate=100.0, flow_rate=100.0, dropouts=[(3.0, 4.5)], stamp_lag=0.06)  # as the driver
    events = sensor_events(trajectory, 6.0, config, seed=5)
    t0 = node.get_clock().now().nanoseconds * 1e-9 + 0.5
    wall0 = time.monotonic() + 0.5
    for event in events:
        delay = wall0 + event.arrival - time.monotonic()
        if delay > 0:
            time.sleep(delay)
        pubs[event.kind].publish(_message(event, t0))
        if event.arrival < 0.05:
            assert not odom  # nothing before the first vision fix
    assert wait_until(lambda: len(odom) > 100, 5.0)  # 50 Hz over about 5.5 s (fewer when the machine is loaded)
    stamps = np.array([Time.from_msg(m.header.stamp).nanoseconds * 1e-9 for m in odom]) - t0
    assert np.all(np.diff(stamps) > 0) and all(m.header.frame_id == 'landing_pad' and m.child_frame_id == 'base_link'
                                               for m in odom)
    errors = []
    for m, t in zip(odom, stamps):
        if t > 1.0:
            p = m.pose.pose.position
            errors.append(np.linalg.norm(np.array([p.x, p.y, p.z]) - trajectory(t)[0]))
    assert np.sqrt(np.mean(np.square(errors))) < 0.03 and max(errors) < 0.10
    cov = np.array(odom[-1].pose.covariance).reshape(6, 6)
    assert np.allclose(cov, cov.T) and np.all(np.linalg.eigvalsh(cov) > 0)
    assert node.counters['vision_fused'] > 20 and node.counters['velocity_fused'] > 100
    _check_tf_and_path(odom, tf, paths)
    # landing/pad: the pad in odom; a pad without a carrier (pad_max_speed 0) is pinned still.
    assert len(pads) > 100 and all((m.header.frame_id, m.child_frame_id) == ('odom', 'landing_pad') for m in pads)
    assert all(m.twist.twist.linear.x == m.twist.twist.linear.y == m.twist.twist.angular.z == 0.0 for m in pads)

    reset = peer.create_client(Trigger, 'landing_ekf/reset')
    assert reset.wait_for_service(timeout_sec=5)
    future = reset.call_async(Trigger.Request())
    assert wait_until(future.done, 5.0)
    count = len(odom)
    time.sleep(0.3)
    assert future.result().success and len(odom) <= count + 1  # no odometry until vision comes back
    assert not node.path.poses  # the path starts over with the filter


def _check_tf_and_path(odom, tf, paths):
    """Every /tf message holds odom -> landing_pad and odom -> base_link, whose composition is the pose of the
    landing/odom of its stamp (landing_pad -> base_link); and landing/path holds those poses, 0.1 s apart, oldest
    first."""
    by_stamp = {Time.from_msg(m.header.stamp).nanoseconds: m.pose.pose for m in odom}
    matched = 0
    for message in tf:
        pad, drone = message.transforms
        assert (pad.header.frame_id, pad.child_frame_id) == ('odom', 'landing_pad')
        assert (drone.header.frame_id, drone.child_frame_id) == ('odom', 'base_link')
        pose = by_stamp.get(Time.from_msg(pad.header.stamp).nanoseconds)
        if pose is None:
            continue  # its odometry was not taken (a busy machine): the transforms that were are compared
        matched += 1
        in_pad = _as_matrix(pad.transform).T @ (_vector(drone.transform.translation) -
                                                _vector(pad.transform.translation))
        np.testing.assert_allclose(in_pad, _vector(pose.position), atol=1e-9)
        turned = Rotation.from_quat(_quat(pad.transform.rotation)).inv() * Rotation.from_quat(
            _quat(drone.transform.rotation))
        np.testing.assert_allclose(turned.as_matrix(), Rotation.from_quat(_quat(pose.orientation)).as_matrix(),
                                   atol=1e-9)
    assert matched > 100
    assert paths, 'no landing/path'
    path = paths[-1]
    assert path.header.frame_id == 'landing_pad' and len(path.poses) > 20
    stamps = np.array([Time.from_msg(p.header.stamp).nanoseconds for p in path.poses])
    assert np.all(np.diff(stamps) >= 0.099e9)
    kept = [p for p in path.poses if Time.from_msg(p.header.stamp).nanoseconds in by_stamp]
    assert len(kept) > 20 and all(p.pose == by_stamp[Time.from_msg(p.header.stamp).nanoseconds] for p in kept)


def _vector(v) -> np.ndarray:
    return np.array([v.x, v.y, v.z])


def _quat(q) -> np.ndarray:
    return np.array([q.x, q.y, q.z, q.w])


def _as_matrix(transform) -> np.ndarray:
    return Rotation.from_quat(_quat(transform.rotation)).as_matrix()


def test_bad_messages_are_rejected_counted_and_survived(graph):
    node, peer = graph
    pubs = _publishers(peer)
    assert wait_until(lambda: pubs['vision'].get_subscription_count() > 0, 10.0)
    now = node.get_clock().now().nanoseconds * 1e-9

    def pose(stamp=now, x=0.0, cov=np.eye(6) * 1e-4):
        msg = PoseWithCovarianceStamped()
        msg.header.frame_id, msg.header.stamp = 'landing_pad', _stamp(stamp)
        msg.pose.pose.position.x, msg.pose.pose.orientation.w = x, 1.0
        msg.pose.covariance = [float(v) for v in cov.reshape(-1)]
        return msg

    skew = np.eye(6) * 1e-4
    skew[0, 1] = 1e-3
    velocity = TwistStamped()
    velocity.header.stamp = _stamp(now)
    velocity.twist.linear.x = math.inf
    sonar = Range(min_range=0.2, max_range=6.0, range=9.0)
    sonar.header.stamp = _stamp(now)
    bad = [('vision', pose(x=math.nan)), ('vision', pose(cov=skew)), ('vision', pose(cov=-np.eye(6))),
           ('vision', pose(stamp=now + 10.0)), ('sonar', sonar), ('velocity', velocity)]
    for kind, msg in bad:
        pubs[kind].publish(msg)
        time.sleep(0.05)
    assert wait_until(lambda: sum(n for k, n in node.counters.items() if 'rejected' in k or 'outside' in k) >= 6,
                      5.0), node.counters
    reasons = ' '.join(node.counters)
    for text in ('NaN or inf in the pose', 'not symmetric', 'not positive definite', 'in the future',
                 'outside the sensor', 'velocity: NaN or inf'):
        assert text in reasons, reasons
    assert not node.filter.initialised  # nothing bad initialised it
    stamp = node.get_clock().now().nanoseconds * 1e-9
    pubs['vision'].publish(pose(stamp=stamp))
    assert wait_until(lambda: node.counters['vision_without_imu'] == 1)  # no attitude yet: the yaw offset is unknown
    # publishing again while waiting: the IMU is best effort
    assert wait_until(lambda: node.filter.attitude_at(stamp) is not None, 5.0, 0.05,
                      lambda: pubs['imu'].publish(_level(stamp)))
    assert wait_until(lambda: node.filter.initialised, 5.0, 0.05,
                      lambda: pubs['vision'].publish(pose(stamp=stamp)))  # two fixes that agree
    # No IMU since: once its attitude is older than attitude_max_age the heading is unknown and nothing goes out.
    odom = []
    peer.create_subscription(Odometry, 'landing/odom', odom.append, 10)

    def stale():
        return sum(n for k, n in node.counters.items() if k.startswith('no IMU attitude'))
    assert wait_until(lambda: stale() > 0)
    published, ticks = len(odom), stale()
    assert wait_until(lambda: stale() >= ticks + 10)  # ten more publish ticks without an attitude
    assert len(odom) <= published + 1  # one may have been on its way


def test_bad_parameters_stop_the_node(graph):
    node, peer = graph
    with pytest.raises(rclpy.exceptions.InvalidParameterValueException, match='history'):
        LandingEkfNode(context=node.context, parameter_overrides=[Parameter('history', value=0.1)])
    with pytest.raises(rclpy.exceptions.ParameterException, match='sonar_min'):
        LandingEkfNode(context=node.context, parameter_overrides=[Parameter('sonar_min', value=7.0)])


def test_time_running_backwards_resets_the_filter(graph):
    from rosgraph_msgs.msg import Clock
    node, peer = graph
    sim = LandingEkfNode(context=node.context, parameter_overrides=[Parameter('use_sim_time', value=True)])
    executor = SingleThreadedExecutor(context=node.context)
    executor.add_node(sim)
    clock = peer.create_publisher(Clock, '/clock', 10)
    vision = peer.create_publisher(PoseWithCovarianceStamped, 'aruco_pose/pose_with_covariance', 10)
    imu = peer.create_publisher(Imu, 'ardrone/imu', qos_profile_sensor_data)

    def tick(seconds, until):
        end = time.monotonic() + 5
        while time.monotonic() < end and not until():
            clock.publish(Clock(clock=_stamp(seconds)))
            executor.spin_once(timeout_sec=0.05)
        return until()

    assert tick(100.0, lambda: abs(sim.get_clock().now().nanoseconds * 1e-9 - 100.0) < 1e-6)
    fix = PoseWithCovarianceStamped()
    fix.header.frame_id, fix.header.stamp = 'landing_pad', _stamp(100.0)
    fix.pose.pose.orientation.w = 1.0
    fix.pose.covariance = [float(v) for v in (np.eye(6) * 1e-4).reshape(-1)]
    assert tick(100.0, lambda: imu.publish(_level(100.0)) or sim.filter.attitude_at(100.0) is not None)
    assert tick(100.0, lambda: vision.publish(fix) or sim.filter.initialised)  # it starts on two that agree
    assert tick(50.0, lambda: sim.counters['time_jumps'] == 1)  # a replay looped back
    assert not sim.filter.initialised
    executor.remove_node(sim)
    sim.destroy_node()


def test_noise_terms_change_in_flight_and_the_history_cannot(graph):
    """`ros2 param set /landing_ekf sonar_noise 0.05` reaches the filter (and a new gate probability its gates); the
    history is read-only, and sonar_min at or above sonar_max is refused with the reason."""
    node, peer = graph
    client = AsyncParameterClient(peer, 'landing_ekf')
    assert client.wait_for_services(timeout_sec=5)
    gate = node.filter._gates[2]
    assert set_parameter(client, 'sonar_noise', 0.05) == (True, '') and node.filter.config.sonar_noise == 0.05
    assert set_parameter(client, 'gate_probability', 0.99) == (True, '') and node.filter._gates[2] > gate
    ok, reason = set_parameter(client, 'history', 3.0)
    assert not ok and 'read-only' in reason
    ok, reason = set_parameter(client, 'sonar_min', 7.0)
    assert not ok and 'must be below sonar_max' in reason
    assert node.filter.config.history == 1.5 and node.filter.config.sonar_min == 0.2
