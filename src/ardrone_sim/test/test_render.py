"""The renderer against OpenCV's own projection: marker corners land where cv2.projectPoints puts them."""
from pathlib import Path
from types import SimpleNamespace

import cv2
import numpy as np
import pytest
import yaml

from ardrone_sim.geometry import look_at
from ardrone_sim.render import PadRenderer, marker_corners

CONFIG = next(p / 'config' for p in Path(__file__).resolve().parents if (p / 'config' / 'camera').is_dir())


def _camera(name):
    data = yaml.safe_load((CONFIG / 'camera' / f'ardrone_{name}.yaml').read_text())
    return SimpleNamespace(width=data['image_width'], height=data['image_height'],
                           K=np.array(data['camera_matrix']['data']).reshape(3, 3),
                           D=np.array(data['distortion_coefficients']['data']))


MARKER = SimpleNamespace(id=42, size=0.13, position=(0.03, -0.02), yaw=0.3)
PAD = SimpleNamespace(dictionary='DICT_ARUCO_ORIGINAL', markers=[MARKER])


def _projected(camera, T_pad_camera, marker=MARKER):
    R = T_pad_camera[:3, :3].T
    t = -R @ T_pad_camera[:3, 3]
    pixels, _ = cv2.projectPoints(marker_corners(marker), cv2.Rodrigues(R)[0], t, camera.K, camera.D)
    return pixels.reshape(4, 2)


def _detected(image, dictionary=cv2.aruco.DICT_ARUCO_ORIGINAL):
    params = cv2.aruco.DetectorParameters()
    params.cornerRefinementMethod = cv2.aruco.CORNER_REFINE_SUBPIX
    detector = cv2.aruco.ArucoDetector(cv2.aruco.getPredefinedDictionary(dictionary), params)
    corners, ids, _ = detector.detectMarkers(image)
    return (None, None) if ids is None else (np.asarray(ids).reshape(-1), np.asarray(corners).reshape(-1, 4, 2))


@pytest.mark.parametrize('name', ['bottom', 'front'])
def test_every_pixel_sees_the_floor_point_that_projects_onto_it(name):
    """The exact part: each pixel centre's floor point, projected by OpenCV, lands back on that pixel centre."""
    camera = _camera(name)
    T = look_at((-0.4, 0.3, 0.9), (0.1, 0.0, 0.0), roll=0.3)
    x, y, hits = PadRenderer(camera, PAD, supersample=1).floor_points(T)
    assert hits.mean() > 0.9
    R = T[:3, :3].T
    points = np.column_stack([x[hits], y[hits], np.zeros(hits.sum())])
    pixels, _ = cv2.projectPoints(points, cv2.Rodrigues(R)[0], -R @ T[:3, 3], camera.K, camera.D)
    vv, uu = np.divmod(np.flatnonzero(hits), camera.width)
    # float32 rays: within 1e-4 px, a thousandth of what the detector resolves
    np.testing.assert_allclose(pixels.reshape(-1, 2), np.column_stack([uu, vv]), atol=2e-4)


@pytest.mark.parametrize('name, eye, target, roll', [
    ('bottom', (0.3, -0.4, 1.0), (0.02, 0.01, 0.0), 0.4),
    ('bottom', (0.0, 0.0, 0.5), (0.03, -0.02, 0.0), -1.0),
    ('front', (-0.9, 0.2, 0.7), (0.0, 0.0, 0.0), 0.1),
])
def test_marker_corners_land_where_opencv_projects_them(name, eye, target, roll):
    camera = _camera(name)
    T = look_at(eye, target, roll=roll)
    image = PadRenderer(camera, PAD, supersample=4).render(T)
    ids, corners = _detected(image)
    assert ids is not None and ids.tolist() == [42]
    # What remains is the detector's own sub-pixel error on small, slanted markers.
    np.testing.assert_allclose(corners[0], _projected(camera, T), atol=0.5)


def test_the_pad_is_white_the_border_black_and_the_sky_above_the_horizon():
    camera = _camera('front')
    T = look_at((-2.0, 0.0, 0.5), (0.0, 0.0, 0.5))  # level: the horizon crosses the image
    image = PadRenderer(camera, PAD, supersample=1).render(T)
    assert image[5, camera.width // 2] == 180  # sky
    down = PadRenderer(camera, PAD, supersample=1).render(look_at((0.03, -0.02, 1.0), (0.03, -0.02, 0.0)))
    centre = _projected(camera, look_at((0.03, -0.02, 1.0), (0.03, -0.02, 0.0))).mean(axis=0)
    corner = _projected(camera, look_at((0.03, -0.02, 1.0), (0.03, -0.02, 0.0)))[0]
    inside_border = np.rint(corner + 0.03 * (centre - corner)).astype(int)
    outside = np.rint(corner - 0.1 * (centre - corner)).astype(int)
    assert down[inside_border[1], inside_border[0]] == 30 and down[outside[1], outside[0]] == 225


def test_noise_and_blur_are_seeded_and_bounded():
    camera = _camera('bottom')
    renderer = PadRenderer(camera, PAD, supersample=1)
    T = look_at((0.0, 0.0, 0.8), (0.0, 0.0, 0.0))
    clean = renderer.render(T).astype(float)
    a = renderer.render(T, noise_sigma=3.0, rng=np.random.default_rng(5))
    b = renderer.render(T, noise_sigma=3.0, rng=np.random.default_rng(5))
    np.testing.assert_array_equal(a, b)
    assert 2.5 < np.std(a - clean) < 3.5
    blurred = renderer.render(T, blur_sigma=2.0).astype(float)
    assert np.abs(np.diff(blurred, axis=1)).max() < np.abs(np.diff(clean, axis=1)).max()


def test_a_camera_below_the_floor_is_refused():
    with pytest.raises(ValueError, match='not above the pad plane'):
        PadRenderer(_camera('bottom'), PAD, supersample=1).render(look_at((0.0, 0.0, -0.1), (0.0, 0.0, -1.0)))


def test_multi_marker_pads_of_other_dictionaries():
    markers = [SimpleNamespace(id=0, size=0.16, position=(0.0, 0.0), yaw=0.0),
               SimpleNamespace(id=1, size=0.04, position=(0.0, -0.125), yaw=0.0)]
    pad = SimpleNamespace(dictionary='DICT_APRILTAG_36h11', markers=markers)
    camera = _camera('bottom')
    T = look_at((0.02, -0.05, 0.9), (0.0, -0.05, 0.0), roll=0.2)
    ids, corners = _detected(PadRenderer(camera, pad, supersample=4).render(T), cv2.aruco.DICT_APRILTAG_36h11)
    assert sorted(ids.tolist()) == [0, 1]
    for marker_id, found in zip(ids, corners):
        np.testing.assert_allclose(found, _projected(camera, T, markers[marker_id]), atol=0.5)
