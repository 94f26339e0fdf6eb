"""A run's report: report.json (the summary, the series, the arguments) and the plots, and what the ground truth
shows went dangerously."""
from __future__ import annotations

import bisect
import json
import math
from pathlib import Path

from aruco_pose.pad import load_pad
from landing_bag.series import typed

from .plots import write_plots

UNSAFE_RADIUS = 0.25  # m: touching down farther than this from the pad centre misses a pad of the paper's size
GROUND = 0.06         # m: base_link this low is the skids on the ground
TRUTH_GAP = 0.5       # s: a truth sample farther than this from the touchdown does not give its error
FLY_AWAY = 6.0        # m from where it started: landing_controller's default geofence (a room's)


def _over_the_floor(truth: list, pad: list) -> list[tuple[float, float]]:
    """The drone's track over the floor: the truth (in the pad's frame) placed by the pad's pose of its time (the
    simulator's sim/pad; none: a still pad, whose frame is the floor's)."""
    if not pad:
        return [(r.x, r.y) for r in truth]
    times = [p.t for p in pad]
    track = []
    for r in truth:
        p = pad[max(0, bisect.bisect_right(times, r.t) - 1)]
        c, s = math.cos(p.yaw), math.sin(p.yaw)
        track.append((p.x + c * r.x - s * r.y, p.y + s * r.x + c * r.y))
    return track


def unsafe_events(s: dict, landing_error: float | None, geofence: float = FLY_AWAY) -> list[str]:
    """What the ground truth shows went dangerously: ground contact before the land command, touching down off the
    pad, flying farther than the geofence from where it started, an emergency."""
    s = typed(s)
    truth = s['truth']
    events = []
    if not truth:
        return events
    # The first land command; a series without them (an older report, a bag) counts from the touchdown phase.
    ended = next((c.t for c in s['phase'] if c.phase in ('landed', 'aborted')), math.inf)
    land_at = min([ended, *s['land']]) if s.get('land') else next(
        (c.t for c in s['phase'] if c.phase in ('touchdown', 'landed', 'aborted')), math.inf)
    airborne = next((r.t for r in truth if r.z > 0.2), None)
    if airborne is not None and any(airborne < r.t < land_at and r.z < GROUND for r in truth):
        events.append('touched the ground before the land command')
    if landing_error is not None and landing_error > UNSAFE_RADIUS:
        events.append(f'touched down {landing_error:.2f} m from the pad centre')
    track = _over_the_floor(truth, s.get('pad') or [])
    farthest = max(math.hypot(x - track[0][0], y - track[0][1]) for x, y in track)
    if farthest > geofence:
        events.append(f'flew {farthest:.1f} m from where it started')
    if any(r.emergency for r in truth):
        events.append('the drone went into emergency')
    return events


def _carrier_range(pad_file: str | None) -> float:
    """How far the pad's carrier may drive (0: a still pad, or none given): the controller's fence grows by as much,
    since the drone follows the pad, and so does what counts as flying away."""
    if not pad_file:
        return 0.0
    carrier = load_pad(pad_file).carrier
    return carrier.range if carrier else 0.0


def report(s: dict, outcome: str, code: int, args, run_dir: Path, extra: dict | None = None,
           pad_file: str | None = None) -> dict:
    """report.json (the summary, the series, the arguments, and extra) and the plots (of the pad of pad_file, or the
    paper's); returns the summary."""
    phases = s['phase']
    start = next((t for t, p in phases if p not in ('idle',)), None)
    end = next((t for t, p in phases if p == 'landed'), None)
    error = touchdown = pad_speed = None
    events = list(s.get('events', []))
    at = min(s['truth'], key=lambda r: abs(r.t - end)) if code == 0 and s['truth'] and end is not None else None
    if at is not None and abs(at.t - end) > TRUTH_GAP:  # a starved simulator: the truth is not of the touchdown
        events.append((end, f'no ground truth at touchdown (the nearest {abs(at.t - end):.1f} s away): no error'))
        at = None
    if at is not None:  # where the drone was when the controller declared it landed, in the pad's frame then
        error, touchdown = math.hypot(at.x, at.y), [round(at.x, 4), round(at.y, 4)]
        if s.get('pad'):  # a pad that moves (the simulator's sim/pad): its speed over the floor then
            pad = min(s['pad'], key=lambda r: abs(r[0] - end))
            pad_speed = round(math.hypot(pad[5], pad[6]), 3)
    summary = {'outcome': outcome, 'exit_code': code,
               'landing_error_m': None if error is None else round(error, 4), 'touchdown_m': touchdown,
               'unsafe': unsafe_events(s, error, FLY_AWAY + _carrier_range(pad_file)),
               'time_s': None if start is None or end is None else round(end - start, 2),
               'phases': [(round(t, 2), p) for t, p in phases],
               'events': [(round(t, 2), e) for t, e in events],
               'vision_delay_s': round(s['vision_delay'][-1][1], 3) if s.get('vision_delay') else None,
               'pad_speed_mps': pad_speed}
    run_dir.mkdir(parents=True, exist_ok=True)
    content = {'summary': summary, 'series': s, 'arguments': vars(args), **(extra or {})}
    (run_dir / 'report.json').write_text(json.dumps(content, default=str))
    if not args.no_plots:
        write_plots(s, run_dir, pad_file)
    return summary
