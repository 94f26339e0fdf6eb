"""CameraInfo from the shipped calibrations, at 360p and scaled for the 720p stream."""
from pathlib import Path

import pytest

from ardrone_driver.messages import camera_info_from_yaml

CONFIG = next(p / 'config' for p in Path(__file__).resolve().parents if (p / 'config' / 'camera').is_dir())


def test_front_calibration_and_its_720p_scaling():
    info = camera_info_from_yaml(str(CONFIG / 'camera' / 'ardrone_front.yaml'), 'ardrone_front_optical')
    assert (info.width, info.height, info.header.frame_id) == (640, 360, 'ardrone_front_optical')
    assert info.k[0] == pytest.approx(569.883158) and info.d[0] == pytest.approx(-0.5266293)
    hd = camera_info_from_yaml(str(CONFIG / 'camera' / 'ardrone_front.yaml'), 'ardrone_front_optical', 2.0)
    assert (hd.width, hd.height) == (1280, 720)
    assert hd.k[0] == pytest.approx(2 * info.k[0]) and hd.k[2] == pytest.approx(2 * info.k[2] + 0.5)
    assert hd.p[0] == pytest.approx(2 * info.p[0]) and list(hd.d) == list(info.d)


@pytest.mark.parametrize('name, fx, fy, cx, cy', [('front', 569.88, 568.01, 331.40, 135.88),
                                                  ('bottom', 700.49, 701.65, 319.51, 218.74)])
def test_shipped_calibrations_are_ardrone_autonomys(name, fx, fy, cx, cy):
    """The values test/fixtures/ardrone/README.md gives for ardrone_autonomy's calibrations."""
    info = camera_info_from_yaml(str(CONFIG / 'camera' / f'ardrone_{name}.yaml'), f'ardrone_{name}_optical')
    assert (info.width, info.height) == (640, 360)
    assert [info.k[0], info.k[4], info.k[2], info.k[5]] == pytest.approx([fx, fy, cx, cy], abs=0.005)


def test_each_image_gets_the_camera_info_of_its_own_size():
    """A 720p-configured front camera still sends its first frames at 360p: their camera_info is the 360p one."""
    from ardrone_driver.messages import camera_info_for_image
    path = str(CONFIG / 'camera' / 'ardrone_front.yaml')
    for width, height in ((640, 360), (1280, 720)):
        info = camera_info_for_image(path, 'ardrone_front_optical', width, height)
        expected = camera_info_from_yaml(path, 'ardrone_front_optical', width / 640)
        assert (info.width, info.height) == (width, height) and list(info.k) == list(expected.k)
    with pytest.raises(ValueError, match='640x360 does not fit an image of 640x480'):
        camera_info_for_image(path, 'ardrone_front_optical', 640, 480)
