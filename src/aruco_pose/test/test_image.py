import numpy as np
import pytest

from aruco_pose.image import ImageError, to_gray


def test_rgb_bgr_and_mono_with_row_padding():
    rgb = np.zeros((2, 3, 3), np.uint8)
    rgb[..., 0] = 255  # pure red
    padded = np.zeros((2, 12), np.uint8)
    padded[:, :9] = rgb.reshape(2, 9)
    red_as_rgb = to_gray('rgb8', 3, 2, 12, padded.tobytes())
    red_as_bgr = to_gray('bgr8', 3, 2, 12, padded.tobytes())
    assert red_as_rgb.shape == (2, 3) and red_as_rgb[0, 0] == 76 and red_as_bgr[0, 0] == 29
    mono = to_gray('mono8', 3, 2, 4, bytes(range(8)))
    assert mono.tolist() == [[0, 1, 2], [4, 5, 6]]


@pytest.mark.parametrize('args, reason', [
    (('yuv422', 4, 2, 8, bytes(16)), 'unsupported encoding'),
    (('mono8', 4, 2, 3, bytes(6)), 'step 3 is less than width 4'),
    (('mono8', 4, 2, 4, bytes(7)), 'data length 7 != step 4 x height 2'),
    (('rgb8', 0, 2, 0, b''), 'empty'),
])
def test_malformed_images_say_what_disagrees(args, reason):
    with pytest.raises(ImageError, match=reason):
        to_gray(*args)
