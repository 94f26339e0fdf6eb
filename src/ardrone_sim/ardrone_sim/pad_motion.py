"""A pad that moves: carried by a ground robot over the floor, from the first flight command (or a given time after).

The floor does not move: the drone's state, its flow, the air and the walls stay in the floor's frame, which is the
pad's at the start (the pad starts at the origin, facing x). What the cameras see and the truth are taken in the
pad's frame at each instant (`in_pad`). Kinds (scenario key `pad_motion`, docs/simulator.md):

- `line`: back and forth along `heading` (rad), `half_length` m each side of the start, at `speed` m/s through the
  middle (x = L sin(v t / L): a robot slowing down to turn back); the pad does not turn.
- `circle`: a circle of `radius` at `speed`, to the left, the pad turning with its path (its x along the motion).
- `wander`: a drive at up to `speed`, speeding up by at most `accel` m/s^2, its turn rate wandering (seeded) within
  +-`turn_rate` rad/s.
"""
from __future__ import annotations

import copy
import math
from dataclasses import dataclass

import numpy as np

KINDS = ('still', 'line', 'circle', 'wander')
WANDER_STEP = 0.01  # s
WANDER_TURN_TAU = 2.0  # s: how long the wandering turn rate keeps its direction


@dataclass(frozen=True)
class PadPose:
    """The pad in the floor's frame: position (x, y), yaw, and their rates."""

    x: float
    y: float
    yaw: float
    vx: float = 0.0
    vy: float = 0.0
    yaw_rate: float = 0.0

    @property
    def speed(self) -> float:
        """m/s over the floor."""
        return math.hypot(self.vx, self.vy)


STILL = PadPose(0.0, 0.0, 0.0)


class PadMotion:
    """The pad's pose over the floor against the flight clock; built from a scenario's `pad_motion` mapping."""

    def __init__(self, kind: str = 'still', speed: float = 0.0, half_length: float = 1.0, heading: float = 0.0,
                 radius: float = 1.0, turn_rate: float = 0.5, accel: float = 0.5, seed: int = 0,
                 start: float = 0.0):
        if kind not in KINDS:
            raise ValueError(f"pad_motion: kind {kind!r} is not one of {', '.join(KINDS)}")
        for name, value in (('speed', speed), ('half_length', half_length), ('radius', radius),
                            ('turn_rate', turn_rate), ('accel', accel), ('start', start)):
            positive = name in ('half_length', 'radius')
            if not math.isfinite(value) or value < 0 or (value == 0 and positive):
                raise ValueError(f'pad_motion: {name} must be {"above" if positive else "at least"} 0, got {value}')
        self.kind, self.speed, self.half_length, self.heading = kind, speed, half_length, heading
        self.radius, self.turn_rate, self.accel, self.start = radius, turn_rate, accel, start
        self._rng = np.random.default_rng(seed)
        self._wander = [(0.0, 0.0, 0.0, 0.0, 0.0)]  # (x, y, yaw, speed, turn rate) every WANDER_STEP

    @classmethod
    def from_mapping(cls, spec: dict | None) -> PadMotion:
        """From a scenario's `pad_motion` (None: still); ValueError names a bad key."""
        if not spec:
            return cls()
        if not isinstance(spec, dict):
            raise ValueError(f'pad_motion: expected a mapping, got {spec!r}')
        known = {'kind', 'speed', 'half_length', 'heading', 'radius', 'turn_rate', 'accel', 'seed', 'start'}
        unknown = sorted(set(spec) - known)
        if unknown:
            raise ValueError(f"pad_motion: unknown key {unknown[0]!r} (known: {', '.join(sorted(known))})")
        return cls(**spec)

    @property
    def moving(self) -> bool:
        """Whether the pad ever leaves the origin."""
        return self.kind != 'still' and self.speed > 0.0

    def pose(self, flight_time: float | None) -> PadPose:
        """The pad over the floor flight_time s after the first flight command (None: before it)."""
        if not self.moving or flight_time is None or flight_time <= self.start:
            return STILL
        t = flight_time - self.start
        if self.kind == 'line':
            L, w = self.half_length, self.speed / self.half_length
            s, ds = L * math.sin(w * t), self.speed * math.cos(w * t)
            c, sn = math.cos(self.heading), math.sin(self.heading)
            return PadPose(s * c, s * sn, 0.0, ds * c, ds * sn, 0.0)
        if self.kind == 'circle':
            R, theta = self.radius, self.speed * t / self.radius
            return PadPose(R * math.sin(theta), R - R * math.cos(theta), theta,
                           self.speed * math.cos(theta), self.speed * math.sin(theta), self.speed / R)
        return self._wandered(t)

    def _wandered(self, t: float) -> PadPose:
        """The wandering drive, integrated in WANDER_STEP steps as far as t."""
        k = int(t / WANDER_STEP)
        while len(self._wander) <= k + 1:
            x, y, yaw, v, r = self._wander[-1]
            v = min(self.speed, v + self.accel * WANDER_STEP)
            a = math.exp(-WANDER_STEP / WANDER_TURN_TAU)
            r = a * r + math.sqrt(1 - a * a) * self.turn_rate * float(self._rng.normal())
            r = max(-self.turn_rate, min(self.turn_rate, r))
            x, y, yaw = x + v * math.cos(yaw) * WANDER_STEP, y + v * math.sin(yaw) * WANDER_STEP, yaw + r * WANDER_STEP
            self._wander.append((x, y, yaw, v, r))
        x, y, yaw, v, r = self._wander[k]
        return PadPose(x, y, yaw, v * math.cos(yaw), v * math.sin(yaw), r)


def in_pad(state, pad: PadPose):
    """A copy of the drone's state (floor frame, drone sign: yaw = -psi) in the pad's frame at that instant: what
    the cameras see and the truth is taken in. Its velocity is the drone's relative to the pad."""
    if pad is STILL:
        return state
    out = copy.deepcopy(state)
    c, s = math.cos(pad.yaw), math.sin(pad.yaw)
    dx, dy = state.position[0] - pad.x, state.position[1] - pad.y
    out.position[0], out.position[1] = c * dx + s * dy, -s * dx + c * dy
    vx = state.velocity[0] - pad.vx + pad.yaw_rate * dy  # less the pad frame's own turning (omega x r)
    vy = state.velocity[1] - pad.vy - pad.yaw_rate * dx
    out.velocity[0], out.velocity[1] = c * vx + s * vy, -s * vx + c * vy
    out.psi = state.psi + pad.yaw  # the drone's yaw is -psi
    out.yaw_rate = state.yaw_rate + pad.yaw_rate
    return out
