"""How low the bottom camera keeps the paper's 130 mm marker, as the README and the controller's cut-off height say:
rendered frames with the indoor camera (motion blur, noise) through H.264 at the indoor bitrate, detected by
aruco_pose. Held with the pad in the middle of the image (the controller's view_ahead) it is found in every frame at
0.31 m and lost by 0.25 m; held right under the camera it is lost by 0.30 m."""
from types import SimpleNamespace

import av
import numpy as np
import pytest
import yaml
from ardrone_sim.scene import CameraScene, load_camera, load_pad
from aruco_pose.detector import MarkerDetector

from conftest import WORKSPACE

CONTROLLER = yaml.safe_load((WORKSPACE / 'config' / 'landing.yaml').read_text())['landing_controller'][
    'ros__parameters']
VIEW_AHEAD, CUTOFF = CONTROLLER['view_ahead'], CONTROLLER['cutoff_height']


def _detected(height: float, ahead: float, frames: int = 20) -> int:
    config = WORKSPACE / 'config'
    scene = CameraScene(load_pad(config / 'pads' / 'paper_130mm.yaml'), load_camera(config / 'camera' /
                        'ardrone_front.yaml'), load_camera(config / 'camera' / 'ardrone_bottom.yaml'), noise=3.0,
                        exposure=0.012, seed=1)
    detector = MarkerDetector('DICT_ARUCO_ORIGINAL', 'edges', tracking=False)
    encoder = av.CodecContext.create('libx264', 'w')
    encoder.width, encoder.height, encoder.pix_fmt, encoder.framerate = 640, 360, 'yuv420p', 15
    encoder.options = {'preset': 'ultrafast', 'tune': 'zerolatency', 'g': '15', 'bframes': '0'}
    encoder.bit_rate = 1_500_000
    decoder = av.CodecContext.create('h264', 'r')
    found = 0
    for k in range(frames):  # a hover that wobbles by half a centimetre and a little tilt
        state = SimpleNamespace(position=np.array([-ahead * height + 0.005 * np.sin(k), 0.005 * np.cos(k),
                                                   height - 0.05]), velocity=np.array([0.03, 0.02, -0.1]),
                                phi=0.01 * np.sin(k), theta=0.01 * np.cos(k), psi=0.0, phi_rate=0.03,
                                theta_rate=0.03, yaw_rate=0.0)
        for packet in encoder.encode(av.VideoFrame.from_ndarray(scene(1, state), format='rgb24')):
            for frame in decoder.decode(packet):
                found += len(detector.detect(frame.to_ndarray(format='gray')).ids) > 0
    return found


@pytest.mark.parametrize('height, ahead, low, high', [
    (CUTOFF, VIEW_AHEAD, 19, 20),  # the cut-off height: every frame (the encoder holds the last one back)
    (0.31, VIEW_AHEAD, 19, 20),
    (0.25, VIEW_AHEAD, 0, 2),
    (0.30, 0.0, 0, 2),
])
def test_the_bottom_camera_keeps_the_marker_down_to_the_cut_off_height(height, ahead, low, high):
    assert low <= _detected(height, ahead) <= high
