"""What a scenario does to the drone while it flies: gusts of wind, marker occlusion windows, navdata dropouts, link
drops (the Wi-Fi gone both ways: AT commands, navdata and video) and video stalls (frames held up, then delivered).

Each is a window of `duration` seconds starting `at` seconds after the flight clock starts: the first progressive
command (PCMD with the progressive flag) the drone receives, which is when a landing starts moving it. An occlusion
or a link drop with `within` starts `at` seconds after the drone first comes that close to the pad instead (a marker
hidden at a place of the approach, whatever the time it takes to get there); a link drop's `below` adds that the
drone is also lower than that (m): a drop in the descent or the touchdown, over the pad.
"""
from __future__ import annotations

from dataclasses import dataclass, field, fields

import numpy as np

CAMERAS = ('front', 'bottom', 'both')


class DisturbanceError(ValueError):
    """A disturbance entry that cannot be used; the message names the entry and the key."""


@dataclass(frozen=True)
class Window:
    """A time window from the landing's first movement command: at, for duration (s)."""
    at: float
    duration: float

    def active(self, t: float | None) -> bool:
        """Whether flight time t falls in the window (None: the flight has not started)."""
        return t is not None and self.at <= t < self.at + self.duration


@dataclass(frozen=True)
class Gust(Window):
    """Wind added over a window."""
    velocity: tuple = (0.0, 0.0)   # m/s, the air's velocity in the pad's x, y


@dataclass(frozen=True)
class Occlusion(Window):
    """A window in which a camera does not see the pad's markers."""
    camera: str = 'both'           # front, bottom or both: that camera sees the pad without its markers
    within: float | None = None    # m: from the drone's first coming this close to the pad (horizontally)


@dataclass(frozen=True)
class Dropout(Window):
    """No navdata packet leaves the drone (as over a lossy link: the sequence numbers still advance)."""


@dataclass(frozen=True)
class LinkDrop(Window):
    """The Wi-Fi link gone both ways: no AT command reaches the drone, no navdata or video frame leaves it."""
    within: float | None = None    # m: from the drone's first coming this close to the pad (horizontally)
    below: float | None = None     # m: and lower than this


@dataclass(frozen=True)
class VideoStall(Window):
    """The video stream held up: frames captured in the window arrive together at its end (TCP delivers late)."""


def _window(kind: type, name: str, entry, k: int) -> Window:
    where = f'{name}[{k}]'
    if not isinstance(entry, dict):
        raise DisturbanceError(f'{where}: expected a mapping with at and duration')
    known = [f.name for f in fields(kind)]
    for key in entry:
        if key not in known:
            raise DisturbanceError(f'{where}: unknown key {key!r} (known: {", ".join(known)})')
    for key in ('at', 'duration'):
        if not isinstance(entry.get(key), (int, float)) or entry[key] < 0:
            raise DisturbanceError(f'{where}: {key} must be a number of seconds >= 0')
    values = dict(entry)
    if kind is Gust:
        velocity = values.get('velocity', (0.0, 0.0))
        if len(velocity) != 2 or not all(isinstance(v, (int, float)) for v in velocity):
            raise DisturbanceError(f'{where}: velocity needs [x, y] in m/s')
        values['velocity'] = tuple(float(v) for v in velocity)
    if kind is Occlusion and values.get('camera', 'both') not in CAMERAS:
        raise DisturbanceError(f'{where}: camera must be one of {", ".join(CAMERAS)}')
    for key in ('within', 'below'):
        value = values.get(key)
        if value is not None and (not isinstance(value, (int, float)) or value <= 0):
            raise DisturbanceError(f'{where}: {key} must be a distance in m > 0')
    return kind(**values)


@dataclass
class Disturbances:
    """A scenario's timed events: gusts, occlusions, navdata dropouts, link drops and video stalls."""
    gusts: list = field(default_factory=list)
    occlusions: list = field(default_factory=list)
    navdata_dropouts: list = field(default_factory=list)
    link_drops: list = field(default_factory=list)
    video_stalls: list = field(default_factory=list)
    _reached: dict = field(default_factory=dict, repr=False, compare=False)  # occlusion index -> flight time
    _dropped_from: dict = field(default_factory=dict, repr=False, compare=False)  # link drop index -> flight time

    @classmethod
    def parse(cls, gusts, occlusions, navdata_dropouts, link_drops=(), video_stalls=()) -> Disturbances:
        """From the scenario's lists of mappings; raises DisturbanceError naming the bad entry."""
        lists = {'gusts': (Gust, gusts), 'occlusions': (Occlusion, occlusions),
                 'navdata_dropouts': (Dropout, navdata_dropouts), 'link_drops': (LinkDrop, list(link_drops)),
                 'video_stalls': (VideoStall, list(video_stalls))}
        parsed = {}
        for name, (kind, entries) in lists.items():
            if not isinstance(entries, list):
                raise DisturbanceError(f'{name}: expected a list of windows')
            parsed[name] = [_window(kind, name, e, k) for k, e in enumerate(entries)]
        return cls(**parsed)

    def wind(self, t: float | None) -> np.ndarray:
        """The air's velocity (x, y) at flight time t: the sum of the active gusts."""
        total = np.zeros(2)
        for gust in self.gusts:
            if gust.active(t):
                total += gust.velocity
        return total

    def occluded(self, channel: int, t: float | None, distance: float | None = None) -> bool:
        """Whether camera channel (0 front, 1 bottom) sees the markers hidden at flight time t, the drone distance
        m from the pad (horizontally; an occlusion with `within` starts from its first frame that close)."""
        camera = ('front', 'bottom')[channel]
        hidden = False
        for k, o in enumerate(self.occlusions):
            if o.within is not None and k not in self._reached and t is not None and distance is not None \
                    and distance <= o.within:
                self._reached[k] = t
            if o.camera not in (camera, 'both'):
                continue
            if o.within is None:
                hidden = hidden or o.active(t)
            elif k in self._reached:
                hidden = hidden or o.active(t - self._reached[k])
        return hidden

    def navdata_lost(self, t: float | None) -> bool:
        """Whether no navdata is sent at flight time t."""
        return any(d.active(t) for d in self.navdata_dropouts)

    def link_down(self, t: float | None, distance: float | None = None, height: float | None = None) -> bool:
        """Whether the link is gone at flight time t, the drone distance m from the pad (horizontally) and height m
        up (a drop with `within` or `below` starts from the first moment both hold)."""
        down = False
        for k, d in enumerate(self.link_drops):
            if d.within is None and d.below is None:
                down = down or d.active(t)
                continue
            if k not in self._dropped_from and t is not None and distance is not None and height is not None \
                    and distance <= (d.within or float('inf')) and height < (d.below or float('inf')):
                self._dropped_from[k] = t
            down = down or (k in self._dropped_from and d.active(t - self._dropped_from[k]))
        return down

    def video_held_until(self, t: float | None) -> float | None:
        """The flight time a frame captured at t is held until (the end of its stall), None when none holds it."""
        ends = [s.at + s.duration for s in self.video_stalls if s.active(t)]
        return max(ends) if ends else None
