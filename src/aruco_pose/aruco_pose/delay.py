"""How late the images are stamped, measured by the drone's tilt: the marker shows it in each image, the IMU gives it
at 200 Hz, and the shift that best lines the two up is the delay between an image's capture and its stamp.

The driver stamps an image by the drone's video clock mapped to ours assuming the shortest latency (75 ms); on a
congested Wi-Fi link the real one is 0.1-0.4 s, and the PaVE timestamps cannot be tied to navdata's clock
(ardrone_autonomy issue 37). Learnt by the landing filter through the fixes' positions alone, the delay stopped at
two thirds of the truth; the tilt changes faster than the position (the drone tilts to move, and gusts shake it), so
it pins the delay down within a few seconds of seeing the marker. Both ends are up vectors in base_link: the
world's up as the marker shows it (the pad lies flat) and as the IMU's attitude gives it; a constant difference
(the IMU's attitude bias, a mounting error) is fitted away. Windows of WINDOW s do not overlap; each gives the delay
of its best fit, weighted by the Gauss-Newton information of the fit (a drone that does not tilt gives none), and
the windows are averaged with the prior, older ones fading.
"""
from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np

from .frames import up_in_base

WINDOW = 3.0        # s of views in one window
MIN_WINDOW = 1.0    # s: a window cut short by a gap in the views is measured if it is this long
VIEW_GAP = 1.0      # s without a view ends the window under way
MAX_DELAY = 0.6     # s: the longest delay tried
STEP = 0.005        # s between the delays tried
MIN_VIEWS = 15
FADE = 0.8          # each window counts this much less for every window after it
INFLATION = 2.0     # the views' errors correlate from frame to frame: a window counts 1 / this^2
HISTORY = WINDOW + MAX_DELAY + 2.0  # s of IMU kept
MEASURED_SIGMA = 0.03  # s: the delay is used once known this well


@dataclass(frozen=True)
class DelayEstimate:
    """The delay (s), its standard deviation, and how many windows it rests on."""

    delay: float
    sigma: float
    windows: int


class TiltDelay:
    """IMU attitudes and the tilts seen in images in; the delay out."""

    def __init__(self, prior: float = 0.06, prior_sigma: float = 0.1) -> None:
        self.lags = np.arange(0.0, MAX_DELAY + STEP / 2, STEP)
        self._prior, self._prior_information = prior, 1.0 / prior_sigma ** 2
        self._imu: deque[tuple[float, float, float]] = deque()
        self._views: list[tuple[float, float, float, float]] = []
        self._information = self._weighted = 0.0
        self.windows = 0

    def break_window(self) -> None:
        """Drop the views of the window under way (the camera changed: its views are not of the same series)."""
        self._views = []

    @property
    def estimate(self) -> DelayEstimate:
        """The windows' delays and the prior's, weighted by their information."""
        information = self._information + self._prior_information
        return DelayEstimate((self._weighted + self._prior * self._prior_information) / information,
                             1.0 / math.sqrt(information), self.windows)

    def measured(self) -> float:
        """The delay once the tilt has pinned it within MEASURED_SIGMA, else 0: until then an image is taken as
        stamped at its capture, as a source with exact stamps has it (a rendered approach, a camera on a wire)."""
        estimate = self.estimate
        return estimate.delay if estimate.windows and estimate.sigma <= MEASURED_SIGMA else 0.0

    def add_imu(self, t: float, q_xyzw) -> None:
        """An IMU orientation at stamp t (s)."""
        if self._imu and t <= self._imu[-1][0]:
            return
        up = up_in_base(q_xyzw)
        self._imu.append((t, float(up[0]), float(up[1])))
        while self._imu and self._imu[0][0] < t - HISTORY:
            self._imu.popleft()

    def add_view(self, t: float, up_base, sigma: float) -> DelayEstimate | None:
        """The world's up in base_link as an image stamped t (s) shows it, with its standard deviation (rad); the
        new estimate when this view completes a window, else None."""
        measured = None
        if self._views and t - self._views[-1][0] > VIEW_GAP:
            window, self._views = self._views, []
            if window[-1][0] - window[0][0] >= MIN_WINDOW:
                measured = self._measure(window)
        self._views.append((t, float(up_base[0]), float(up_base[1]), max(sigma, 1e-4)))
        if t - self._views[0][0] < WINDOW:
            return measured
        window, self._views = self._views, []
        return self._measure(window) or measured

    def _measure(self, views: list[tuple[float, float, float, float]]) -> DelayEstimate | None:
        if len(views) < MIN_VIEWS or len(self._imu) < 2:
            return None
        v = np.array(views)
        t, seen, w = v[:, 0], v[:, 1:3], 1.0 / v[:, 3] ** 2
        imu = np.array(self._imu)
        if t[0] - MAX_DELAY < imu[0, 0] or t[-1] > imu[-1, 0]:
            return None  # the IMU does not cover every shift of the window

        def imu_at(shift: float) -> np.ndarray:
            return np.column_stack([np.interp(t - shift, imu[:, 0], imu[:, axis]) for axis in (1, 2)])

        costs = np.array([_off_mean(seen - imu_at(lag), w) for lag in self.lags])
        best = float(self.lags[int(np.argmin(costs))])
        variance = max(costs.min(), 1e-12) / (2 * len(t) - 2)  # the views' noise, in units of their stated one
        h = 2 * STEP
        rate = (imu_at(best - h) - imu_at(best + h)) / (2 * h)  # d(cost) / d(delay) is the tilt's rate there
        information = _off_mean(rate, w) / variance / INFLATION ** 2
        self._information = FADE * self._information + information
        self._weighted = FADE * self._weighted + information * best
        self.windows += 1
        return self.estimate


def _off_mean(values: np.ndarray, w: np.ndarray) -> float:
    """The weighted sum of squares of values (n x 2) about their weighted mean (the constant offset fitted away)."""
    mean = (w[:, None] * values).sum(axis=0) / w.sum()
    return float((w[:, None] * (values - mean) ** 2).sum())
