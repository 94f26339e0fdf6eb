"""Runs an estimator over generated sensor events (flights.py) as a node would receive them, sampling its output at a
fixed rate against the truth: the filter's tests use it, and landing_bench's bench_ekf compares estimators with
it."""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from .filter import FilterConfig, ImuSample, LandingFilter
from .flights import Event, SensorConfig, Trajectory
from .model import Attitude


@dataclass
class Track:
    """Output samples: times, estimated and true positions and velocities, whether vision was recently seen."""

    t: list = field(default_factory=list)
    position: list = field(default_factory=list)
    velocity: list = field(default_factory=list)
    true_position: list = field(default_factory=list)
    true_velocity: list = field(default_factory=list)
    sigma: list = field(default_factory=list)
    updates: int = 0
    seconds: float = 0.0

    def arrays(self):
        """The samples as numpy arrays, by name."""
        return {k: np.array(v) for k, v in self.__dict__.items() if isinstance(v, list)}


class FilterEstimator:
    """Our filter behind the interface the estimators compared in bench_ekf share (feed, estimate)."""

    name = 'landing_ekf'

    def __init__(self, config: FilterConfig = FilterConfig()):
        self.filter = LandingFilter(config)

    def feed(self, e: Event) -> None:
        """One sensor event into the filter, as the node would hand it over."""
        if e.kind == 'imu':
            self.filter.add_imu(ImuSample(e.stamp, Attitude(*e.data[0]), e.data[1]))
        elif e.kind == 'velocity':
            self.filter.add_velocity(e.stamp, e.data[0])
        elif e.kind == 'sonar':
            self.filter.add_sonar(e.stamp, e.data[0])
        elif e.kind == 'carrier':
            self.filter.add_carrier(e.stamp, e.data[0], e.data[1])
        else:
            self.filter.add_vision(e.stamp, e.data[0], e.data[1], e.data[2])

    def output(self, t: float):
        """The filter's estimate at t (position, velocity, sigma), or None before it started."""
        est = self.filter.estimate(t)
        if est is None:
            return None
        return est.position, est.velocity, float(np.sqrt(np.trace(est.relative_covariance()[0])))


def run(estimator, trajectory: Trajectory, events: list[Event], rate: float = 50.0) -> Track:
    """Feed events in arrival order; every 1/rate s record the output against the truth (the drone in the pad's
    frame: a Carried flight's in_pad)."""
    truth = getattr(trajectory, 'in_pad', trajectory)
    track, next_out = Track(), 0.0
    for event in events:
        while event.arrival >= next_out:
            out = estimator.output(next_out)
            if out is not None:
                p, v, _, _ = truth(next_out)
                track.t.append(next_out)
                track.position.append(out[0])
                track.velocity.append(out[1])
                track.sigma.append(out[2])
                track.true_position.append(p)
                track.true_velocity.append(v)
            next_out += 1.0 / rate
        start = time.perf_counter()
        estimator.feed(event)
        track.seconds += time.perf_counter() - start
        track.updates += event.kind != 'imu'
    return track


def in_view(t: np.ndarray, config: SensorConfig, settle: float = 1.0) -> np.ndarray:
    """Output times with vision: not in a dropout, nor within `settle` s after one or after the start."""
    mask = t >= settle
    for a, b in config.dropouts:
        mask &= ~((t >= a) & (t < b + settle))
    return mask
