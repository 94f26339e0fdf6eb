"""Corner refinement by fitting the marker's four outer edges, the way AprilTag refines, but in undistorted coordinates.

Along each edge, between its corners, the image is sampled across the edge; the edge point is the centroid of the
squared dark-to-light gradient (squared, so the step itself outweighs the halo a JPEG's sharpening puts beside it). A
line fitted to those points (after undistortion, where edges are straight) meets its neighbours at the corners. Using
whole edges instead of a corner's neighbourhood halves and more the error of cornerSubPix on slanted or blurred markers,
at a fraction of the cost of OpenCV's APRILTAG refinement.
"""
from __future__ import annotations

import cv2
import numpy as np

_UNDISTORT = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 30, 1e-10)
SAMPLES = 16  # edge points per edge
STEPS = 17  # samples across the edge, over +-half
_ALONG = np.linspace(0.12, 0.88, SAMPLES)[None, :, None]
_ACROSS = np.linspace(-1.0, 1.0, STEPS)[None, :]
_MIDS = 0.5 * (_ACROSS[:, 1:] + _ACROSS[:, :-1])
_NEXT = np.array([1, 2, 3, 0])
_PREVIOUS = np.array([3, 0, 1, 2])


def refine_edges(gray: np.ndarray, corners: np.ndarray, cells: int, K: np.ndarray | None = None,
                 D: np.ndarray | None = None, passes: int = 2) -> tuple[np.ndarray, np.ndarray]:
    """Refined corners (N, 4, 2) of markers whose coarse corners (N, 4, 2) are given, cells = bits + 2 borders, and
    which markers were fitted (N,): one whose edges cannot all be fitted in any pass (too short, no clear step, or a
    corner that would move too far) keeps its coarse corners, and the caller refines it another way.
    """
    out = np.array(corners, dtype=np.float64).reshape(-1, 4, 2)
    fitted = np.zeros(len(out), bool)
    for k in range(passes):
        out, usable = _refine(gray, out, cells, K, D, narrow=k > 0)
        fitted |= usable
    return out, fitted


def _refine(gray, quads, cells, K, D, narrow: bool) -> tuple[np.ndarray, np.ndarray]:
    """One pass over all markers at once: quads (N, 4, 2) -> refined (N, 4, 2), and which were fitted (N,)."""
    start = quads.reshape(-1, 2)
    edge = quads[:, _NEXT].reshape(-1, 2) - start
    length = np.sqrt((edge ** 2).sum(axis=1))
    direction = edge / np.maximum(length, 1e-9)[:, None]
    normal = np.column_stack([direction[:, 1], -direction[:, 0]])
    outward = (normal * (start - np.repeat(quads.mean(axis=1), 4, axis=0))).sum(axis=1)
    normal[outward < 0.0] *= -1.0  # from the black border out to the white margin
    half = np.minimum(np.maximum(0.45 * length / cells, 1.5), 2.5 if narrow else 8.0)
    base = start[:, None, :] + _ALONG * edge[:, None, :]                       # (E, S, 2)
    offsets = _ACROSS * half[:, None]                                          # (E, T)
    grid = base[:, :, None, :] + offsets[:, None, :, None] * normal[:, None, None, :]
    flat = grid.reshape(1, -1, 2).astype(np.float32)
    samples = cv2.remap(gray, flat[..., 0], flat[..., 1], cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    samples = samples.reshape(grid.shape[:3]).astype(np.float64)                # (E, S, T)
    gradient = np.maximum(samples[:, :, 1:] - samples[:, :, :-1], 0.0)
    if not narrow:
        gradient = gradient ** 2  # the wide pass: the step itself, not a JPEG halo beside it
    weight = gradient.sum(axis=2)
    good = (samples[:, :, -1] - samples[:, :, 0] > 20.0) & (weight > 0.0)      # a clear dark-to-light step
    shift = (gradient @ _MIDS[0]) * half[:, None] / np.maximum(weight, 1e-9)
    points = base + shift[..., None] * normal[:, None, :]                      # (E, S, 2)
    points = _undistort(points.reshape(-1, 2), K, D).reshape(points.shape)
    centre, axis = _fit_lines(points, good)
    centre, axis = centre.reshape(-1, 4, 2), axis.reshape(-1, 4, 2)
    corners = _intersect(centre[:, _PREVIOUS], axis[:, _PREVIOUS], centre, axis)  # corner j: edges j-1 and j
    refined = _distort(corners.reshape(-1, 2), K, D).reshape(quads.shape)
    limit = np.maximum(3.0, 0.5 * length.reshape(-1, 4).min(axis=1) / cells)
    usable = ((good.sum(axis=1) >= 4) & (length >= 8.0)).reshape(-1, 4).all(axis=1)
    with np.errstate(invalid='ignore'):
        usable &= np.abs(refined - quads).max(axis=(1, 2)) <= limit  # false for NaN (parallel edges) too
    return np.where(usable[:, None, None], refined, quads), usable


def _undistort(points, K, D):
    if K is None:
        return points
    return cv2.undistortPoints(points.reshape(-1, 1, 2), K, D, criteria=_UNDISTORT).reshape(-1, 2)


def _distort(points, K, D):
    if K is None:
        return points
    xyz = np.column_stack([points, np.ones(len(points))])
    return cv2.projectPoints(xyz, np.zeros(3), np.zeros(3), K, D)[0].reshape(-1, 2)


def _fit_lines(points, good):
    """Per edge, the line through its good points by total least squares: centre (E, 2) and unit direction (E, 2)."""
    w = good.astype(np.float64)[..., None]
    centre = (w * points).sum(axis=1) / np.maximum(w.sum(axis=1), 1.0)
    d = (points - centre[:, None, :]) * w
    cxx, cyy = (d[..., 0] ** 2).sum(axis=1), (d[..., 1] ** 2).sum(axis=1)
    cxy = (d[..., 0] * d[..., 1]).sum(axis=1)
    angle = 0.5 * np.arctan2(2.0 * cxy, cxx - cyy)
    return centre, np.column_stack([np.cos(angle), np.sin(angle)])


def _intersect(p1, d1, p2, d2):
    """Where line (p1, d1) meets line (p2, d2), elementwise over (..., 2); NaN for parallel lines."""
    det = d1[..., 0] * (-d2[..., 1]) - (-d2[..., 0]) * d1[..., 1]
    rhs = p2 - p1
    s = (rhs[..., 0] * (-d2[..., 1]) - (-d2[..., 0]) * rhs[..., 1]) / np.where(np.abs(det) < 1e-12, np.nan, det)
    return p1 + s[..., None] * d1
