"""The lens from the views taken (OpenCV's calibrateCamera with cameracalibrator's options), how far to trust it
(RMS and per-view reprojection errors, each parameter's standard deviation, the image's coverage by corners, plain
warnings), and the camera_calibration_parsers YAML that aruco_pose and the driver read."""
from __future__ import annotations

from dataclasses import dataclass, field

import cv2
import numpy as np
import yaml

from .views import View

PARAMETERS = ('fx', 'fy', 'cx', 'cy', 'k1', 'k2', 'p1', 'p2', 'k3')
MIN_VIEWS = 8  # fewer: no calibration at all
TRUSTED_VIEWS = 15  # fewer: a warning
COVERAGE_CELLS = 8  # the image cut into 8 x 8 cells for the coverage by corners
EDGE_BAND = 0.15  # a side of the image without a corner this near it: corners only in the middle
MAX_FOCAL_SPREAD = 0.01  # the focal length's standard deviation over itself
MAX_RMS = 1.0  # px


class CalibrationError(ValueError):
    """No calibration can be made from what was given (too few usable views); the message says why."""


@dataclass(frozen=True)
class Options:
    """cameracalibrator's: -k radial coefficients (0-3: plumb_bob), --fix-principal-point, --fix-aspect-ratio,
    --zero-tangent-dist."""

    radial: int = 2
    fix_principal_point: bool = False
    fix_aspect_ratio: bool = False
    zero_tangent_dist: bool = False

    def flags(self) -> int:
        """The calibrateCamera flags these options mean."""
        flags = 0
        for k, fix in ((1, cv2.CALIB_FIX_K1), (2, cv2.CALIB_FIX_K2), (3, cv2.CALIB_FIX_K3)):
            if self.radial < k:
                flags |= fix
        if self.fix_principal_point:
            flags |= cv2.CALIB_FIX_PRINCIPAL_POINT
        if self.fix_aspect_ratio:
            flags |= cv2.CALIB_FIX_ASPECT_RATIO
        if self.zero_tangent_dist:
            flags |= cv2.CALIB_ZERO_TANGENT_DIST
        return flags


@dataclass
class Calibration:
    """A calibrated lens and what says how far to trust it."""

    width: int
    height: int
    K: np.ndarray
    D: np.ndarray  # k1, k2, p1, p2, k3
    rms: float
    per_view: list[tuple[str, float]]  # each view's RMS reprojection error (px)
    std: dict[str, float]  # each parameter's standard deviation (px for fx..cy)
    coverage: float  # the share of the image's cells with a corner in them
    residuals: list[tuple[np.ndarray, np.ndarray]]  # per view: image points and their reprojections
    warnings: list[str] = field(default_factory=list)


def calibrate(views: list[View], size: tuple[int, int], options: Options = Options()) -> Calibration:
    """The lens of the views' camera (size: width, height); CalibrationError with fewer than MIN_VIEWS views."""
    if len(views) < MIN_VIEWS:
        raise CalibrationError(f'too few usable views: {len(views)}, at least {MIN_VIEWS} (show the board at more '
                               f'places, distances and tilts)')
    objects = [v.corners.object_points.reshape(-1, 1, 3) for v in views]
    images = [v.corners.image_points.reshape(-1, 1, 2) for v in views]
    K0 = np.eye(3)
    criteria = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 100, 1e-12)
    rms, K, D, rvecs, tvecs, std_in, _, per_view = cv2.calibrateCameraExtended(
        objects, images, size, K0, np.zeros(5), flags=options.flags(), criteria=criteria)
    D = np.asarray(D, float).reshape(-1)[:5]
    residuals = []
    for obj, img, r, t in zip(objects, images, rvecs, tvecs):
        projected, _ = cv2.projectPoints(obj, r, t, K, D)
        residuals.append((img.reshape(-1, 2), projected.reshape(-1, 2)))
    result = Calibration(size[0], size[1], K, D, float(rms), [(v.name, float(e)) for v, e in
                                                            zip(views, np.ravel(per_view))],
                         dict(zip(PARAMETERS, map(float, np.ravel(std_in)[:9]))),
                         _coverage(images, size), residuals)
    result.warnings = _warnings(result, images)
    return result


def _coverage(images: list[np.ndarray], size: tuple[int, int]) -> float:
    points = np.vstack([i.reshape(-1, 2) for i in images])
    cells = np.floor(points / np.array(size, float) * COVERAGE_CELLS).astype(int).clip(0, COVERAGE_CELLS - 1)
    return len({tuple(c) for c in cells}) / COVERAGE_CELLS ** 2


def _warnings(c: Calibration, images: list[np.ndarray]) -> list[str]:
    """What a user should know before trusting the result."""
    warnings = []
    if len(c.per_view) < TRUSTED_VIEWS:
        warnings.append(f'only {len(c.per_view)} views: take {TRUSTED_VIEWS} or more, the board tilted and at the '
                        f'edges')
    points = np.vstack([i.reshape(-1, 2) for i in images])
    w, h = c.width, c.height
    bands = {'left': points[:, 0].min() > EDGE_BAND * w, 'right': points[:, 0].max() < (1 - EDGE_BAND) * w,
             'top': points[:, 1].min() > EDGE_BAND * h, 'bottom': points[:, 1].max() < (1 - EDGE_BAND) * h}
    empty = [side for side, bare in bands.items() if bare]
    if empty:
        warnings.append(f'corners only in the middle: none within {100 * EDGE_BAND:.0f} % of the {", ".join(empty)} '
                        f'edge{"s" if len(empty) > 1 else ""}, where the distortion is strongest')
    if c.coverage < 0.5:
        warnings.append(f'corners cover only {100 * c.coverage:.0f} % of the image')
    for name in ('fx', 'fy'):
        focal = c.K[0, 0] if name == 'fx' else c.K[1, 1]
        if c.std[name] > MAX_FOCAL_SPREAD * focal:
            warnings.append(f'the focal length {name} is uncertain by {100 * c.std[name] / focal:.1f} % (more than '
                            f'{100 * MAX_FOCAL_SPREAD:.0f} %)')
    if c.rms > MAX_RMS:
        warnings.append(f'reprojection error {c.rms:.2f} px RMS (more than {MAX_RMS:.1f}): blurred views, a board '
                        f'that is not flat, or a lens plumb_bob does not fit')
    return warnings


def mapping_difference(K1: np.ndarray, D1: np.ndarray, K2: np.ndarray, D2: np.ndarray, size: tuple[int, int],
                       share: float = 0.95) -> float:
    """The largest distance (px) between where two calibrations put the same rays, over the central share of the
    image's area (the rays through a grid of pixels of the second): how far apart two lenses really are, whatever
    their parameters' trade-offs."""
    width, height = size
    margin = (1 - share ** 0.5) / 2
    u, v = np.meshgrid(np.linspace(margin * width, (1 - margin) * width, 64),
                       np.linspace(margin * height, (1 - margin) * height, 48))
    pixels = np.stack([u.ravel(), v.ravel()], axis=1).reshape(-1, 1, 2)
    criteria = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 200, 1e-14)
    rays = cv2.undistortPoints(pixels, K2, D2, criteria=criteria).reshape(-1, 2)
    points = np.column_stack([rays, np.ones(len(rays))]).reshape(-1, 1, 3)
    projected, _ = cv2.projectPoints(points, np.zeros(3), np.zeros(3), K1, D1)
    return float(np.linalg.norm(projected.reshape(-1, 2) - pixels.reshape(-1, 2), axis=1).max())


def camera_yaml(c: Calibration, camera_name: str) -> str:
    """The calibration as camera_calibration_parsers writes it (a monocular camera: P from the undistorted view's
    optimal camera matrix at alpha 0, as cameracalibrator does)."""
    P = np.zeros((3, 4))
    P[:, :3], _ = cv2.getOptimalNewCameraMatrix(c.K, c.D, (c.width, c.height), 0.0)

    def matrix(rows: int, cols: int, values: np.ndarray) -> dict:
        return {'rows': rows, 'cols': cols, 'data': [float(v) for v in np.ravel(values)]}

    data = {'image_width': c.width, 'image_height': c.height, 'camera_name': camera_name,
            'camera_matrix': matrix(3, 3, c.K), 'distortion_model': 'plumb_bob',
            'distortion_coefficients': matrix(1, 5, c.D), 'rectification_matrix': matrix(3, 3, np.eye(3)),
            'projection_matrix': matrix(3, 4, P)}
    return yaml.safe_dump(data, sort_keys=False, default_flow_style=None)


def report(c: Calibration, views_found: int, refused: list[tuple[str, str]]) -> dict:
    """The report as JSON-ready data: views found, used and refused (each with why), RMS, per-view errors, the
    parameters with their standard deviations, the coverage, the warnings."""
    values = dict(zip(PARAMETERS, [c.K[0, 0], c.K[1, 1], c.K[0, 2], c.K[1, 2], *c.D]))
    return {'image_size': [c.width, c.height], 'views_found': views_found, 'views_used': len(c.per_view),
            'views_refused': [{'view': name, 'why': why} for name, why in refused],
            'rms_px': c.rms, 'per_view_rms_px': [{'view': n, 'rms_px': e} for n, e in c.per_view],
            'parameters': {n: {'value': float(values[n]), 'std': c.std[n]} for n in PARAMETERS},
            'coverage': c.coverage, 'warnings': c.warnings, 'trusted': not c.warnings}
