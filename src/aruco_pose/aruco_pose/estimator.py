"""The whole front end for one image: detect the pad's markers, solve the camera pose, and give the drone's pose.

Outputs are in landing_pad: base_link's position and rotation, with a 6x6 covariance over (x, y, z, rotation about the
pad's x, y, z), the order of geometry_msgs/PoseWithCovariance.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .camera import CameraModel
from .detector import Detection, MarkerDetector
from .frames import up_in_base
from .pad import Pad
from .pose import CameraPose, SolverConfig, seen_up, skew, solve


@dataclass(frozen=True)
class DronePose:
    """base_link in landing_pad: position (3,), rotation (3x3), covariance (6x6), and the camera pose it came from."""

    position: np.ndarray
    rotation: np.ndarray
    covariance: np.ndarray
    camera: CameraPose
    marker_ids: tuple[int, ...]


@dataclass
class FrameResult:
    """One image's detection, the drone's pose from it (None without one), and the timings."""
    detection: Detection
    pose: DronePose | None
    stats: dict = field(default_factory=dict)
    tilt: tuple[np.ndarray, float] | None = None  # the world's up in base_link as the image shows it, its sigma (rad)


def up_in_camera(q_xyzw, R_base_camera: np.ndarray) -> np.ndarray | None:
    """World up in the optical frame from an IMU orientation (base_link in a gravity-aligned frame); None if invalid."""
    q = np.asarray(q_xyzw, float)
    norm = np.linalg.norm(q)
    if not np.all(np.isfinite(q)) or abs(norm - 1.0) > 0.05:
        return None
    return R_base_camera.T @ up_in_base(q / norm)


class PadPoseEstimator:
    """Detects the pad in mono8 images and estimates the drone's pose in landing_pad."""

    def __init__(self, pad: Pad, refinement: str = 'edges', tracking: bool = True,
                 solver: SolverConfig = SolverConfig(), **tracking_options):
        self.pad = pad
        self.solver = solver
        self.detector = MarkerDetector(pad.dictionary, refinement, tracking,
                                       wanted_ids=[m.id for m in pad.markers], **tracking_options)
        self._last_R: np.ndarray | None = None
        self.last_up: tuple[np.ndarray, float] | None = None

    def reset(self) -> None:
        """Forget the tracked marker and the last rotation (a new stream)."""
        self.detector.reset()
        self._last_R = None

    def camera_pose(self, gray: np.ndarray, camera: CameraModel, up: np.ndarray | None = None,
                    level_up: np.ndarray | None = None) -> tuple[Detection, CameraPose | None]:
        """Detect and solve the optical frame's pose; up is world up in the optical frame (from the IMU) or None,
        level_up the same for a level drone (what a pose without the IMU may not tilt far from)."""
        detection = self.detector.detect(gray, camera.K, camera.D)
        if not len(detection):
            return detection, None
        markers = [self.pad.marker(int(i)) for i in detection.ids]
        obj = np.vstack([m.corners() for m in markers])
        pixels = detection.corners.reshape(-1, 2)
        lone = markers[0] if len(markers) == 1 else None
        pose = solve(obj, pixels, camera.K, camera.D, self.solver, lone, up, self._last_R, level_up)
        self._last_R = None if pose is None else pose.R
        self.last_up = None if pose is None else seen_up(pose, obj, pixels, camera.K, camera.D, self.solver,
                                                         up is not None)
        return detection, pose

    def process(self, gray: np.ndarray, camera: CameraModel, T_base_camera: np.ndarray,
                q_imu=None, flying: bool = True) -> FrameResult:
        """Drone pose from one image; T_base_camera is the optical frame in base_link, q_imu the IMU orientation.
        Flying, a pose without the IMU may not tilt the drone beyond the solver's max_tilt (a camera in a hand is
        not a drone: detect_folder passes False)."""
        up = None if q_imu is None else up_in_camera(q_imu, T_base_camera[:3, :3])
        level_up = T_base_camera[:3, :3].T @ np.array([0.0, 0.0, 1.0]) if flying else None
        detection, cam = self.camera_pose(gray, camera, up, level_up)
        if cam is None:
            return FrameResult(detection, None)
        seen, sigma = self.last_up
        return FrameResult(detection, drone_pose(cam, T_base_camera, tuple(int(i) for i in detection.ids)),
                           tilt=(T_base_camera[:3, :3] @ seen, sigma))


def drone_pose(cam: CameraPose, T_base_camera: np.ndarray, ids: tuple[int, ...]) -> DronePose:
    """base_link in landing_pad from the optical frame's pose, with the covariance carried through."""
    R_cb = T_base_camera[:3, :3].T  # base -> optical rotation
    base_in_camera = -R_cb @ T_base_camera[:3, 3]
    v = base_in_camera - cam.t
    position = cam.R.T @ v
    rotation = cam.R.T @ R_cb
    J = np.zeros((6, 6))
    J[:3, :3] = cam.R.T @ skew(v)
    J[:3, 3:] = -cam.R.T
    J[3:, :3] = -cam.R.T
    covariance = J @ cam.cov @ J.T
    return DronePose(position, rotation, 0.5 * (covariance + covariance.T), cam, ids)
