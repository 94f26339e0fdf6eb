"""Never lose a marker that OpenCV finds: on the real photos (the ArUco tutorial's, three outdoor AprilTag scenes) and
on rendered frames of a multi-marker pad, every marker a plain ArucoDetector (same dictionary, minDistanceToBorder 0,
SUBPIX) finds is among those aruco_pose reports; and on the AprilTag photos the corners agree with the AprilTag
library's own detections (test/fixtures/aruco/README.md: its pixel centres are at +0.5)."""
from pathlib import Path

import cv2
import numpy as np
import pytest
from ardrone_sim.render import PadRenderer

from aruco_pose.detector import MarkerDetector, detector_parameters
from aruco_pose.pad import dictionary_by_name, load_pad
from render_helpers import camera, drone_frame

APRILTAG_PHOTOS = ['33369213973_9d9bb4cc96_c', '34085369442_304b6bafd9_c', '34139872896_defdb2f8d9_c']


def _opencv(gray: np.ndarray, dictionary: str) -> list[tuple[int, np.ndarray]]:
    corners, ids, _ = cv2.aruco.ArucoDetector(dictionary_by_name(dictionary),
                                              detector_parameters('subpix')).detectMarkers(gray)
    ids = [] if ids is None else np.asarray(ids).reshape(-1).tolist()
    return [(i, np.asarray(c, float).reshape(4, 2)) for i, c in zip(ids, corners)]


def _missing(gray: np.ndarray, dictionary: str) -> list:
    """OpenCV's markers that aruco_pose (edges, the default) does not report: none of the same id within 3 px."""
    ours = MarkerDetector(dictionary, 'edges', tracking=False).detect(gray)
    return [(i, q.mean(axis=0).round(1).tolist()) for i, q in _opencv(gray, dictionary)
            if not any(j == i and np.abs(p.mean(axis=0) - q.mean(axis=0)).max() < 3.0
                       for j, p in zip(ours.ids, ours.corners))]


def _apriltag_truth(path: Path) -> list[np.ndarray]:
    """The library's corners, moved to OpenCV's pixel convention; a line: `id, (x y) (x y) (x y) (x y)`."""
    quads = []
    for line in path.read_text().splitlines():
        numbers = [float(v) for v in line.replace('(', ' ').replace(')', ' ').replace(',', ' ').split()[1:]]
        quads.append(np.array(numbers).reshape(4, 2))
    return quads


def _nearest(truth: np.ndarray, quads) -> np.ndarray | None:
    """The detected quad that matches truth best over the corner orders of either library, within 3 px."""
    candidates = [np.roll(q[::-1] if flip else q, shift, axis=0) for q in quads for flip in (False, True)
                  for shift in range(4)]
    best = min(candidates, key=lambda q: np.abs(q - truth).max(), default=None)
    return best if best is not None and np.abs(best - truth).max() < 3.0 else None


def test_the_tutorial_photo_loses_nothing(fixtures_dir):
    gray = cv2.imread(str(fixtures_dir / 'aruco' / 'singlemarkersoriginal.jpg'), cv2.IMREAD_GRAYSCALE)
    assert len(_opencv(gray, 'DICT_6X6_250')) == 6 and _missing(gray, 'DICT_6X6_250') == []


@pytest.mark.parametrize('name', APRILTAG_PHOTOS)
def test_outdoor_apriltag_photos_lose_nothing_and_match_the_apriltag_corners(fixtures_dir, name):
    gray = cv2.imread(str(fixtures_dir / 'aruco' / 'apriltag' / f'{name}.jpg'), cv2.IMREAD_GRAYSCALE)
    assert gray is not None and gray.shape == (533, 799)
    assert len(_opencv(gray, 'DICT_APRILTAG_36h11')) >= 13 and _missing(gray, 'DICT_APRILTAG_36h11') == []
    ours = MarkerDetector('DICT_APRILTAG_36h11', 'edges', tracking=False).detect(gray)
    assert set(ours.ids.tolist()) == {0}
    errors, matched, judged = [], 0, 0
    for raw in _apriltag_truth(fixtures_dir / 'aruco' / 'apriltag' / f'{name}.txt'):
        truth = raw - 0.5
        found = _nearest(truth, ours.corners)
        matched += found is not None
        side = np.linalg.norm(truth[1] - truth[0])
        subpixel = bool((np.abs(raw % 1.0) > 1e-6).all())  # whole numbers: clamped by the library, not measured
        clear = truth.min() > side and truth[:, 0].max() < gray.shape[1] - side and truth[:, 1].max() < gray.shape[0] - side
        if found is not None and subpixel:
            errors.append(np.linalg.norm(found - truth, axis=1))
            judged += clear
            if clear:  # a marker within a side of the image edge has no margin to fit its outer edge across
                assert np.linalg.norm(found - truth, axis=1).max() < 1.0, (truth.round(1).tolist(), found.round(2))
    errors = np.concatenate(errors)
    assert matched >= 8 and judged >= 7 and np.median(errors) < 0.5


@pytest.mark.parametrize('position, rpy', [((0.05, -0.02, 0.8), (0.05, -0.03, 0.3)), ((0.3, 0.2, 1.4), (0.1, 0.0, 2.0)),
                                           ((0.01, -0.13, 0.3), (0.0, 0.04, -0.7)), ((0.0, 0.0, 0.6), (0.0, 0.0, 0.0))])
def test_rendered_frames_of_a_multi_marker_pad_lose_nothing(config_dir, position, rpy):
    pad = load_pad(config_dir / 'pads' / 'multisize_apriltag.yaml')
    renderer = PadRenderer(camera(config_dir, 'bottom'), pad, supersample=2)
    image, _, _ = drone_frame(renderer, position, rpy, 'bottom', rng=np.random.default_rng(3), noise=2.0)
    assert _opencv(image, pad.dictionary) and _missing(image, pad.dictionary) == []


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
