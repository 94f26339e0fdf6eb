"""The plots of a run folder, from a report's series (live or from a bag): the paper's Fig. 5 (x, y, z against time:
vision, filter, truth, and the commands) and a top-down view of the landing in the pad's frame: the track coloured by
phase, the sheet and its markers to scale, the touchdown with its error, and the last half metre beside it."""
from __future__ import annotations

from pathlib import Path

from aruco_pose.pad import Pad, PadError, PadMarker, load_pad
from landing_bag.series import Command, typed

# Series key -> line style and label; the *_recorded ones are a replay's originals, drawn beside the new estimates.
LINES = (('truth', 'k-', 'truth'), ('odom_recorded', 'c--', 'filter (recorded)'), ('odom', 'b-', 'filter'),
         ('vision_recorded', 'm.', 'vision (recorded)'), ('vision', 'r.', 'vision'))


# The paper's pad, drawn when a run does not say which pad it flew to: one 130 mm marker on an A4 sheet.
PAPER_PAD = Pad('DICT_ARUCO_ORIGINAL', (PadMarker(42, 0.13, (0.0, 0.0), 0.0),))
SHEET = (0.21, 0.297)  # m, the printed sheet the markers lie on (A4, its long side along the pad's y)
CLOSE = 0.25           # m, half the side of the last-half-metre view


def write_plots(s: dict, run_dir: Path, pad_file: str | None = None) -> None:
    """xyz.png (x, y, z against time: truth, filter, vision; the commands; the phases) and top_down.png (the pad of
    pad_file, or the paper's)."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    s = typed(s)
    fig, axes = plt.subplots(4, 1, figsize=(9, 10), sharex=True)
    for i, axis in enumerate('xyz'):
        for key, style, label in LINES:
            if s.get(key):
                axes[i].plot([r.t for r in s[key]], [getattr(r, axis) for r in s[key]], style, label=label,
                             markersize=3)
        axes[i].set_ylabel(f'{axis} (m)')
        axes[i].grid(True)
    axes[0].legend()
    if s.get('cmd'):
        for name in Command._fields[1:]:
            axes[3].plot([r.t for r in s['cmd']], [getattr(r, name) for r in s['cmd']], label=name)
        axes[3].legend()
    axes[3].set_ylabel('cmd_vel')
    axes[3].set_xlabel('time (s)')
    for t, phase in s.get('phase', []):
        for axis in axes:
            axis.axvline(t, color='0.8', linewidth=0.8)
        axes[0].text(t, axes[0].get_ylim()[1], phase, fontsize=7, rotation=90, va='top')
    fig.tight_layout()
    fig.savefig(run_dir / 'xyz.png', dpi=80)
    _top_down(plt, s, _pad(pad_file), run_dir / 'top_down.png')
    plt.close('all')


def _pad(pad_file: str | None) -> tuple[Pad, str]:
    """The pad to draw and its label: pad_file's, or the paper's when there is none or it cannot be read."""
    if pad_file:
        try:
            return load_pad(pad_file), Path(pad_file).name
        except PadError:
            pass
    return PAPER_PAD, "the paper's 130 mm marker"


def touchdown(s: dict) -> tuple[tuple[float, float], str] | None:
    """Where the drone touched down in the pad's frame, and what says so: the truth at the moment it was declared
    landed (a simulation), else the last vision fix before it (a real drone); None when it never landed."""
    landed = next((c.t for c in s.get('phase', []) if c.phase == 'landed'), None)
    if landed is None:
        return None
    if s.get('truth'):
        at = min(s['truth'], key=lambda r: abs(r.t - landed))
        return (at.x, at.y), 'truth'
    fixes = [f for f in s.get('vision', []) if f.t <= landed]
    if fixes:
        return (fixes[-1].x, fixes[-1].y), f'last fix, {landed - fixes[-1].t:.1f} s before, at {fixes[-1].z:.2f} m'
    return None


def _top_down(plt, s: dict, pad: tuple[Pad, str], path: Path) -> None:
    """The whole track (square, so never a thin strip) beside the last half metre, both to scale."""
    from matplotlib.collections import LineCollection
    from matplotlib.patches import Polygon, Rectangle
    track_key = 'truth' if s.get('truth') else 'odom'
    track = s.get(track_key) or []
    phases = [c for c in s.get('phase', []) if c.phase not in ('idle', 'landed')]
    names = list(dict.fromkeys(c.phase for c in phases))
    colours = {name: plt.get_cmap('tab10')(k % 10) for k, name in enumerate(names)}
    down = touchdown(s)
    fig, (whole, close) = plt.subplots(1, 2, figsize=(12, 6.4))
    for ax, span in ((whole, None), (close, CLOSE)):
        ax.add_patch(Rectangle((-SHEET[0] / 2, -SHEET[1] / 2), *SHEET, facecolor='0.93', edgecolor='0.5',
                               label='sheet (A4)'))
        for k, marker in enumerate(pad[0].markers):
            ax.add_patch(Polygon(marker.corners()[:, :2], closed=True, facecolor='0.2', alpha=0.45,
                                 label=f'marker ({pad[1]})' if k == 0 else None))
        for key, style, label in LINES:
            if key not in (track_key, 'truth') and s.get(key):
                ax.plot([r.x for r in s[key]], [r.y for r in s[key]], style, label=label, markersize=2,
                        linewidth=0.8, alpha=0.6)
        ax.plot([r.x for r in track], [r.y for r in track], '-', color='0.3', linewidth=0.8)
        landed = next((c.t for c in s.get('phase', []) if c.phase == 'landed'), float('inf'))
        for k, change in enumerate(phases):
            end = phases[k + 1].t if k + 1 < len(phases) else landed
            points = [(r.x, r.y) for r in track if change.t <= r.t <= end]
            if len(points) > 1:
                segments = LineCollection([points], colors=[colours[change.phase]], linewidths=2.2,
                                          label=f'{change.phase} ({track_key})' if change.phase not in
                                          {c.phase for c in phases[:k]} else None)
                ax.add_collection(segments)
        if down is not None:
            (x, y), source = down
            ax.plot([x], [y], 'X', color='crimson', markersize=11, markeredgecolor='white',
                    label=f'touchdown: {100 * (x * x + y * y) ** 0.5:.1f} cm from the centre ({source})')
        ax.set_aspect('equal')
        ax.grid(True, linewidth=0.5)
        ax.set_xlabel('x in landing_pad (m)')
        ax.set_ylabel('y in landing_pad (m)')
        if span is None:
            _square_limits(ax, [(r.x, r.y) for r in track] + [(0.0, 0.0)])
            ax.set_title('the landing, from above')
        else:
            ax.set_xlim(-span, span)
            ax.set_ylim(-span, span)
            ax.set_title('the last half metre')
    handles, labels = close.get_legend_handles_labels()
    fig.legend(handles, labels, loc='lower center', ncol=3, fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0.15, 1, 0.97))
    fig.savefig(path, dpi=80)


def _square_limits(ax, points: list[tuple[float, float]]) -> None:
    """Equal, square limits around every point with a margin: a long straight track is not squeezed into a strip."""
    xs, ys = [p[0] for p in points], [p[1] for p in points]
    half = max(max(xs) - min(xs), max(ys) - min(ys), 0.5) / 2 * 1.15
    cx, cy = (max(xs) + min(xs)) / 2, (max(ys) + min(ys)) / 2
    ax.set_xlim(cx - half, cx + half)
    ax.set_ylim(cy - half, cy + half)
