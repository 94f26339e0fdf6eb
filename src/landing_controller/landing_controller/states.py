"""The landing's vocabulary: its phases (landing/phase's strings), the one-shot actions a step may ask for, what a
step decides, and the cameras' reach the phases plan with."""
from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum

from .guidance import Command


class Phase(str, Enum):
    """The landing's phases: landing/phase publishes these strings."""

    IDLE = 'idle'
    TAKEOFF = 'takeoff'
    SEARCH = 'search'
    APPROACH = 'approach'
    ALIGN = 'align'
    RELOCATE = 'relocate'
    DESCEND = 'descend'
    TOUCHDOWN = 'touchdown'
    LANDED = 'landed'
    ABORTED = 'aborted'

    __str__ = str.__str__
    __format__ = str.__format__


class Action(str, Enum):
    """What a step asks the node to do once, beside its command."""

    TAKEOFF = 'takeoff'
    LAND = 'land'
    HOVER = 'hover'
    CAMERA_FRONT = 'camera_front'
    CAMERA_BOTTOM = 'camera_bottom'

    __str__ = str.__str__
    __format__ = str.__format__


FRONT_CAMERA_AHEAD = 0.21  # m: the front camera ahead of base_link (the mounting in config/landing.yaml)
BOTTOM_REACH = 0.45  # m per m of height: the farthest the bottom camera sees to a side (24 degrees, its calibration)
FRONT_NEAREST = 1.2  # m: the front camera reads the pad no nearer, from any search height (bench_search_view)
FRONT_READ_BELOW = 0.21  # rad below the horizon where it reads the marker best (10-15 degrees, bench_search_view)
HOLDING = (Phase.ALIGN, Phase.DESCEND, Phase.TOUCHDOWN)  # phases over the pad: guidance keeps its integral between them
FLYING_ON_ESTIMATE = (Phase.APPROACH, Phase.ALIGN, Phase.RELOCATE, Phase.DESCEND)  # a stale estimate: hover


@dataclass
class Decision:
    """What to do now: the command, one-shot actions (takeoff, land, camera_front, camera_bottom), the phase, and
    what happened within it worth a log line (a dropout and its end)."""

    command: Command
    actions: list[Action]
    phase: Phase
    reason: str = ''
    events: list[str] = field(default_factory=list)
