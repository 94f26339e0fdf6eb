"""The estimators bench_ekf compares with landing_ekf's filter, behind landing_ekf.flight_runs' interface.

- VisionOnly: the latest vision fix, held; velocity from the last two fixes.
- PaperScheme (Fattahi Sani & Karimian 2017): a Kalman filter over [x y z vx vy vz] in the marker frame; the IMU's
  velocities rotated to the ground frame (by yaw: they are levelled already) predict the position, the sonar corrects z,
  and the vision position replaces the filter's whenever the marker is seen (on arrival: the paper does not model
  latency). Its yaw comes from the IMU turned by the offset seen at the first fix.
"""
from __future__ import annotations

import numpy as np
from filterpy.kalman import KalmanFilter

from landing_ekf.flights import Event
from landing_ekf.model import Attitude, rotation, wrap


class VisionOnly:
    """The latest vision fix held, as the estimate."""
    name = 'vision alone'

    def __init__(self):
        self.fixes: list[tuple[float, np.ndarray]] = []

    def feed(self, e: Event) -> None:
        """Keep the last two vision fixes."""
        if e.kind == 'vision':
            self.fixes = (self.fixes + [(e.stamp, np.asarray(e.data[0]))])[-2:]

    def output(self, t: float):
        """The last fix held (and the velocity of the last two), or None before any."""
        if not self.fixes:
            return None
        velocity = np.zeros(3)
        if len(self.fixes) == 2 and self.fixes[1][0] > self.fixes[0][0]:
            (t0, p0), (t1, p1) = self.fixes
            velocity = (p1 - p0) / (t1 - t0)
        return self.fixes[-1][1], velocity, 0.0


class PaperScheme:
    """The paper's fusion: a Kalman filter on the flow velocity whose position vision replaces."""
    name = 'paper (vision replaces position)'

    def __init__(self, velocity_sigma: float = 0.05, sonar_sigma: float = 0.02):
        self.kf = KalmanFilter(6, 3)
        self.kf.x = np.zeros(6)
        self.kf.H = np.hstack([np.zeros((3, 3)), np.eye(3)])
        self.kf.R = np.eye(3) * velocity_sigma ** 2
        self.sonar_R = np.array([[sonar_sigma ** 2]])
        self.kf.Q = np.diag([1e-4] * 3 + [1e-2] * 3)
        self.t = None
        self.offset = None
        self.attitude: Attitude | None = None

    def feed(self, e: Event) -> None:
        """One sensor event into the paper's filter."""
        if e.kind == 'imu':
            self.attitude = Attitude(*e.data[0])
            return
        if e.kind == 'vision':
            if self.offset is None:
                self.offset = wrap(e.data[1] - (self.attitude.yaw if self.attitude else 0.0))
                self.t = e.arrival
            self.kf.x[0:3] = np.asarray(e.data[0])  # replaced, as it arrives
            return
        if self.t is None or self.attitude is None:
            return
        self._predict(e.arrival)
        a = self.attitude
        R = rotation(0.0, 0.0, a.yaw + self.offset)
        if e.kind == 'velocity':
            self.kf.update(R @ np.asarray(e.data[0]))
        else:
            tilt = np.cos(a.roll) * np.cos(a.pitch)
            self.kf.update(np.array([e.data[0] * tilt]), R=self.sonar_R, H=np.array([[0, 0, 1.0, 0, 0, 0]]))

    def _predict(self, t: float) -> None:
        dt = t - self.t
        if dt > 0:
            F = np.eye(6)
            F[0:3, 3:6] = np.eye(3) * dt
            self.kf.predict(F=F)
            self.t = t

    def output(self, t: float):
        """The filter's estimate predicted to t, or None before it started."""
        if self.t is None:
            return None
        dt = max(0.0, t - self.t)
        return self.kf.x[0:3] + dt * self.kf.x[3:6], self.kf.x[3:6].copy(), 0.0
