"""Guidance: PID per axis on the position error with the derivative taken from the measured velocity, and the mapping
from a desired acceleration to the AR.Drone's normalised commands.

The drone's inner controller turns a tilt command into horizontal acceleration as dv/dt = c1 (c2 sin(tilt) - v)
(protocol reference; c1 about 0.58 1/s, c1 c2 close to g). To get acceleration a at speed v it needs
sin(tilt) = (a / c1 + v) / c2; the command is that tilt as a fraction of euler_angle_max. Vertical speed and yaw
rate are commanded directly as fractions of control_vz_max and control_yaw. cmd_vel follows ardrone_autonomy:
linear.x = forward tilt, linear.y = left tilt, linear.z = climb, angular.z = turn left, each in [-1, 1].
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from landing_common.parameters import param

G = 9.80665


@dataclass
class PidGains:
    """Proportional, integral and derivative gains of one axis."""
    kp: float
    ki: float
    kd: float
    integral_limit: float   # anti-windup: the integral's contribution is clamped to this
    output_limit: float


class Pid:
    """u = kp e + ki integral(e) - kd v, with the integral clamped (anti-windup) and the output limited."""

    def __init__(self, gains: PidGains):
        self.g = gains
        self.integral = 0.0

    def reset(self) -> None:
        """Zero the integral."""
        self.integral = 0.0

    def step(self, error: float, velocity: float, dt: float, integrate: bool = True) -> float:
        """The acceleration (m/s^2) for this error (m) and velocity (m/s) over dt, integrating if asked."""
        if integrate and self.g.ki > 0.0:
            bound = self.g.integral_limit / self.g.ki
            self.integral = float(np.clip(self.integral + error * dt, -bound, bound))
        u = self.g.kp * error + self.g.ki * self.integral - self.g.kd * velocity
        return float(np.clip(u, -self.g.output_limit, self.g.output_limit))


@dataclass
class DroneLimits:
    """The drone's configured limits the commands are fractions of (read-only: they must be the driver's)."""

    euler_angle_max: float = param(0.21, "the drone's largest tilt, which a roll or pitch command of 1 asks for",
                                   unit='rad', low=0.05, high=0.52)
    control_vz_max: float = param(0.7, "the drone's largest climb rate, which a gaz of 1 asks for", unit='m/s',
                                  low=0.2, high=2.0)
    control_yaw: float = param(1.75, "the drone's largest turn rate, which a yaw command of 1 asks for",
                               unit='rad/s', low=0.7, high=6.11)
    c1: float = param(0.58, "the speed response of the drone's model (dv/dt = c1 (c2 sin(tilt) - v))", unit='1/s',
                      low=0.1, high=5.0)


@dataclass(frozen=True)
class Command:
    """cmd_vel in ardrone_autonomy's units: fractions in [-1, 1]; all zero is hover."""

    forward: float = 0.0
    left: float = 0.0
    up: float = 0.0
    turn_left: float = 0.0

    @property
    def is_hover(self) -> bool:
        """Whether this is the hover command (all zero)."""
        return self.forward == self.left == self.up == self.turn_left == 0.0


HOVER = Command()


def tilt_command(acceleration: float, speed: float, limits: DroneLimits) -> float:
    """Tilt fraction that gives `acceleration` (m/s^2) at `speed` (m/s) along one body axis."""
    c2 = G / limits.c1
    s = float(np.clip((acceleration / limits.c1 + speed) / c2, -1.0, 1.0))
    return float(np.clip(math.asin(s) / limits.euler_angle_max, -1.0, 1.0))


def to_command(accel_pad: np.ndarray, velocity_pad: np.ndarray, yaw: float, climb_rate: float, yaw_rate: float,
               limits: DroneLimits) -> Command:
    """Desired horizontal acceleration and velocity in landing_pad -> body frame tilts; climb and yaw rates."""
    c, s = math.cos(yaw), math.sin(yaw)
    a_fwd, a_left = c * accel_pad[0] + s * accel_pad[1], -s * accel_pad[0] + c * accel_pad[1]
    v_fwd, v_left = c * velocity_pad[0] + s * velocity_pad[1], -s * velocity_pad[0] + c * velocity_pad[1]
    return Command(tilt_command(a_fwd, v_fwd, limits), tilt_command(a_left, v_left, limits),
                   float(np.clip(climb_rate / limits.control_vz_max, -1.0, 1.0)),
                   float(np.clip(yaw_rate / limits.control_yaw, -1.0, 1.0)))


class RateLimiter:
    """Limits how fast each command component may change per second (smooth, no jerk on phase changes)."""

    def __init__(self, rate: float):
        self.rate = rate
        self.last = HOVER

    def step(self, command: Command, dt: float, tilt_rate: float | None = None) -> Command:
        """command limited to `rate` a second of change from the last (tilt_rate, if given, limits forward and
        left further); hover goes through at once (the drone's own hover brakes)."""
        if command.is_hover:
            self.last = HOVER
            return HOVER
        step = self.rate * dt
        tilt = step if tilt_rate is None else min(step, tilt_rate * dt)
        limited = Command(*(float(np.clip(new, old - s, old + s)) for new, old, s in
                            zip((command.forward, command.left, command.up, command.turn_left),
                                (self.last.forward, self.last.left, self.last.up, self.last.turn_left),
                                (tilt, tilt, step, step))))
        self.last = limited
        return limited
