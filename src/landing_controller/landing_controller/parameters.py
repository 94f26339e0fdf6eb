"""The controller's parameters without ROS: ControllerConfig's and DroneLimits' fields (their param() metadata is
the one source of each default, unit, range and meaning) and the control rate; the config they make. The node
declares them; the lockstep run reads the same names from the YAML."""
from __future__ import annotations

from landing_common.parameters import Spec, build, specs_of

from .guidance import DroneLimits
from .config import ControllerConfig

RATE = Spec('rate', 25.0, 'rate of the control loop', unit='Hz', range=(1.0, 200.0))


def parameter_specs() -> list[Spec]:
    """Every parameter of landing_controller, in declaration order."""
    return specs_of(ControllerConfig) + specs_of(DroneLimits) + [RATE]


def controller_config(values: dict) -> ControllerConfig:
    """The config of the values parameter_specs names (rate aside); ValueError naming a parameter that does not
    fit."""
    return build(ControllerConfig, values, limits=build(DroneLimits, values))
