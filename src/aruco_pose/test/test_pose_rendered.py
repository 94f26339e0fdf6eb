"""Pose against the exact truth of rendered frames: lone and multi-size pads, with and without the IMU's attitude."""
import cv2
import numpy as np
import pytest
from ardrone_sim.render import PadRenderer, marker_corners
from render_helpers import MOUNTS, camera, drone_frame
from scipy.spatial.transform import Rotation

from aruco_pose.estimator import PadPoseEstimator, up_in_camera
from aruco_pose.frames import quaternion_xyzw, transform
from aruco_pose.pad import load_pad
from aruco_pose.pose import level_pose, undistort


@pytest.fixture(scope='module')
def bottom(config_dir):
    cam = camera(config_dir, 'bottom')
    pad = load_pad(config_dir / 'pads' / 'paper_130mm.yaml')
    return cam, pad, PadRenderer(cam, pad, supersample=3)


POSES = [((0.02, -0.03, 0.6), (0.03, -0.02, 0.4)), ((-0.1, 0.05, 1.0), (-0.05, 0.04, -1.2)),
         ((0.05, 0.1, 1.5), (0.0, 0.06, 2.5)), ((0.0, 0.0, 0.35), (0.01, 0.01, 0.0))]


@pytest.mark.parametrize('use_imu', [False, True])
@pytest.mark.parametrize('position, rpy', POSES)
def test_bottom_camera_pose_within_one_percent_of_range(bottom, position, rpy, use_imu):
    cam, pad, renderer = bottom
    image, T_pad_base, q = drone_frame(renderer, position, rpy, 'bottom')
    result = PadPoseEstimator(pad, tracking=False).process(image, cam, MOUNTS['bottom'], q if use_imu else None)
    assert result.pose is not None and result.pose.marker_ids == (42,)
    error = np.linalg.norm(result.pose.position - T_pad_base[:3, 3])
    assert error < 0.01 * position[2] + 0.002
    yaw_error = np.arctan2(*(result.pose.rotation @ T_pad_base[:3, :3].T)[[1, 0], 0])
    assert abs(yaw_error) < np.radians(1.0)
    sigma = np.sqrt(np.diag(result.pose.covariance))
    assert np.all(sigma > 0) and np.all(np.abs(result.pose.position - T_pad_base[:3, 3]) < 3 * sigma[:3])
    if use_imu:  # attitude known: only bearing and range are left to vision, so the position is tight
        assert np.all(sigma[:3] < 0.02 * position[2])


def test_imu_resolves_the_head_on_ambiguity(bottom):
    """Directly above a lone square the tilt is ill-determined; the IMU's attitude keeps every frame's position
    right."""
    cam, pad, renderer = bottom
    rng = np.random.default_rng(7)
    errors = {False: [], True: []}
    for k in range(12):
        position = (rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05), rng.uniform(1.2, 2.0))
        rpy = (rng.normal(0, 0.02), rng.normal(0, 0.02), rng.uniform(-np.pi, np.pi))
        image, T_pad_base, q = drone_frame(renderer, position, rpy, 'bottom', rng, noise=3.0)
        for use_imu in errors:
            pose = PadPoseEstimator(pad, tracking=False).process(image, cam, MOUNTS['bottom'],
                                                                 q if use_imu else None).pose
            errors[use_imu].append(np.linalg.norm(pose.position - T_pad_base[:3, 3]) / position[2])
    assert max(errors[True]) < 0.01
    assert np.median(errors[True]) < np.median(errors[False])


def test_multisize_pad_tracks_down_to_low_altitude(config_dir):
    cam = camera(config_dir, 'bottom')
    pad = load_pad(config_dir / 'pads' / 'multisize_apriltag.yaml')
    renderer = PadRenderer(cam, pad, supersample=3)
    far, T_far, q_far = drone_frame(renderer, (0.0, -0.06, 1.0), (0.02, 0.0, 0.3), 'bottom')
    near, T_near, q_near = drone_frame(renderer, (0.0, -0.13, 0.12), (0.0, 0.02, 0.1), 'bottom')
    estimator = PadPoseEstimator(pad, tracking=False)
    both = estimator.process(far, cam, MOUNTS['bottom'], q_far).pose
    assert both.marker_ids and sorted(both.marker_ids) == [0, 1]
    assert np.linalg.norm(both.position - T_far[:3, 3]) < 0.01
    small_only = estimator.process(near, cam, MOUNTS['bottom'], q_near).pose
    assert small_only.marker_ids == (1,)
    assert np.linalg.norm(small_only.position - T_near[:3, 3]) < 0.005


def test_front_camera_pose_with_strong_distortion(config_dir):
    cam = camera(config_dir, 'front')
    pad = load_pad(config_dir / 'pads' / 'paper_130mm.yaml')
    renderer = PadRenderer(cam, pad, supersample=3)
    # 1.2 m behind the pad, 0.6 m up, pitched down 20 degrees towards it.
    image, T_pad_base, q = drone_frame(renderer, (-1.2, 0.1, 0.6), (0.0, 0.35, -0.1), 'front')
    pose = PadPoseEstimator(pad, tracking=False).process(image, cam, MOUNTS['front'], q).pose
    assert pose is not None
    assert np.linalg.norm(pose.position - T_pad_base[:3, 3]) < 0.01 * np.linalg.norm(T_pad_base[:3, 3])


def test_tracking_gives_the_full_frame_answer(bottom):
    cam, pad, renderer = bottom
    tracked = PadPoseEstimator(pad, tracking=True, track_marker_px=40.0)
    full = PadPoseEstimator(pad, tracking=False)
    for z in np.linspace(0.9, 0.45, 6):
        image, T_pad_base, q = drone_frame(renderer, (-0.03, 0.01, z), (0.01, -0.02, 0.5), 'bottom')
        a = tracked.process(image, cam, MOUNTS['bottom'], q)
        b = full.process(image, cam, MOUNTS['bottom'], q)
        np.testing.assert_allclose(a.pose.position, b.pose.position, atol=0.002)
        np.testing.assert_allclose(a.pose.position, T_pad_base[:3, 3], atol=0.01 * z + 0.002)
    assert tracked.detector.window_runs == 5 and tracked.detector.full_frame_runs == 1


def test_level_pose_is_exact_on_noise_free_rays():
    rng = np.random.default_rng(3)
    obj = np.column_stack([rng.uniform(-0.2, 0.2, (6, 2)), np.zeros(6)])
    R = np.array([[0.0, -1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])  # looking straight down
    t = -R @ np.array([0.1, -0.05, 1.3])
    Xc = obj @ R.T + t
    got = level_pose(obj, Xc[:, :2] / Xc[:, 2:], R[:, 2])
    np.testing.assert_allclose(got[0], R, atol=1e-9)
    np.testing.assert_allclose(got[1], t, atol=1e-9)


def test_up_in_camera_rejects_invalid_quaternions():
    assert up_in_camera((0.0, 0.0, 0.0, 0.0), np.eye(3)) is None
    assert up_in_camera((np.nan, 0.0, 0.0, 1.0), np.eye(3)) is None
    np.testing.assert_allclose(up_in_camera((0.0, 0.0, 0.0, 1.0), MOUNTS['bottom'][:3, :3]), [0, 0, -1], atol=1e-12)


def test_undistort_inverts_projection(config_dir):
    import cv2
    cam = camera(config_dir, 'front')
    pts = np.array([[0.5, 0.3, 1.0], [-0.6, -0.2, 1.0], [0.0, 0.0, 1.0]])
    pixels, _ = cv2.projectPoints(pts, np.zeros(3), np.zeros(3), cam.K, cam.D)
    np.testing.assert_allclose(undistort(pixels.reshape(-1, 2), cam.K, cam.D), pts[:, :2], atol=1e-7)


def test_bottom_camera_with_the_imu_p95_within_1_percent_of_range_and_no_flip(bottom):
    """Frames at 0.3-2.5 m, tilted up to 7 degrees, any heading, the marker anywhere in the (distorted) view, the
    IMU's attitude with 0.2 degrees of noise: the landing's own conditions."""
    cam, pad, _ = bottom
    renderer = PadRenderer(cam, pad, supersample=2)
    rng = np.random.default_rng(5)
    errors, rotations = [], []
    while len(errors) < 100:
        h, tilt, heading = rng.uniform(0.3, 2.5), np.radians(7.0) * rng.uniform(0, 1), rng.uniform(0, 2 * np.pi)
        position = (*(rng.uniform(-0.12, 0.12, 2) * h), h)
        rpy = (tilt * np.cos(heading), tilt * np.sin(heading), rng.uniform(-np.pi, np.pi))
        T_pad_camera = transform(position, rpy) @ MOUNTS['bottom']
        corners = (np.linalg.inv(T_pad_camera) @ np.column_stack([marker_corners(pad.markers[0]), np.ones(4)]).T)[:3]
        pixels = cv2.projectPoints(corners.T, np.zeros(3), np.zeros(3), cam.K, cam.D)[0].reshape(-1, 2)
        if pixels.min() < 3 or pixels[:, 0].max() > cam.width - 4 or pixels[:, 1].max() > cam.height - 4:
            continue  # the whole marker in view
        image, T_pad_base, _ = drone_frame(renderer, position, rpy, 'bottom', rng=rng, noise=2.0, blur=0.5)
        attitude = Rotation.from_rotvec(rng.normal(0.0, np.radians(0.2), 3)).as_matrix() @ T_pad_base[:3, :3]
        result = PadPoseEstimator(pad, tracking=False).process(image, cam, MOUNTS['bottom'],
                                                               quaternion_xyzw(attitude))
        assert result.pose is not None
        errors.append(np.linalg.norm(result.pose.position - T_pad_base[:3, 3]) / np.linalg.norm(T_pad_camera[:3, 3]))
        rotations.append(np.degrees(Rotation.from_matrix(result.pose.rotation @ T_pad_base[:3, :3].T).magnitude()))
    assert np.percentile(errors, 95) < 0.01 and max(rotations) < 10.0


def test_without_the_imu_a_far_markers_mirrored_pose_is_left_out_by_the_drones_tilt(config_dir):
    """The front camera 3 m from the paper's marker, corners with 0.5 px of noise: IPPE's two solutions fit almost
    equally, and the wrong one (the drone on the other side of the pad, tilted far over) won 40 times in 300. A
    flying drone is within max_tilt of level: that candidate is left out."""
    import cv2
    from aruco_pose.frames import invert
    from aruco_pose.pose import SolverConfig, solve
    cam = camera(config_dir, 'front').scaled(2.0)
    marker = load_pad(config_dir / 'pads' / 'paper_130mm.yaml').markers[0]
    obj = marker.corners()
    level_up = MOUNTS['front'][:3, :3].T @ np.array([0.0, 0.0, 1.0])
    rng = np.random.default_rng(0)
    wrong = {False: 0, True: 0}
    for _ in range(300):
        T_pad_camera = transform((-2.7 + rng.normal(0, 0.2), -1.5 + rng.normal(0, 0.2), 0.8),
                                 (rng.normal(0, 0.03), rng.normal(0.05, 0.05), 0.5)) @ MOUNTS['front']
        T_camera_pad = invert(T_pad_camera)
        rvec, _ = cv2.Rodrigues(T_camera_pad[:3, :3])
        pixels, _ = cv2.projectPoints(obj, rvec, T_camera_pad[:3, 3], cam.K, cam.D)
        pixels = pixels.reshape(-1, 2) + rng.normal(0, 0.5, (4, 2))
        for flying in wrong:
            pose = solve(obj, pixels, cam.K, cam.D, SolverConfig(), marker, level_up=level_up if flying else None)
            position = -pose.R.T @ pose.t
            wrong[flying] += np.linalg.norm(position - T_pad_camera[:3, 3]) > 0.5
    assert wrong[False] > 10 and wrong[True] == 0
