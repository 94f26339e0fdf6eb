"""Campaigns: many independent trials run in parallel on Dask distributed, and what they add up to.

Dask distributed rather than Ray: it is pure Python (two small wheels, no separate raylet or object store), starts
local worker processes in under a second, and the same code reaches a cluster through its scheduler's address
(`dask scheduler` on one machine, `dask worker tcp://HOST:8786` on each of the others, with this workspace installed
and its env.sh sourced). A trial is a plain function of picklable arguments that returns a dict; trials that raise
are kept as failures with their error, never lost.

The summary of a set of trials: success rate with its 95 % Wilson interval, landing error and time percentiles, unsafe
events and aborts, mean time per phase (per landed trial, so they add up to the mean time); the plots: error histogram,
touchdown points over the pad, time per phase."""
from __future__ import annotations

import math
import os
import sys
import time
from collections import defaultdict
from pathlib import Path
from typing import Callable, Iterable

import numpy as np

from landing_common.reports import print_and_write

PAD_SIZE = 0.13  # m, the paper's marker, drawn under the touchdown points


class Campaign:
    """A Dask client for the trials: local worker processes (one thread each, as many as asked, default one per
    core), or the cluster whose scheduler is at address."""

    def __init__(self, address: str | None = None, workers: int | None = None):
        import dask
        from distributed import Client, LocalCluster
        self._cluster = None
        if address:
            self.client = Client(address)
        else:
            # Dask starts its workers with MALLOC_TRIM_THRESHOLD_=65536, which every landing started from them
            # inherits: glibc then hands each frame's arrays back to the kernel and faults them in again, and a
            # lockstep landing took twice as long (half of it in the kernel). Not for these workers.
            dask.config.set({'distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_': None})
            self._cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1,
                                         processes=True, dashboard_address=None, silence_logs=40)
            self.client = Client(self._cluster)

    @property
    def workers(self) -> int:
        """How many workers the cluster has."""
        return len(self.client.scheduler_info(n_workers=-1)['workers'])

    def map(self, trial: Callable[..., dict], items: Iterable, label: str) -> list[dict]:
        """trial(item) for every item, in parallel; the results in the items' order (a trial that raised: a dict
        with its error under 'failed'). A progress bar on stderr meanwhile."""
        from distributed import as_completed
        items = list(items)
        futures = self.client.map(trial, items, pure=False)
        index = {future.key: k for k, future in enumerate(futures)}
        results: list[dict] = [{} for _ in items]
        progress = Progress(label, len(items))
        for future in as_completed(futures):
            error = future.exception()
            results[index[future.key]] = (future.result() if error is None
                                          else {'failed': f'{type(error).__name__}: {error}'})
            progress.step()
        progress.close()
        return results

    def close(self) -> None:
        """Close the client and the local cluster, if one was started."""
        self.client.close()
        if self._cluster is not None:
            self._cluster.close()

    def __enter__(self) -> Campaign:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


class Progress:
    """label [#####.......] 37/100  12.3/min  1:05 left, redrawn on stderr."""

    def __init__(self, label: str, total: int, width: int = 30):
        self.label, self.total, self.width = label, total, width
        self.done, self.started, self._drawn = 0, time.monotonic(), -math.inf
        self._draw()

    def step(self) -> None:
        """One more trial done (redrawn at most twice a second)."""
        self.done += 1
        if self.done == self.total or time.monotonic() - self._drawn >= 0.5:  # at most twice a second
            self._draw()

    def _draw(self) -> None:
        self._drawn = time.monotonic()
        filled = int(self.width * self.done / max(self.total, 1))
        elapsed = self._drawn - self.started
        rate = self.done / elapsed * 60 if self.done and elapsed > 0 else 0.0
        left = (self.total - self.done) / (rate / 60) if rate else math.nan
        eta = '' if math.isnan(left) else f'  {int(left // 60)}:{int(left % 60):02d} left'
        print(f'\r{self.label:28} [{"#" * filled}{"." * (self.width - filled)}] {self.done}/{self.total}'
              f'  {rate:.1f}/min{eta}   ', end='', file=sys.stderr, flush=True)

    def close(self) -> None:
        """End the bar's line."""
        print(file=sys.stderr, flush=True)


def wilson(successes: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """The Wilson score interval of a success rate (95 % by default): right at 0 and n successes too."""
    if n == 0:
        return 0.0, 1.0
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return max(0.0, centre - half), min(1.0, centre + half)


def _percentiles(values: list[float]) -> dict | None:
    if not values:
        return None
    v = np.asarray(values, float)
    return {'mean': float(v.mean()), 'p50': float(np.percentile(v, 50)), 'p90': float(np.percentile(v, 90)),
            'p95': float(np.percentile(v, 95)), 'max': float(v.max())}


def summarise(trials: list[dict]) -> dict:
    """A set of trials, each {landed, error_m, time_s, touchdown [x, y], unsafe (list of events), aborted,
    phases [(t, phase)], failed (an error, if the trial raised), dropouts (front-camera dropouts, if counted)}, as
    the figures a campaign reports."""
    landed = [t for t in trials if t.get('landed')]
    counted = [t for t in trials if t.get('dropouts') is not None]
    low, high = wilson(len(landed), len(trials))
    per_phase = defaultdict(list)
    for t in landed:
        spent = defaultdict(float)
        for (t0, phase, *_), (t1, *_) in zip(t['phases'], t['phases'][1:]):
            if phase != 'idle':
                spent[phase] += t1 - t0
        for phase, seconds in spent.items():
            per_phase[phase].append(seconds)
    return {'runs': len(trials), 'landed': len(landed), 'success_rate': len(landed) / max(len(trials), 1),
            'success_ci95': [low, high],
            'unsafe': sum(bool(t.get('unsafe')) for t in trials),
            'unsafe_events': [t['unsafe'] for t in trials if t.get('unsafe')],
            'aborted': sum(bool(t.get('aborted')) for t in trials),
            'failed': [t['failed'] for t in trials if t.get('failed')],
            'error_m': _percentiles([t['error_m'] for t in landed if t.get('error_m') is not None]),
            'time_s': _percentiles([t['time_s'] for t in landed if t.get('time_s') is not None]),
            'phase_mean_s': {k: float(np.sum(v)) / len(landed) for k, v in per_phase.items()},  # they add up
            'phase_s': {k: [float(x) for x in v] for k, v in per_phase.items()},
            'dropouts': None if not counted else {
                'total': sum(t['dropouts'] for t in counted), 'trials': sum(t['dropouts'] > 0 for t in counted),
                'aborted_after': sum(t['dropouts'] > 0 and bool(t.get('aborted')) for t in counted)}}


def table(sets: dict[str, dict], paper: dict) -> str:
    """The summaries side by side, with the paper's line."""
    width = max([len(k) for k in sets] + [12])

    def cm(r, key):
        return '-' if r['error_m'] is None else f'{100 * r["error_m"][key]:.1f}'

    def s(r, key):
        return '-' if r['time_s'] is None else f'{r["time_s"][key]:.1f}'

    lines = [f'{"set":{width}} {"runs":>5} {"landed":>7} {"95% CI":>13} {"unsafe":>6} {"aborts":>6} '
             f'{"error cm: mean":>14} {"p50":>5} {"p95":>5} {"max":>5} {"time s: mean":>12} {"p50":>5} {"p95":>5}']
    for name, r in sets.items():
        low, high = r['success_ci95']
        lines.append(f'{name:{width}} {r["runs"]:5d} {100 * r["success_rate"]:6.1f}% '
                     f'{f"{100 * low:.1f}-{100 * high:.1f}%":>13} {r["unsafe"]:6d} {r["aborted"]:6d} '
                     f'{cm(r, "mean"):>14} {cm(r, "p50"):>5} {cm(r, "p95"):>5} {cm(r, "max"):>5} '
                     f'{s(r, "mean"):>12} {s(r, "p50"):>5} {s(r, "p95"):>5}')
    lines.append(f'{"paper (2017)":{width}} {paper["runs"]:5d} {100.0:6.1f}% {"":>13} {"":>6} {"":>6} '
                 f'{100 * paper["error_m"]:14.1f} {"":>5} {"":>5} {"":>5} {paper["time_s"]:12.1f}')
    for name, r in sets.items():
        if r['phase_mean_s']:
            lines.append(f'{name}: mean time per phase ' +
                         ', '.join(f'{k} {v:.1f} s' for k, v in r['phase_mean_s'].items()))
        drops = r.get('dropouts')
        if drops:
            lines.append(f"{name}: front-camera dropouts {drops['total']} in {drops['trials']} trials, "
                         f"aborted after one {drops['aborted_after']}")
        for error in r['failed'][:3]:
            lines.append(f'{name}: a trial failed: {error}')
    return '\n'.join(lines)


def report_table(data: dict) -> str:
    """A campaign's table and pace from the JSON report() writes."""
    total, seconds = sum(r['runs'] for r in data['sets'].values()), data['seconds']
    return (table(data['sets'], data['paper']) + f'\n{total} trials in {seconds / 60:.1f} min on {data["workers"]} '
            f'workers ({total / seconds * 60:.1f} a minute, {total / seconds * 3600:.0f} an hour)')


def report(sets: dict[str, dict], trials: dict[str, list[dict]], out: Path, paper: dict, arguments: dict,
           workers: int, seconds: float) -> None:
    """A finished campaign: the table and its pace printed; the JSON with every trial, and the plots beside it."""
    data = {'sets': sets, 'trials': trials, 'paper': paper, 'arguments': arguments, 'workers': workers,
            'seconds': seconds}
    print_and_write(data, report_table, out)
    plots = write_plots(sets, trials, out.parent / (out.stem + '_plots'), paper)
    print(f'plots: {", ".join(str(p) for p in plots)}')


def write_plots(sets: dict[str, dict], trials: dict[str, list[dict]], folder: Path, paper: dict) -> list[Path]:
    """errors.png (landing error histogram per set), touchdowns.png (touchdown points over the pad) and
    phases.png (time per phase, landed trials); the paths written."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    folder.mkdir(parents=True, exist_ok=True)
    paths = [folder / 'errors.png', folder / 'touchdowns.png', folder / 'phases.png']

    fig, ax = plt.subplots(figsize=(8, 4.5))
    top = max([100 * t['error_m'] for ts in trials.values() for t in ts if t.get('landed') and t.get('error_m')]
              + [2 * 100 * paper['error_m']])
    bins = np.linspace(0.0, top, 40)
    for name, ts in trials.items():
        errors = [100 * t['error_m'] for t in ts if t.get('landed') and t.get('error_m') is not None]
        ax.hist(errors, bins=bins, histtype='step', linewidth=1.5, label=f'{name} ({len(errors)})')
    ax.axvline(100 * paper['error_m'], color='k', linestyle='--', label='paper (2017) mean')
    ax.set(xlabel='landing error, cm', ylabel='landings', title='Landing error')
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(paths[0], dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6, 6))
    half = 100 * PAD_SIZE / 2
    ax.add_patch(plt.Rectangle((-half, -half), 2 * half, 2 * half, fill=False, color='k', label='marker (13 cm)'))
    for name, ts in trials.items():
        points = np.array([t['touchdown'] for t in ts if t.get('landed') and t.get('touchdown')], float)
        if len(points):
            ax.plot(100 * points[:, 0], 100 * points[:, 1], '.', alpha=0.6, label=name)
    ax.set(xlabel='x in landing_pad, cm', ylabel='y, cm', title='Touchdown points', aspect='equal')
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(paths[1], dpi=110)
    plt.close(fig)

    phases = [p for p in ('takeoff', 'search', 'approach', 'align', 'relocate', 'descend', 'touchdown')
              if any(p in r['phase_s'] for r in sets.values())]
    phases += sorted({p for r in sets.values() for p in r['phase_s']} - set(phases))
    fig, ax = plt.subplots(figsize=(9, 4.5))
    step = 0.8 / max(len(sets), 1)
    for k, (name, r) in enumerate(sets.items() if phases else ()):  # no phases: no landed trial, an empty plot
        data = [r['phase_s'].get(p, []) or [math.nan] for p in phases]
        ax.boxplot(data, positions=np.arange(len(phases)) + k * step - 0.4 + step / 2, widths=step * 0.9,
                   showfliers=False, patch_artist=True, boxprops={'facecolor': f'C{k}', 'alpha': 0.5})
        ax.plot([], [], color=f'C{k}', linewidth=6, alpha=0.5, label=name)
    ax.set_xticks(np.arange(len(phases)), phases)
    ax.set(ylabel='s', title='Time per phase (landed trials)' if phases else 'Time per phase: no trial landed')
    if phases:
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(paths[2], dpi=110)
    plt.close(fig)
    return paths
