"""Monte Carlo of the landing controller in closed loop with the AR.Drone motion model (in process): random starts
(1.5-3.2 m from the pad at 0.5-0.9 m, or right above it; any yaw), estimate noise and latency, the blind stretch's
drift, and random occlusions of the marker. The paper's start (-2.3, -1.5, 0.75) is reported on its own.
Prints success rate, landing error, landing time and time per phase; writes JSON."""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections import defaultdict
from pathlib import Path

import numpy as np

from .closed_loop import Scenario, simulate

PAPER = {'error_m': 0.06, 'time_s': 16.5}


def random_scenario(k: int) -> Scenario:
    rng = np.random.default_rng(10_000 + k)
    r = rng.uniform(1.5, 3.2) if k % 5 else rng.uniform(0.0, 0.15)
    bearing = rng.uniform(-math.pi, math.pi)
    occlusions = []
    if rng.random() < 0.3:
        start = rng.uniform(2.0, 12.0)
        occlusions.append((start, start + rng.uniform(0.3, 2.0)))
    return Scenario(start=(r * math.cos(bearing), r * math.sin(bearing), rng.uniform(0.5, 0.9)),
                    yaw=rng.uniform(-math.pi, math.pi), occlusions=occlusions,
                    drift_rate=rng.uniform(0.005, 0.03), latency=rng.uniform(0.02, 0.08), duration=60.0, seed=k)


def paper_scenario(k: int) -> Scenario:
    return Scenario(seed=50_000 + k, latency=0.04 + 0.02 * (k % 3))


def summarise(outcomes) -> dict:
    landed = [o for o in outcomes if o.landed]
    per_phase = defaultdict(list)
    for o in landed:
        for (t0, phase, _), (t1, _, _) in zip(o.phases, o.phases[1:]):
            per_phase[phase].append(t1 - t0)
    errors = np.array([o.error for o in landed]) if landed else np.array([np.nan])
    times = np.array([o.time for o in landed]) if landed else np.array([np.nan])
    return {'runs': len(outcomes), 'landed': len(landed), 'success_rate': len(landed) / max(len(outcomes), 1),
            'unsafe': sum(o.unsafe for o in outcomes), 'aborted': sum(o.aborted for o in outcomes),
            'error_mean_m': float(np.mean(errors)), 'error_p95_m': float(np.percentile(errors, 95)),
            'error_max_m': float(np.max(errors)), 'time_mean_s': float(np.mean(times)),
            'time_p95_s': float(np.percentile(times, 95)),
            'phase_mean_s': {k: float(np.mean(v)) for k, v in per_phase.items()}}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--runs', type=int, default=1000)
    parser.add_argument('--paper-runs', type=int, default=100)
    parser.add_argument('--out', default='runs/bench_landing.json')
    args = parser.parse_args(argv)
    start = time.perf_counter()
    sets = {}
    for name, make, count in (('random starts', random_scenario, args.runs),
                              ("paper's start", paper_scenario, args.paper_runs)):
        outcomes = []
        for k in range(count):
            outcomes.append(simulate(make(k)))
            if (k + 1) % max(1, count // 20) == 0:
                print(f'\r{name}: {k + 1}/{count}', end='', file=sys.stderr, flush=True)
        print(file=sys.stderr)
        sets[name] = summarise(outcomes)
    print(f'{"set":15} {"runs":>5} {"landed":>8} {"unsafe":>6} {"error mean":>11} {"p95":>7} {"max":>7} '
          f'{"time mean":>10} {"p95":>6}')
    for name, r in sets.items():
        print(f'{name:15} {r["runs"]:5d} {100 * r["success_rate"]:7.1f}% {r["unsafe"]:6d} '
              f'{100 * r["error_mean_m"]:8.2f} cm {100 * r["error_p95_m"]:4.1f}cm {100 * r["error_max_m"]:4.1f}cm '
              f'{r["time_mean_s"]:8.1f} s {r["time_p95_s"]:5.1f}s')
    print(f'{"paper (2017)":15} {10:5d} {100.0:7.1f}% {"":>6} {100 * PAPER["error_m"]:8.2f} cm {"":>7} {"":>7} '
          f'{PAPER["time_s"]:8.1f} s')
    for name, r in sets.items():
        print(f'{name}: mean time per phase ' + ', '.join(f'{k} {v:.1f} s' for k, v in r['phase_mean_s'].items()))
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps({'sets': sets, 'paper': PAPER, 'arguments': vars(args),
                               'seconds': time.perf_counter() - start}, indent=1))
    print(f'written {out}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
