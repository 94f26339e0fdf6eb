"""How late the images are stamped, measured by aligning the vision fixes with the optical flow's track.

Learnt inside the filter through the fixes' p - v d, the delay d came out at about two thirds of the truth (0.13-0.26 s
when images were stamped 0.33-0.4 s late): an EKF that estimates a parameter multiplying a state is biased, as
Ljung showed for joint state and parameter estimation. So d is measured here, by a search instead of a
linearisation, and the filter only uses it (filter.py: d is a considered parameter). Over a window of a few seconds
the flow velocity (corrected and turned into landing_pad) integrated is the drone's track q(t) up to an offset and a
slow drift (the flow's bias); the fixes p_i at stamps t_i show the drone where it was d earlier: p_i = c + b (t_i -
t0) + q(t_i - d). Each window's d is the candidate whose weighted least squares over c and b leaves the smallest
residual; its information is that fit's Gauss-Newton curvature, the velocity's variation beyond an offset and a
drift (a window flown at a steady velocity has none: a shift is then an offset). The windows do not overlap; their
delays are averaged with the prior's by information, older windows fading (d may drift).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

WINDOW = 3.0        # s of fixes in one window
MIN_WINDOW = 1.0    # s: a window the marker's loss cut short is measured if it is this long
MAX_LAG = 0.6       # s: the longest delay tried (a 0.7 s latency less the driver's 75 ms)
STEP = 0.005        # s between the delays tried
SMOOTH = 0.15       # s each side: the velocity, for a window's information, from the track over +-this
FLOW_GAP = 0.25     # s without flow breaks the track (a lost link): start again
MIN_FIXES = 20
FIX_GAP = 1.0       # s without a fix ends the window under way
OUTLIER = 4.0       # robust standard deviations beyond which a fix is an outlier
FADE = 0.8          # each window counts this much less for every window after it
INFLATION = 2.0     # the residuals correlate (the flow's noise integrates): a window counts 1 / this^2


Turn = Callable[[np.ndarray, np.ndarray], 'np.ndarray | None']  # (stamps, heading-frame velocities) -> landing_pad


@dataclass(frozen=True)
class LagMeasurement:
    """The delay measured so far (s) and its standard deviation."""

    delay: float
    sigma: float


class LagEstimator:
    """Collects flow velocities and fixes, and measures the delay once per full window."""

    def __init__(self, prior: float = 0.06, prior_sigma: float = 0.1) -> None:
        self.lags = np.arange(0.0, MAX_LAG + STEP / 2, STEP)
        self._prior, self._prior_information = prior, 1.0 / prior_sigma ** 2
        self.reset()

    def reset(self) -> None:
        """Forget both streams and every window measured."""
        self._information = self._weighted = 0.0
        self.windows = 0
        self._forget_streams()

    def drop_window(self) -> None:
        """Forget the fixes of the window under way (they no longer fit the ones after them)."""
        self._fixes = []

    def _forget_streams(self) -> None:
        self._flow_t: list[float] = []
        self._flow_v: list[np.ndarray] = []
        self._fixes: list[tuple[float, np.ndarray, np.ndarray]] = []

    def add_flow(self, t: float, velocity_xy) -> None:
        """A flow velocity (m/s, x and y in the heading frame, as navdata gives it), in stamp order; a gap restarts
        the track."""
        if self._flow_t and not 0.0 < t - self._flow_t[-1] <= FLOW_GAP:
            if t <= self._flow_t[-1]:
                return
            self._forget_streams()
        self._flow_t.append(t)
        self._flow_v.append(np.asarray(velocity_xy, float))
        horizon = t - WINDOW - MAX_LAG - 0.5
        if self._flow_t[0] < horizon:
            cut = int(np.searchsorted(self._flow_t, horizon))
            del self._flow_t[:cut], self._flow_v[:cut]

    def add_fix(self, t: float, position_xy, variance_xy, turn: Turn) -> LagMeasurement | None:
        """A vision fix (its stamp, x and y in landing_pad, their variances); the delay measured so far when this fix
        completes a window that the flow covers, else None. `turn` takes the flow into landing_pad when the window is
        measured (by the attitudes and the flow's bias and scale known then)."""
        measured = None
        if self._fixes and t - self._fixes[-1][0] > FIX_GAP:  # the marker was out of view: the window ends there
            window, self._fixes = self._fixes, []
            if window[-1][0] - window[0][0] >= MIN_WINDOW:
                measured = self._measure(window, turn)
        self._fixes.append((t, np.asarray(position_xy, float), np.asarray(variance_xy, float)))
        self._fixes.sort(key=lambda f: f[0])
        reach = self._flow_t[0] + MAX_LAG if self._flow_t else math.inf  # the track must reach back before a fix
        self._fixes = [f for f in self._fixes if f[0] >= reach]
        if not self._fixes or t - self._fixes[0][0] < WINDOW or t > self._flow_t[-1]:
            return measured
        window, self._fixes = self._fixes, []
        return self._measure(window, turn) or measured

    def _measure(self, fixes: list[tuple[float, np.ndarray, np.ndarray]], turn: Turn) -> LagMeasurement | None:
        if len(fixes) < MIN_FIXES:
            return None
        ft = np.array(self._flow_t)
        fv = turn(ft, np.array(self._flow_v))
        if fv is None:
            return None
        track = np.vstack([np.zeros(2), np.cumsum(0.5 * (fv[1:] + fv[:-1]) * np.diff(ft)[:, None], axis=0)])
        t = np.array([f[0] for f in fixes])
        p = np.array([f[1] for f in fixes])
        w = 1.0 / np.maximum(np.array([f[2] for f in fixes]), 1e-8)

        def along(shift: float) -> np.ndarray:
            return np.column_stack([np.interp(t - shift, ft, track[:, axis]) for axis in (0, 1)])

        costs = np.array([_detrended(t, p - along(lag), w) for lag in self.lags])
        best = float(self.lags[int(np.argmin(costs))])
        inliers = _inliers(t, p - along(best), w)
        if inliers.sum() < MIN_FIXES:
            return None
        if not inliers.all():  # an outlier (a far marker's bad corner) bends every fit: without it, once more
            t, p, w = t[inliers], p[inliers], w[inliers]
            costs = np.array([_detrended(t, p - along(lag), w) for lag in self.lags])
            best = float(self.lags[int(np.argmin(costs))])
        variance = max(costs.min(), 1e-12) / (2 * len(t) - 4)  # the fixes' noise, in units of their stated one
        velocity = (along(best - SMOOTH) - along(best + SMOOTH)) / (2 * SMOOTH)  # smoothed: the flow's noise is out
        information = _detrended(t, velocity, w) / variance / INFLATION ** 2
        self._information = FADE * self._information + information
        self._weighted = FADE * self._weighted + information * best
        self.windows += 1
        return self.measurement()

    def measurement(self) -> LagMeasurement:
        """The windows' delays and the prior's, weighted by their information."""
        information = self._information + self._prior_information
        return LagMeasurement((self._weighted + self._prior * self._prior_information) / information,
                              1.0 / math.sqrt(information))


def _detrended(t: np.ndarray, values: np.ndarray, w: np.ndarray) -> float:
    """The weighted sum of squares of values (x and y) left after the best offset and drift of each: at one delay,
    of the fixes less the track, the fit's cost; of the velocities, its curvature (Gauss-Newton: d cost / d delay is
    the velocity there)."""
    return float(np.sum(_residuals(t, values, w) ** 2))


def _residuals(t: np.ndarray, values: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Weighted residuals (n x 2) of values after the best offset and drift of each axis."""
    A = np.column_stack([np.ones_like(t), t - t[0]])
    out = np.empty_like(values)
    for axis in (0, 1):
        sw = np.sqrt(w[:, axis])
        coef, *_ = np.linalg.lstsq(A * sw[:, None], values[:, axis] * sw, rcond=None)
        out[:, axis] = (values[:, axis] - A @ coef) * sw
    return out


def _inliers(t: np.ndarray, values: np.ndarray, w: np.ndarray) -> np.ndarray:
    """The fixes whose residual is within OUTLIER robust standard deviations (from the median absolute one)."""
    r = np.linalg.norm(_residuals(t, values, w), axis=1)
    return r <= OUTLIER * 1.4826 * max(float(np.median(r)), 1e-12)
