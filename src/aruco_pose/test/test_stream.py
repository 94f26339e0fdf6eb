"""ImageStream without ROS, on real message types: an image waits for the IMU to reach its stamp, for a bounded time."""
import pytest
from ardrone_sim.render import PadRenderer
from render_helpers import camera, drone_frame
from sensor_msgs.msg import CameraInfo, Image, Imu

from aruco_pose.stream import PARAMETERS, ImageStream
from aruco_pose.pad import load_pad

FRAME = 'ardrone_bottom_optical'


def _stamped(msg, t: float):
    msg.header.stamp.sec, msg.header.stamp.nanosec = int(t), int(round((t - int(t)) * 1e9))
    return msg


@pytest.fixture
def parts(config_dir):
    """A stream with the bottom camera's calibration, and makers of a rendered image and its IMU sample at t."""
    params = {spec.name: spec.default for spec in PARAMETERS}
    params['pad_file'] = str(config_dir / 'pads' / 'paper_130mm.yaml')
    stream = ImageStream.from_parameters(params)
    cam = camera(config_dir, 'bottom')
    info = CameraInfo(width=cam.width, height=cam.height, distortion_model='plumb_bob')
    info.header.frame_id = FRAME
    info.k, info.d = [float(v) for v in cam.K.reshape(-1)], [float(v) for v in cam.D]
    stream.camera_info(info)
    gray, _, q = drone_frame(PadRenderer(cam, load_pad(params['pad_file']), supersample=2), (0.05, -0.04, 0.8),
                             (0.02, -0.03, 0.7), 'bottom')

    def image(t):
        msg = Image(height=gray.shape[0], width=gray.shape[1], encoding='mono8', step=gray.shape[1],
                    data=gray.tobytes())
        msg.header.frame_id = FRAME
        return _stamped(msg, t)

    def imu(t):
        msg = Imu()
        msg.orientation.x, msg.orientation.y, msg.orientation.z, msg.orientation.w = (float(v) for v in q)
        return _stamped(msg, t)
    return stream, image, imu


def test_an_image_ahead_of_the_imu_waits_for_the_sample_at_its_stamp(parts):
    stream, image, imu = parts
    assert stream.imu_sample(imu(9.85), now=10.0) == []
    assert stream.offer(image(10.0), now=10.1) == []  # the IMU is heard, but only up to 9.85
    released = stream.imu_sample(imu(10.0), now=10.12)
    assert len(released) == 1 and released[0][1][1].pose is not None
    assert stream.counters['held'] == 1 and stream.counters['poses'] == 1


def test_a_held_image_is_analysed_after_imu_wait_and_a_newer_one_replaces_it(parts):
    stream, image, imu = parts
    stream.imu_sample(imu(9.5), now=10.0)
    assert stream.offer(image(9.9), now=10.0) == []
    assert stream.offer(image(9.95), now=10.05) == []   # no IMU near 9.9 came: dropped, this one waits on
    assert stream.counters['superseded'] == 1
    assert stream.expire(now=10.19) == []
    released = stream.expire(now=10.21)                 # imu_wait after the first of them began waiting
    assert [msg.header.stamp.nanosec for msg, _ in released] == [950_000_000] and released[0][1] is not None


def test_images_that_keep_coming_ahead_of_a_lagging_imu_are_analysed_not_replaced(parts):
    """The IMU a few frames behind, as at 4x: each image is analysed once an IMU sample near it has come, when the
    next image arrives; before, each replaced the last and hardly any was analysed."""
    stream, image, imu = parts
    analysed = []
    for k in range(10):
        t = 10.0 + k / 60
        stream.imu_sample(imu(t - 0.05), now=t + 0.01)
        analysed += stream.offer(image(t), now=t + 0.01)
    assert len(analysed) == 9 and stream.counters['superseded'] == 0
    assert all(result is not None and result[1].pose is not None for _, result in analysed)


def test_without_imu_heard_lately_an_image_is_analysed_at_once(parts):
    stream, image, imu = parts
    assert len(stream.offer(image(10.0), now=10.0)) == 1  # no IMU yet
    stream.imu_sample(imu(9.0), now=9.0)
    assert len(stream.offer(image(10.0), now=10.0)) == 1  # the IMU went quiet a second ago
    stream.use_imu = False
    stream.imu_sample(imu(9.9), now=10.0)
    assert len(stream.offer(image(10.0), now=10.0)) == 1
    assert stream.counters['held'] == 0
