"""The rows of a run's series, typed: land's report, a lockstep run, an offline evaluation and evaluate's reading of a
bag all keep these, and a reader names the field it wants. Rows read back from report.json are lists: `typed`
turns them into rows again."""
from __future__ import annotations

from typing import NamedTuple


class Odometry(NamedTuple):
    """A filter estimate (landing/odom) or the simulator's truth at its stamp: base_link in landing_pad."""

    t: float             # s
    x: float             # m
    y: float
    z: float
    yaw: float           # rad
    vx: float            # m/s, body frame
    vy: float
    sigma: float | None  # m, the x position's; None when the covariance is not a finite number
    emergency: bool = False  # the truth only: the simulator says the drone is in emergency by an infinite covariance


class Fix(NamedTuple):
    """A vision fix (aruco_pose/pose) at its image's capture time: base_link in landing_pad."""

    t: float
    x: float
    y: float
    z: float


class Command(NamedTuple):
    """A cmd_vel as sent (ardrone_autonomy's fractions)."""

    t: float
    forward: float
    left: float
    up: float
    turn_left: float


class PhaseChange(NamedTuple):
    """The controller's phase from t on (landing/phase)."""

    t: float
    phase: str


class Event(NamedTuple):
    """A line of the controller's log worth keeping: a phase change with its reason, a dropout and its end."""

    t: float
    text: str


ROWS = {'odom': Odometry, 'truth': Odometry, 'pad': Odometry, 'odom_recorded': Odometry, 'vision': Fix,
        'vision_recorded': Fix, 'cmd': Command, 'phase': PhaseChange, 'events': Event}


def typed(series: dict) -> dict:
    """series with the rows of every key it knows as their type (other keys as they are)."""
    return {key: [ROWS[key](*row) for row in rows] if key in ROWS else rows for key, rows in series.items()}
