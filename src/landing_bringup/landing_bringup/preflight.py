"""The checks before a take-off, from what a few seconds of the driver's topics showed: the battery, the drone landed
and level, flat trim sent, navdata at its full rate, the link's loss and round trip, and each camera streaming at the
size of its calibration. Pure: preflight_run.py gathers the Observations over ROS; this judges them."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

CAMERAS = ('front', 'bottom')
CHECKS = ('battery', 'landed', 'level', 'flat_trim', 'navdata_rate', 'link_loss', 'link_latency',
          *(name for c in CAMERAS for name in (f'video_{c}', f'calibration_{c}')))


@dataclass(frozen=True)
class Limits:
    """What a check needs to pass."""

    battery_min: float = 0.3  # fraction: a landing of up to 150 s and its failsafe, with the controller's 15 % after
    navdata_share: float = 0.8  # of the rate the driver asked for (200 Hz full, 15 Hz demo)
    loss_max: float = 0.02  # of the navdata packets, from their sequence numbers
    round_trip_max: float = 0.1  # s, median CONFIG to ACK
    tilt_max: float = math.radians(5.0)  # roll or pitch on the ground
    fps_min: float = 8.0  # frames per second of a camera while selected


@dataclass
class CameraSeen:
    """One camera while it was selected: frames, over how long, the image size and its camera_info's size."""

    frames: int = 0
    seconds: float = 0.0
    size: tuple[int, int] | None = None
    calibration: tuple[int, int] | None = None


@dataclass
class Observations:
    """What the driver's topics showed over the window."""

    battery: float | None = None  # fraction
    states: set[str] = field(default_factory=set)
    tilt: float | None = None  # rad: the largest roll or pitch seen
    flat_trim: str | None = None  # the driver's answer (None: not asked, or no answer)
    flat_trim_sent: bool = False
    navdata_packets: int = 0  # received in the window
    navdata_missing: int = 0  # skipped sequence numbers in the window
    navdata_seconds: float = 0.0
    navdata_expected_hz: float = 200.0
    round_trips: list[float] = field(default_factory=list)  # s
    cameras: dict[str, CameraSeen] = field(default_factory=lambda: {c: CameraSeen() for c in CAMERAS})


@dataclass(frozen=True)
class Check:
    """One check: its name (for --skip-check), whether it passed, the value seen and what it needs."""

    name: str
    passed: bool
    value: str
    needs: str


def evaluate(o: Observations, limits: Limits = Limits()) -> list[Check]:
    """Every check of CHECKS, in that order."""
    checks = [_battery(o, limits), _landed(o), _level(o, limits), _flat_trim(o), _navdata(o, limits),
              *_link(o, limits)]
    for camera in CAMERAS:
        checks += _camera(camera, o.cameras[camera], limits)
    return checks


def _battery(o: Observations, limits: Limits) -> Check:
    value = 'no ardrone/battery' if o.battery is None else f'{100 * o.battery:.0f} %'
    return Check('battery', o.battery is not None and o.battery >= limits.battery_min, value,
                 f'at least {100 * limits.battery_min:.0f} %')


def _landed(o: Observations) -> Check:
    value = ', '.join(sorted(o.states)) or 'no ardrone/state'
    return Check('landed', o.states == {'landed'}, value, 'landed throughout')


def _level(o: Observations, limits: Limits) -> Check:
    value = 'no ardrone/imu' if o.tilt is None else f'{math.degrees(o.tilt):.1f} deg'
    return Check('level', o.tilt is not None and o.tilt <= limits.tilt_max, value,
                 f'roll and pitch within {math.degrees(limits.tilt_max):.0f} deg')


def _flat_trim(o: Observations) -> Check:
    return Check('flat_trim', o.flat_trim_sent, o.flat_trim or 'no answer from ardrone/flat_trim',
                 'sent on the ground')


def _navdata(o: Observations, limits: Limits) -> Check:
    rate = o.navdata_packets / o.navdata_seconds if o.navdata_seconds > 0 else 0.0
    need = limits.navdata_share * o.navdata_expected_hz
    return Check('navdata_rate', rate >= need, f'{rate:.0f} Hz', f'at least {need:.0f} Hz '
                 f'({100 * limits.navdata_share:.0f} % of {o.navdata_expected_hz:.0f})')


def _link(o: Observations, limits: Limits) -> list[Check]:
    sent = o.navdata_packets + o.navdata_missing
    loss = o.navdata_missing / sent if sent else None
    loss_check = Check('link_loss', loss is not None and loss <= limits.loss_max,
                       'no navdata' if loss is None else f'{100 * loss:.1f} % of {sent} navdata packets lost',
                       f'at most {100 * limits.loss_max:.0f} %')
    if o.round_trips:
        ordered = sorted(o.round_trips)
        median = ordered[len(ordered) // 2]
        value = f'{1000 * median:.0f} ms median, {1000 * ordered[-1]:.0f} ms max of {len(ordered)} round trips'
    else:
        median, value = None, 'no CONFIG acknowledged'
    latency = Check('link_latency', median is not None and median <= limits.round_trip_max, value,
                    f'median at most {1000 * limits.round_trip_max:.0f} ms')
    return [loss_check, latency]


def _camera(camera: str, seen: CameraSeen, limits: Limits) -> list[Check]:
    fps = seen.frames / seen.seconds if seen.seconds > 0 else 0.0
    size = 'no image' if seen.size is None else f'{seen.size[0]}x{seen.size[1]}'
    video = Check(f'video_{camera}', fps >= limits.fps_min, f'{fps:.1f} fps, {size}', f'at least '
                  f'{limits.fps_min:.0f} fps')
    if seen.size is None or seen.calibration is None:
        fits, value = False, f'{size}, no camera_info'
    else:
        fits = seen.size == seen.calibration
        value = (f'the image {size}, its camera_info {seen.calibration[0]}x{seen.calibration[1]}'
                 + ('' if fits else f' (the {camera} calibration does not fit the stream)'))
    return [video, Check(f'calibration_{camera}', fits, value, "the calibration's size (or a scaling of it)")]


def verdict(checks: list[Check], skipped: set[str]) -> tuple[bool, list[str]]:
    """Whether the take-off may go ahead (every check passed or skipped), and a line per check."""
    lines = []
    for c in checks:
        mark = 'skipped' if c.name in skipped else 'ok' if c.passed else 'FAILED'
        lines.append(f'  {mark:7} {c.name:18} {c.value} (needs {c.needs})')
    return all(c.passed or c.name in skipped for c in checks), lines
