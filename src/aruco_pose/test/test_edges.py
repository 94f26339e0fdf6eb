"""The edge-fit refinement against the exact corners of rendered markers, beside OpenCV's own refinements."""
import cv2
import numpy as np
import pytest
from ardrone_sim.geometry import look_at
from ardrone_sim.render import PadRenderer
from render_helpers import camera

from aruco_pose.detector import MarkerDetector
from aruco_pose.edges import refine_edges
from aruco_pose.frames import invert
from aruco_pose.pad import load_pad


def _truth(cam, pad, T_pad_camera):
    T = invert(T_pad_camera)
    return cv2.projectPoints(pad.markers[0].corners(), cv2.Rodrigues(T[:3, :3])[0], T[:3, 3], cam.K,
                             cam.D)[0].reshape(4, 2)


@pytest.fixture(scope='module')
def views(config_dir):
    pad = load_pad(config_dir / 'pads' / 'paper_130mm.yaml')
    out = []
    for name, eye, target in (('bottom', (0.3, -0.4, 1.0), (0.02, 0.01, 0.0)),
                              ('bottom', (0.05, 0.0, 0.45), (0.0, 0.0, 0.0)),
                              ('front', (-1.0, 0.3, 0.7), (0.0, 0.0, 0.0))):
        cam = camera(config_dir, name)
        T = look_at(eye, target, roll=0.3)
        image = PadRenderer(cam, pad, supersample=4).render(T, noise_sigma=1.0, blur_sigma=0.6,
                                                            rng=np.random.default_rng(1))
        out.append((cam, image, _truth(cam, pad, T)))
    return pad, out


def test_edge_fit_is_within_a_tenth_of_a_pixel_and_beats_cornersubpix(views):
    pad, frames = views
    errors = {'edges': [], 'subpix': []}
    for cam, image, truth in frames:
        for refinement in errors:
            found = MarkerDetector(pad.dictionary, refinement, tracking=False).detect(image, cam.K, cam.D)
            assert found.ids.tolist() == [42]
            errors[refinement].append(np.abs(found.corners[0] - truth).max())
    assert max(errors['edges']) < 0.1
    assert np.mean(errors['edges']) < 0.5 * np.mean(errors['subpix'])


def test_coarse_corners_two_pixels_off_are_pulled_back(views):
    pad, frames = views
    cam, image, truth = frames[0]
    coarse = truth + np.random.default_rng(2).uniform(-2.0, 2.0, truth.shape)
    refined, fitted = refine_edges(image, coarse[None], 7, cam.K, cam.D)
    refined = refined[0]
    assert fitted.all()
    assert np.abs(refined - truth).max() < 0.1


def test_a_quad_with_no_edges_keeps_its_corners():
    flat = np.full((100, 100), 128, np.uint8)
    quad = np.array([[[30.0, 30.0], [70.0, 30.0], [70.0, 70.0], [30.0, 70.0]]])
    corners, fitted = refine_edges(flat, quad, 7)
    np.testing.assert_array_equal(corners, quad)
    assert not fitted.any()
