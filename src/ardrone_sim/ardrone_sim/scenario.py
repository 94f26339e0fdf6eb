"""Simulator scenarios (config/sim/*.yaml): where the drone starts, the pad, noise levels, latencies and disturbances
(gusts, marker occlusions, navdata dropouts: disturbances.py). An unknown key is an error that names it."""
from __future__ import annotations

from dataclasses import dataclass, field, fields
from pathlib import Path

import yaml

from .disturbances import DisturbanceError, Disturbances


class ScenarioError(ValueError):
    """A scenario file that cannot be used; the message names the key."""


@dataclass
class SimScenario:
    pad: str = 'paper_130mm.yaml'       # a file in the pads folder, or a path
    start: list = field(default_factory=lambda: [-2.3, -1.5, 0.75])
    yaw: float = 0.0                    # rad, REP-103 (counter-clockwise from the pad's x axis)
    video_fps: float = 15.0
    video_latency: float = 0.1          # s
    image_noise: float = 2.0            # grey levels
    flow_sigma: float = 0.03            # m/s
    flow_bias: list = field(default_factory=lambda: [0.0, 0.0])
    attitude_sigma: float = 0.002       # rad
    accel_sigma: float = 0.1            # m/s^2
    sonar_sigma: float = 0.01           # m
    seed: int = 0
    gusts: list = field(default_factory=list)             # [{at: s, duration: s, velocity: [x, y] m/s}]
    occlusions: list = field(default_factory=list)        # [{at: s, duration: s, camera: front|bottom|both}]
    navdata_dropouts: list = field(default_factory=list)  # [{at: s, duration: s}]

    def disturbances(self) -> Disturbances:
        return Disturbances.parse(self.gusts, self.occlusions, self.navdata_dropouts)


def load_scenario(path: str | Path) -> SimScenario:
    try:
        data = yaml.safe_load(Path(path).read_text()) or {}
    except (OSError, yaml.YAMLError) as exc:
        raise ScenarioError(f'{path}: cannot read: {exc}') from exc
    if not isinstance(data, dict):
        raise ScenarioError(f'{path}: expected a mapping of scenario keys')
    known = {f.name: f for f in fields(SimScenario)}
    for key in data:
        if key not in known:
            raise ScenarioError(f'{path}: unknown key {key!r} (known: {", ".join(known)})')
    scenario = SimScenario(**data)
    for f in fields(SimScenario):
        value = getattr(scenario, f.name)
        wanted = {'float': (int, float), 'int': int, 'str': str, 'list': list}[f.type]
        if not isinstance(value, wanted) or isinstance(value, bool):
            raise ScenarioError(f'{path}: {f.name} must be a {f.type}, not {value!r}')
    if len(scenario.start) != 3 or len(scenario.flow_bias) != 2:
        raise ScenarioError(f'{path}: start needs [x, y, z] and flow_bias [x, y]')
    if scenario.video_fps <= 0 or scenario.video_latency < 0:
        raise ScenarioError(f'{path}: video_fps must be > 0 and video_latency >= 0')
    try:
        scenario.disturbances()
    except DisturbanceError as exc:
        raise ScenarioError(f'{path}: {exc}') from exc
    return scenario
