"""The node over real DDS: synthetic Image, CameraInfo and Imu publishers in, PoseStamped and covariance out."""
import time

import numpy as np
import pytest
import rclpy
from ardrone_sim.render import PadRenderer
from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient

from landing_common.testing import peer_node, set_parameter, spun_nodes, wait_until
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
from scipy.spatial.transform import Rotation
from render_helpers import camera, drone_frame
from sensor_msgs.msg import CameraInfo, Image, Imu
from tf2_msgs.msg import TFMessage
from visualization_msgs.msg import Marker, MarkerArray

from aruco_pose.node import ArucoPoseNode, ParameterError
from aruco_pose.pad import load_pad


@pytest.fixture
def context(domain_id):
    """A context of this test's own, for a node that is built and refused, never spun."""
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain_id)
    yield ctx
    rclpy.try_shutdown(context=ctx)


@pytest.fixture
def graph(domain_id, config_dir):
    """The node under test and a peer node with the publishers and subscribers, spun in a background executor."""
    def node(context):
        return ArucoPoseNode(context=context, parameter_overrides=[
            Parameter('pad_file', value=str(config_dir / 'pads' / 'paper_130mm.yaml'))])
    with spun_nodes(domain_id, node, peer_node) as nodes:
        yield nodes


def _camera_info(cam, frame):
    msg = CameraInfo(width=cam.width, height=cam.height, distortion_model='plumb_bob')
    msg.header.frame_id = frame
    msg.k = [float(v) for v in cam.K.reshape(-1)]
    msg.d = [float(v) for v in cam.D]
    return msg


def _image(gray, frame, stamp, encoding='mono8'):
    data = gray if encoding == 'mono8' else np.repeat(gray[..., None], 3, axis=2)
    msg = Image(height=gray.shape[0], width=gray.shape[1], encoding=encoding,
                step=gray.shape[1] * (1 if encoding == 'mono8' else 3), data=data.tobytes())
    msg.header.frame_id = frame
    msg.header.stamp = stamp
    return msg


def test_poses_come_out_with_the_image_stamp_frame_and_value(graph, config_dir):
    node, peer = graph
    cam = camera(config_dir, 'bottom')
    pad = load_pad(config_dir / 'pads' / 'paper_130mm.yaml')
    image, T_pad_base, q = drone_frame(PadRenderer(cam, pad, supersample=3), (0.05, -0.04, 0.8),
                                       (0.02, -0.03, 0.7), 'bottom')
    poses, covs, debug = [], [], []
    peer.create_subscription(PoseStamped, 'aruco_pose/pose', poses.append, 10)
    peer.create_subscription(Image, 'aruco_pose/debug_image', debug.append, 1)
    peer.create_subscription(PoseWithCovarianceStamped, 'aruco_pose/pose_with_covariance', covs.append, 10)
    images = peer.create_publisher(Image, 'ardrone/image_raw', qos_profile_sensor_data)
    infos = peer.create_publisher(CameraInfo, 'ardrone/camera_info', qos_profile_sensor_data)
    imus = peer.create_publisher(Imu, 'ardrone/imu', qos_profile_sensor_data)
    assert wait_until(lambda: images.get_subscription_count() and infos.get_subscription_count())

    stamp = rclpy.time.Time(seconds=1234, nanoseconds=500_000_000).to_msg()
    imu = Imu()
    imu.header.stamp = stamp
    imu.orientation.x, imu.orientation.y, imu.orientation.z, imu.orientation.w = (float(v) for v in q)
    # Before any camera_info the image waits (counted); then each rgb8 image gives one pose.
    images.publish(_image(image, 'ardrone_bottom_optical', stamp))
    assert wait_until(lambda: node.counters['no_camera_info'] == 1)
    for _ in range(3):
        infos.publish(_camera_info(cam, 'ardrone_bottom_optical'))
        imus.publish(imu)
        time.sleep(0.05)
    images.publish(_image(image, 'ardrone_bottom_optical', stamp, 'rgb8'))
    assert wait_until(lambda: poses and covs), node.counters
    pose, cov = poses[0], covs[0]
    assert pose.header.frame_id == 'landing_pad' and cov.header.frame_id == 'landing_pad'
    assert (pose.header.stamp.sec, pose.header.stamp.nanosec) == (1234, 500_000_000)
    got = np.array([pose.pose.position.x, pose.pose.position.y, pose.pose.position.z])
    np.testing.assert_allclose(got, T_pad_base[:3, 3], atol=0.008)
    q_out = [pose.pose.orientation.x, pose.pose.orientation.y, pose.pose.orientation.z, pose.pose.orientation.w]
    assert abs(abs(np.dot(q_out, q)) - 1.0) < 1e-3
    covariance = np.array(cov.pose.covariance).reshape(6, 6)
    assert np.allclose(covariance, covariance.T) and np.all(np.linalg.eigvalsh(covariance) > 0)
    assert wait_until(lambda: debug)  # someone subscribes, so the drawn image comes out
    assert debug[0].encoding == 'bgr8' and (debug[0].width, debug[0].height) == (cam.width, cam.height)


def test_a_late_subscriber_gets_the_camera_mountings_on_tf_static_and_the_pad_markers(graph, config_dir):
    node, peer = graph
    latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    tf_static, markers = [], []
    peer.create_subscription(TFMessage, '/tf_static', tf_static.append, latched)
    peer.create_subscription(MarkerArray, 'aruco_pose/pad_markers', markers.append, latched)
    assert wait_until(lambda: tf_static and markers)
    transforms = {t.child_frame_id: t for t in tf_static[0].transforms}
    assert set(transforms) == {'ardrone_front_optical', 'ardrone_bottom_optical'}
    axes = {}
    for frame, t in transforms.items():
        assert t.header.frame_id == 'base_link'
        r = t.transform.rotation
        axes[frame] = Rotation.from_quat([r.x, r.y, r.z, r.w]).as_matrix()
    # REP-103 optical frames: z along the view, x to the image's right, y down it. The front camera looks forward
    # (base_link x) with the image's right to the drone's right (-y); the bottom camera looks down (-z).
    np.testing.assert_allclose(axes['ardrone_front_optical'][:, 2], [1, 0, 0], atol=1e-9)
    np.testing.assert_allclose(axes['ardrone_front_optical'][:, 0], [0, -1, 0], atol=1e-9)
    np.testing.assert_allclose(axes['ardrone_bottom_optical'][:, 2], [0, 0, -1], atol=1e-9)
    front = transforms['ardrone_front_optical'].transform.translation
    assert (front.x, front.y, front.z) == (0.21, 0.0, 0.0)

    pad = load_pad(config_dir / 'pads' / 'paper_130mm.yaml')
    squares = [m for m in markers[0].markers if m.type == Marker.CUBE]
    labels = [m for m in markers[0].markers if m.type == Marker.TEXT_VIEW_FACING]
    assert len(squares) == len(labels) == len(pad.markers)
    for square, label, marker in zip(squares, labels, pad.markers):
        assert square.header.frame_id == 'landing_pad' and label.text == str(marker.id)
        assert (square.pose.position.x, square.pose.position.y) == marker.position
        assert square.scale.x == square.scale.y == marker.size


def test_bad_images_are_dropped_and_counted_and_the_node_keeps_running(graph, config_dir):
    node, peer = graph
    cam = camera(config_dir, 'bottom')
    images = peer.create_publisher(Image, 'ardrone/image_raw', qos_profile_sensor_data)
    infos = peer.create_publisher(CameraInfo, 'ardrone/camera_info', qos_profile_sensor_data)
    assert wait_until(lambda: images.get_subscription_count() and infos.get_subscription_count())
    for _ in range(3):
        infos.publish(_camera_info(cam, 'ardrone_bottom_optical'))
        time.sleep(0.05)
    gray = np.full((cam.height, cam.width), 128, np.uint8)
    stamp = rclpy.time.Time(seconds=1).to_msg()
    short = _image(gray, 'ardrone_bottom_optical', stamp)
    short.data = short.data[:-10]
    odd = _image(gray, 'ardrone_bottom_optical', stamp)
    odd.encoding = 'yuv422'
    small = _image(gray[:100, :100].copy(), 'ardrone_bottom_optical', stamp)
    unknown_frame = _image(gray, 'somewhere_optical', stamp)
    for msg in (short, odd, odd, small, unknown_frame):
        images.publish(msg)
        time.sleep(0.02)
    assert wait_until(lambda: node.counters['dropped'] == 5), node.counters
    images.publish(_image(gray, 'ardrone_bottom_optical', stamp))
    assert wait_until(lambda: node.counters['images'] == 6), node.counters
    assert node.counters['poses'] == 0 and node.counters['dropped'] == 5


def test_an_image_at_another_resolution_than_its_camera_info_is_scaled_to_it(graph, config_dir):
    """The driver's first front frames come at 640x360 while camera_info already says 1280x720."""
    node, peer = graph
    cam = camera(config_dir, 'bottom')
    pad = load_pad(config_dir / 'pads' / 'paper_130mm.yaml')
    image, T_pad_base, _ = drone_frame(PadRenderer(cam, pad, supersample=3), (0.05, -0.04, 0.8), (0.0, 0.0, 0.2),
                                       'bottom')
    poses = []
    peer.create_subscription(PoseStamped, 'aruco_pose/pose', poses.append, 10)
    images = peer.create_publisher(Image, 'ardrone/image_raw', qos_profile_sensor_data)
    infos = peer.create_publisher(CameraInfo, 'ardrone/camera_info', qos_profile_sensor_data)
    assert wait_until(lambda: images.get_subscription_count() and infos.get_subscription_count())
    for _ in range(3):
        infos.publish(_camera_info(cam.scaled(2.0), 'ardrone_bottom_optical'))
        time.sleep(0.05)
    images.publish(_image(image, 'ardrone_bottom_optical', rclpy.time.Time(seconds=7).to_msg()))
    assert wait_until(lambda: poses), node.counters
    assert node.counters['rescaled'] == 1 and node.counters['dropped'] == 0
    got = poses[0].pose.position
    np.testing.assert_allclose([got.x, got.y, got.z], T_pad_base[:3, 3], atol=0.01)


@pytest.mark.parametrize('overrides, name', [
    ([Parameter('pad_file', value='/nonexistent/pad.yaml')], 'pad_file'),
    ([Parameter('corner_refinement', value='magic')], 'corner_refinement'),
    ([Parameter('front_camera_xyz', value=[0.1, 0.2])], 'front_camera_xyz'),
])
def test_bad_parameters_stop_the_node_naming_them(context, overrides, name):
    with pytest.raises((ParameterError, rclpy.exceptions.ParameterException), match=f'parameter {name}'):
        ArucoPoseNode(context=context, parameter_overrides=overrides)


def test_out_of_range_parameter_is_refused(context):
    with pytest.raises(rclpy.exceptions.InvalidParameterValueException, match='corner_sigma_px'):
        ArucoPoseNode(context=context, parameter_overrides=[Parameter('corner_sigma_px', value=-1.0)])


def test_the_refinement_changes_in_flight_and_the_pad_cannot(graph):
    """`ros2 param set /aruco_pose corner_refinement subpix` applies to the next image; an unknown refinement and
    the read-only pad are refused with the reason, and nothing changes."""
    node, peer = graph
    client = AsyncParameterClient(peer, 'aruco_pose')
    assert client.wait_for_services(timeout_sec=5)

    assert set_parameter(client, 'corner_refinement', 'subpix') == (True, '')
    assert node.stream.estimator.detector.refinement == 'subpix'
    assert set_parameter(client, 'imu_wait', 0.05) == (True, '') and node.stream.imu_wait == 0.05
    ok, reason = set_parameter(client, 'corner_refinement', 'magic')
    assert not ok and 'is not one of' in reason
    ok, reason = set_parameter(client, 'pad_file', '/elsewhere/pad.yaml')
    assert not ok and 'read-only' in reason
    assert node.stream.estimator.detector.refinement == 'subpix' and node.get_parameter('pad_file').value.endswith(
        'paper_130mm.yaml')
