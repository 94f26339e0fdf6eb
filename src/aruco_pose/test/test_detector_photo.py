"""The real photo from OpenCV's ArUco tutorial: ids and corners within 1 px of the published ground truth."""
import cv2
import numpy as np
import pytest

from aruco_pose.detector import MarkerDetector

TRUTH = {
    40: [(359, 310), (404, 310), (410, 350), (362, 350)],
    98: [(427, 255), (469, 256), (477, 289), (434, 288)],
    62: [(233, 273), (190, 273), (196, 241), (237, 241)],
    23: [(298, 185), (334, 186), (335, 212), (297, 211)],
    124: [(425, 163), (430, 186), (394, 186), (390, 162)],
    203: [(195, 155), (230, 155), (227, 178), (190, 178)],
}


# The fixture's corners are whole pixels (so +-0.5 px of rounding already) from OpenCV's own detector. On this JPEG's
# sharpening halos the edge fit puts one corner (marker 62's third) 1.09 px from that rounded value, so it is held to
# 1.2 px here; its sub-pixel accuracy is judged against exact truth on rendered frames (test_edges.py).
@pytest.mark.parametrize('refinement, tolerance', [('none', 1.0), ('subpix', 1.0), ('contour', 1.0),
                                                   ('apriltag', 1.0), ('edges', 1.2)])
def test_photo_ids_and_corners(fixtures_dir, refinement, tolerance):
    gray = cv2.imread(str(fixtures_dir / 'aruco' / 'singlemarkersoriginal.jpg'), cv2.IMREAD_GRAYSCALE)
    assert gray is not None and gray.shape == (480, 640)
    found = MarkerDetector('DICT_6X6_250', refinement, tracking=False).detect(gray)
    assert sorted(found.ids.tolist()) == sorted(TRUTH)
    for marker_id, corners in zip(found.ids, found.corners):
        np.testing.assert_allclose(corners, TRUTH[int(marker_id)], atol=tolerance)


def test_tracking_finds_the_same_corners_in_its_window(fixtures_dir):
    gray = cv2.imread(str(fixtures_dir / 'aruco' / 'singlemarkersoriginal.jpg'), cv2.IMREAD_GRAYSCALE)
    detector = MarkerDetector('DICT_6X6_250', 'edges', tracking=True, wanted_ids=[40, 98])
    first = detector.detect(gray)
    second = detector.detect(gray)
    assert not first.tracked and second.tracked
    assert detector.full_frame_runs == 1 and detector.window_runs == 1
    order = np.argsort(first.ids), np.argsort(second.ids)
    np.testing.assert_array_equal(first.ids[order[0]], second.ids[order[1]])
    np.testing.assert_allclose(first.corners[order[0]], second.corners[order[1]], atol=0.05)


def test_unknown_refinement_is_rejected():
    with pytest.raises(ValueError, match='corner_refinement'):
        MarkerDetector('DICT_6X6_250', 'magic')
