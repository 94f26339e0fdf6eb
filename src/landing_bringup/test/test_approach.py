import numpy as np
from pathlib import Path

from aruco_pose.camera import CameraModel
from aruco_pose.pad import load_pad

from landing_bringup.approach import MOUNTS, approach_frames, marker_visible

CONFIG = next(p / 'config' for p in Path(__file__).resolve().parents if (p / 'config' / 'pads').is_dir())


def test_frames_go_front_then_bottom_and_end_low_over_the_pad():
    frames = approach_frames(rate=10.0, front_seconds=2.0, bottom_seconds=1.0)
    assert [f.camera for f in frames] == ['front'] * 20 + ['bottom'] * 10
    np.testing.assert_allclose(frames[0].T_pad_base[:3, 3], [-2.3, -1.5, 0.75])
    np.testing.assert_allclose(frames[-1].T_pad_base[:3, 3], [-0.015, 0.0, 0.32])
    assert np.all(np.diff([f.time for f in frames]) > 0)


def test_visibility_follows_the_geometry():
    pad = load_pad(CONFIG / 'pads' / 'paper_130mm.yaml')
    bottom = CameraModel.from_yaml(CONFIG / 'camera' / 'ardrone_bottom.yaml')
    above = np.eye(4)
    above[:3, 3] = (-0.05, 0.0, 0.8)
    assert marker_visible(bottom, pad, above @ MOUNTS['bottom'])
    aside = above.copy()
    aside[:3, 3] = (0.0, 1.5, 0.8)
    assert not marker_visible(bottom, pad, aside @ MOUNTS['bottom'])
