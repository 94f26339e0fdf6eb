"""Camera pose from the pad corners seen in one image, with the square's two-fold ambiguity resolved.

Conventions: a pose (R, t) maps landing_pad points into the camera's optical frame, X_c = R X_pad + t.

Without attitude, candidates come from cv2.solvePnPGeneric (IPPE_SQUARE for a lone marker, IPPE for several); the one
with clearly lower reprojection error wins, else the one closest to the last pose. With the drone's roll and pitch the
world's up direction in the camera is known, and the pose follows in closed form: rays turned level meet the floor in a
2-D similarity of the pad points (scale = height, rotation = yaw), solved by linear least squares. Either start is then
refined by Gauss-Newton on the reprojection error (in pixels, undistorted), with the attitude as a prior when given. The
inverse of the final normal matrix is the covariance, with the pixel noise taken as the larger of the configured corner
noise and the residual RMS, so it grows with range and with bad fits.
"""
from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from .pad import PadMarker

_UNDISTORT = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 50, 1e-10)


@dataclass(frozen=True)
class CameraPose:
    """R, t: landing_pad -> optical frame. cov: 6x6 over (rotation perturbation w, translation t) in the optical
    frame."""

    R: np.ndarray
    t: np.ndarray
    cov: np.ndarray
    rms_px: float
    ambiguous: bool


@dataclass(frozen=True)
class SolverConfig:
    """corner_sigma_px: corner noise floor; tilt_sigma: attitude prior (rad); ambiguity_ratio: IPPE error ratio;
    max_tilt: without the IMU, the most a candidate may tilt the drone from level (rad: the AR.Drone flies within
    0.52, and the mirrored solution of a far marker tilts it far more)."""

    corner_sigma_px: float = 0.3
    tilt_sigma: float = 0.01
    ambiguity_ratio: float = 1.5
    iterations: int = 1
    max_tilt: float = 0.7


def skew(v: np.ndarray) -> np.ndarray:
    """The cross-product matrix of v."""
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def _skews(v: np.ndarray) -> np.ndarray:
    """skew() of each row of v (N, 3) -> (N, 3, 3)."""
    S = np.zeros((len(v), 3, 3))
    S[:, 0, 1], S[:, 0, 2] = -v[:, 2], v[:, 1]
    S[:, 1, 0], S[:, 1, 2] = v[:, 2], -v[:, 0]
    S[:, 2, 0], S[:, 2, 1] = -v[:, 1], v[:, 0]
    return S


def exp_so3(w: np.ndarray) -> np.ndarray:
    """The rotation matrix of the rotation vector w."""
    return cv2.Rodrigues(np.asarray(w, float).reshape(3, 1))[0]


def undistort(pixels: np.ndarray, K: np.ndarray, D: np.ndarray) -> np.ndarray:
    """Normalised image coordinates (N, 2) of distorted pixels (N, 2), iterated to convergence."""
    pts = np.asarray(pixels, np.float64).reshape(-1, 1, 2)
    return cv2.undistortPoints(pts, K, D, criteria=_UNDISTORT).reshape(-1, 2)


def level_pose(obj: np.ndarray, norm: np.ndarray, up: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """Closed-form pose from planar pad points obj (N, 3, z = 0), their normalised image points and up in the camera."""
    z = up / np.linalg.norm(up)
    x = np.array([1.0, 0.0, 0.0]) - z[0] * z
    if np.linalg.norm(x) < 1e-6:
        x = np.array([0.0, 1.0, 0.0]) - z[1] * z
    x /= np.linalg.norm(x)
    y = np.array([z[1] * x[2] - z[2] * x[1], z[2] * x[0] - z[0] * x[2], z[0] * x[1] - z[1] * x[0]])
    L = np.array([x, y, z])  # optical -> level frame (z up, yaw arbitrary)
    rays = norm @ L[:, :2].T + L[:, 2]
    if np.any(rays[:, 2] >= -1e-9):
        return None  # a ray that does not go down cannot meet the floor
    # Level-frame floor points at unit height, as complex numbers: pad = w * q + c, with w = height * e^(i yaw).
    q = -(rays[:, 0] + 1j * rays[:, 1]) / rays[:, 2]
    pad = obj[:, 0] + 1j * obj[:, 1]
    qc, pc = q - q.mean(), pad - pad.mean()
    w = np.vdot(qc, pc) / np.vdot(qc, qc).real
    c = pad.mean() - w * q.mean()
    height = abs(w)
    cos, sin = w.real / height, w.imag / height
    R_pad_cam = np.array([[cos, -sin, 0.0], [sin, cos, 0.0], [0.0, 0.0, 1.0]]) @ L
    R = R_pad_cam.T
    return R, -R @ np.array([c.real, c.imag, height])


def ippe_candidates(obj: np.ndarray, pixels: np.ndarray, K: np.ndarray, D: np.ndarray,
                    lone_marker: PadMarker | None) -> list[tuple[np.ndarray, np.ndarray, float]]:
    """IPPE solutions (R, t, reprojection RMS), best first; IPPE_SQUARE on marker-local corners for a lone marker."""
    if lone_marker is None:
        n, rvecs, tvecs, errs = cv2.solvePnPGeneric(obj, pixels, K, D, flags=cv2.SOLVEPNP_IPPE)
    else:
        h = lone_marker.size / 2.0
        local = np.array([[-h, h, 0.0], [h, h, 0.0], [h, -h, 0.0], [-h, -h, 0.0]])
        n, rvecs, tvecs, errs = cv2.solvePnPGeneric(local, pixels, K, D, flags=cv2.SOLVEPNP_IPPE_SQUARE)
        c, s = np.cos(lone_marker.yaw), np.sin(lone_marker.yaw)
        Rz = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        centre = np.array([*lone_marker.position, 0.0])
    out = []
    for rvec, tvec, err in zip(rvecs[:n], tvecs[:n], np.asarray(errs).reshape(-1)[:n]):
        R, t = cv2.Rodrigues(rvec)[0], np.asarray(tvec, float).reshape(3)
        if lone_marker is not None:  # marker frame -> pad frame: X_marker = Rz^T (X_pad - centre)
            R = R @ Rz.T
            t = t - R @ centre
        out.append((R, t, float(err)))
    return sorted(out, key=lambda c: c[2])


def refine(R: np.ndarray, t: np.ndarray, obj: np.ndarray, norm: np.ndarray, focal: float, config: SolverConfig,
           up: np.ndarray | None) -> CameraPose:
    """Gauss-Newton on pixel reprojection error (plus the attitude prior when up is given); covariance from J^T J."""
    n = len(obj)
    px = config.corner_sigma_px
    for _ in range(config.iterations):
        r, J = _residuals(R, t, obj, norm, focal, config, up, px)
        H = J.T @ J
        step = np.linalg.solve(H + 1e-12 * np.trace(H) * np.eye(6), -J.T @ r)
        R = exp_so3(step[:3]) @ R
        t = t + step[3:]
    r, J = _residuals(R, t, obj, norm, focal, config, up, px)
    rms = px * float(np.sqrt(np.mean(r[:2 * n] ** 2)))
    J[:2 * n] *= px / max(px, rms)  # pixel noise: the larger of the configured floor and what the fit left
    cov = np.linalg.inv(J.T @ J)
    return CameraPose(R, t, cov, rms, False)


def _residuals(R, t, obj, norm, focal, config, up, sigma_px):
    """Stacked residuals and Jacobian w.r.t. (w, dt), for R <- exp(w) R, t <- t + dt."""
    Xr = obj @ R.T
    Xc = Xr + t
    z = Xc[:, 2]
    proj = Xc[:, :2] / z[:, None]
    res = ((proj - norm) * (focal / sigma_px)).reshape(-1)
    n = len(obj)
    dproj = np.zeros((n, 2, 3))
    dproj[:, 0, 0] = 1.0 / z
    dproj[:, 1, 1] = 1.0 / z
    dproj[:, :, 2] = -proj / z[:, None]
    dX_dw = -_skews(Xr)
    J = np.concatenate([dproj @ dX_dw, dproj], axis=2).reshape(2 * n, 6) * (focal / sigma_px)
    if up is None:
        return res, J
    normal = R[:, 2]
    res_up = (normal - up) / config.tilt_sigma
    J_up = np.hstack([-skew(normal), np.zeros((3, 3))]) / config.tilt_sigma
    return np.concatenate([res, res_up]), np.vstack([J, J_up])


def solve(obj: np.ndarray, pixels: np.ndarray, K: np.ndarray, D: np.ndarray, config: SolverConfig,
          lone_marker: PadMarker | None = None, up: np.ndarray | None = None,
          last_R: np.ndarray | None = None, level_up: np.ndarray | None = None) -> CameraPose | None:
    """Pose of the camera from pad points obj (N, 3) seen at pixels (N, 2); None when no pose fits. Without up
    (the IMU's), level_up (world up in the optical frame of a level drone) leaves out the candidates that would
    tilt the drone beyond max_tilt."""
    norm = undistort(pixels, K, D)
    focal = float(np.sqrt(K[0, 0] * K[1, 1]))
    ambiguous = False
    if up is not None:
        start = level_pose(obj, norm, up)
        if start is None:
            return None
        R, t = start
    else:
        candidates = ippe_candidates(obj, pixels, K, D, lone_marker)
        if level_up is not None:
            candidates = [c for c in candidates if _angle_between(c[0][:, 2], level_up) <= config.max_tilt]
        if not candidates:
            return None
        R, t, err = candidates[0]
        if len(candidates) > 1 and candidates[1][2] < config.ambiguity_ratio * max(err, 1e-9):
            ambiguous = True
            if last_R is not None:
                R, t, _ = min(candidates[:2], key=lambda c: _angle(c[0], last_R))
    pose = refine(R, t, obj, norm, focal, config, up)
    if np.any((obj @ pose.R.T + pose.t)[:, 2] <= 0.0):
        return None
    return CameraPose(pose.R, pose.t, pose.cov, pose.rms_px, ambiguous)


def _angle_between(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.arccos(np.clip(a @ b / (np.linalg.norm(a) * np.linalg.norm(b)), -1.0, 1.0)))


def _angle(Ra: np.ndarray, Rb: np.ndarray) -> float:
    return float(np.arccos(np.clip((np.trace(Ra @ Rb.T) - 1.0) / 2.0, -1.0, 1.0)))


def seen_up(pose: CameraPose, obj: np.ndarray, pixels: np.ndarray, K: np.ndarray, D: np.ndarray,
            config: SolverConfig, with_imu: bool) -> tuple[np.ndarray, float]:
    """The world's up in the optical frame as the image alone shows it (the pad lies flat), and its standard
    deviation (rad): the pose refined without the attitude prior, if it had one."""
    if with_imu:
        pose = refine(pose.R, pose.t, obj, undistort(pixels, K, D), float(np.sqrt(K[0, 0] * K[1, 1])), config, None)
    up = pose.R[:, 2]
    S = skew(up)  # R <- exp(w) R turns up by w x up
    return up, float(np.sqrt(max(np.trace(S @ pose.cov[:3, :3] @ S.T) / 2.0, 0.0)))
