"""Never lose a marker that OpenCV finds: on the real photos (the ArUco tutorial's, three outdoor AprilTag scenes) and
on rendered frames of a multi-marker pad, every marker a plain ArucoDetector (same dictionary, minDistanceToBorder 0,
SUBPIX) finds is among those aruco_pose reports; and on the AprilTag photos the corners agree with the AprilTag
library's own detections (test/fixtures/aruco/README.md: its pixel centres are at +0.5)."""
import cv2
import numpy as np
import pytest
from ardrone_sim.render import PadRenderer

from aruco_pose.compare import corner_errors, missing, opencv_markers, read_apriltag_corners
from aruco_pose.detector import MarkerDetector
from aruco_pose.pad import dictionary_by_name, load_pad
from render_helpers import camera, drone_frame

APRILTAG_PHOTOS = ['33369213973_9d9bb4cc96_c', '34085369442_304b6bafd9_c', '34139872896_defdb2f8d9_c']


def _missing(gray: np.ndarray, dictionary: str) -> list:
    """OpenCV's markers that aruco_pose (edges, the default) does not report."""
    reference = opencv_markers(gray, dictionary)
    ours = MarkerDetector(dictionary, 'edges', tracking=False).detect(gray)
    return [(int(reference.ids[k]), reference.corners[k].mean(axis=0).round(1).tolist())
            for k in missing(reference, ours)]


def test_the_tutorial_photo_loses_nothing(fixtures_dir):
    gray = cv2.imread(str(fixtures_dir / 'aruco' / 'singlemarkersoriginal.jpg'), cv2.IMREAD_GRAYSCALE)
    assert len(opencv_markers(gray, 'DICT_6X6_250')) == 6 and _missing(gray, 'DICT_6X6_250') == []


@pytest.mark.parametrize('name', APRILTAG_PHOTOS)
def test_outdoor_apriltag_photos_lose_nothing_and_match_the_apriltag_corners(fixtures_dir, name):
    gray = cv2.imread(str(fixtures_dir / 'aruco' / 'apriltag' / f'{name}.jpg'), cv2.IMREAD_GRAYSCALE)
    assert gray is not None and gray.shape == (533, 799)
    assert len(opencv_markers(gray, 'DICT_APRILTAG_36h11')) >= 13 and _missing(gray, 'DICT_APRILTAG_36h11') == []
    ours = MarkerDetector('DICT_APRILTAG_36h11', 'edges', tracking=False).detect(gray)
    assert set(ours.ids.tolist()) == {0}
    errors = corner_errors(read_apriltag_corners(fixtures_dir / 'aruco' / 'apriltag' / f'{name}.txt'), ours.corners,
                           gray.shape)
    assert errors['matched'] >= 8 and len(errors['clear']) >= 28
    assert np.median(errors['all']) < 0.5 and errors['clear'].max() < 1.0


@pytest.mark.parametrize('position, rpy', [((0.05, -0.02, 0.8), (0.05, -0.03, 0.3)), ((0.3, 0.2, 1.4), (0.1, 0.0, 2.0)),
                                           ((0.01, -0.13, 0.3), (0.0, 0.04, -0.7)), ((0.0, 0.0, 0.6), (0.0, 0.0, 0.0))])
def test_rendered_frames_of_a_multi_marker_pad_lose_nothing(config_dir, position, rpy):
    pad = load_pad(config_dir / 'pads' / 'multisize_apriltag.yaml')
    renderer = PadRenderer(camera(config_dir, 'bottom'), pad, supersample=2)
    image, _, _ = drone_frame(renderer, position, rpy, 'bottom', rng=np.random.default_rng(3), noise=2.0)
    assert len(opencv_markers(image, pad.dictionary)) and _missing(image, pad.dictionary) == []


def test_a_marker_the_edge_fit_cannot_fit_gets_subpix_not_its_unrefined_corners():
    """A faint marker (a step of 18 grey levels, under what the edge fit takes for an edge) that OpenCV still finds."""
    dictionary = dictionary_by_name('DICT_4X4_50')
    marker = cv2.aruco.generateImageMarker(dictionary, 7, 60)
    image = np.full((200, 200), 138, np.uint8)  # a white margin all round
    image[70:130, 70:130] = np.where(marker > 0, 138, 120).astype(np.uint8)
    image = cv2.GaussianBlur(image, (0, 0), 0.8)
    detector = MarkerDetector('DICT_4X4_50', 'edges', tracking=False)
    found = detector.detect(image)
    assert found.ids.tolist() == [7] and detector.edge_fallbacks == 1
    assert not np.all(np.abs(found.corners % 1.0 - 0.5) < 1e-9)  # refined, not OpenCV's whole-pixel x.5 corners
    np.testing.assert_allclose(np.sort(found.corners[0], axis=0), [[69.5, 69.5], [69.5, 69.5], [129.5, 129.5],
                                                                   [129.5, 129.5]], atol=1.0)
