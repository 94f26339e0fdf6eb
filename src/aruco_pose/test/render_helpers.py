"""Rendered frames of a pad with their exact pose, for the pose tests (the renderer lives in ardrone_sim)."""
import numpy as np
from ardrone_sim.render import PadRenderer

from aruco_pose.camera import CameraModel
from aruco_pose.frames import BOTTOM_CAMERA_MOUNT, FRONT_CAMERA_MOUNT, quaternion_xyzw, transform

MOUNTS = {'bottom': transform(*BOTTOM_CAMERA_MOUNT), 'front': transform(*FRONT_CAMERA_MOUNT)}


def drone_frame(renderer: PadRenderer, position, rpy, mount: str, rng=None, noise=1.5, blur=0.4):
    """Render what the drone at position/rpy (base_link in landing_pad) sees; returns image, T_pad_base, IMU
    quaternion."""
    T_pad_base = transform(position, rpy)
    image = renderer.render(T_pad_base @ MOUNTS[mount], noise_sigma=noise, blur_sigma=blur,
                            rng=rng or np.random.default_rng(0))
    return image, T_pad_base, quaternion_xyzw(T_pad_base[:3, :3])


def camera(config_dir, name: str) -> CameraModel:
    return CameraModel.from_yaml(config_dir / 'camera' / f'ardrone_{name}.yaml')
