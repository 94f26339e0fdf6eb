"""CameraInfo from the shipped calibrations, at 360p and scaled for the 720p stream."""
from pathlib import Path

import pytest

from ardrone_driver.node import camera_info_from_yaml

CONFIG = next(p / 'config' for p in Path(__file__).resolve().parents if (p / 'config' / 'camera').is_dir())


def test_front_calibration_and_its_720p_scaling():
    info = camera_info_from_yaml(str(CONFIG / 'camera' / 'ardrone_front.yaml'), 'ardrone_front_optical')
    assert (info.width, info.height, info.header.frame_id) == (640, 360, 'ardrone_front_optical')
    assert info.k[0] == pytest.approx(569.883158) and info.d[0] == pytest.approx(-0.5266293)
    hd = camera_info_from_yaml(str(CONFIG / 'camera' / 'ardrone_front.yaml'), 'ardrone_front_optical', 2.0)
    assert (hd.width, hd.height) == (1280, 720)
    assert hd.k[0] == pytest.approx(2 * info.k[0]) and hd.k[2] == pytest.approx(2 * info.k[2] + 0.5)
    assert hd.p[0] == pytest.approx(2 * info.p[0]) and list(hd.d) == list(info.d)
