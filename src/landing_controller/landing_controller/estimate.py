"""What the controller flies on: landing/odom's estimate of the drone against the pad, with landing/pad's motion of
the pad."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class Estimate:
    """What landing/odom says: position in landing_pad, velocity against the pad, yaw, horizontal position sigma,
    stamp; and what landing/pad adds (zero for a still pad): the velocity of the pad's surface under the drone and
    the pad's own acceleration (its turn bends its velocity), both in the pad's axes."""

    t: float
    position: np.ndarray
    velocity: np.ndarray
    yaw: float
    sigma: float
    pad_velocity: np.ndarray = field(default_factory=lambda: np.zeros(2))
    pad_accel: np.ndarray = field(default_factory=lambda: np.zeros(2))

    @property
    def ground_velocity(self) -> np.ndarray:
        """The drone's horizontal velocity over the floor, in the pad's axes: what its tilt acts on."""
        return self.velocity[:2] + self.pad_velocity
