"""The plots of a run folder, from a report's series (live or from a bag): the paper's Fig. 5 (x, y, z against time:
vision, filter, truth, and the commands) and a top-down view of the trajectory."""
from __future__ import annotations

from pathlib import Path

from landing_bag.series import Command, typed

# Series key -> line style and label; the *_recorded ones are a replay's originals, drawn beside the new estimates.
LINES = (('truth', 'k-', 'truth'), ('odom_recorded', 'c--', 'filter (recorded)'), ('odom', 'b-', 'filter'),
         ('vision_recorded', 'm.', 'vision (recorded)'), ('vision', 'r.', 'vision'))


def write_plots(s: dict, run_dir: Path) -> None:
    """xyz.png (x, y, z against time: truth, filter, vision; the commands; the phases) and top_down.png."""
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
    fig, ax = plt.subplots(figsize=(6, 6))
    for key, style, label in LINES:
        if s.get(key):
            ax.plot([r.x for r in s[key]], [r.y for r in s[key]], style, label=label, markersize=3)
    ax.plot([0], [0], 'gs', markersize=10, label='pad')
    ax.set_aspect('equal')
    ax.grid(True)
    ax.legend()
    ax.set_xlabel('x (m)')
    ax.set_ylabel('y (m)')
    fig.savefig(run_dir / 'top_down.png', dpi=80)
    plt.close('all')

