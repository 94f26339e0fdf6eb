"""Monte Carlo of the landing controller in closed loop with the AR.Drone motion model (in process), per scenario
family (config/sim/calm.yaml, indoor.yaml, gusty.yaml: their wind, gusts, flow errors and ground effect): random
starts within 4 m of the pad at 0.5-1.2 m, any yaw (pads ahead, beside, behind and under the drone), estimate noise
and latency, the blind stretch's drift, and random occlusions of the marker; and the paper's start (-2.3, -1.5, 0.75)
on its own, also with 100 ms more odometry latency. Prints success rate, landing error, landing time and time per
phase; writes JSON."""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections import defaultdict
from pathlib import Path

import numpy as np
from ament_index_python.packages import get_package_share_directory
from ardrone_sim.room import Air
from ardrone_sim.scenario import load_scenario

from .closed_loop import Scenario, simulate

PAPER = {'error_m': 0.06, 'time_s': 16.5}


def family(name: str) -> dict:
    """The room of a scenario family (config/sim/NAME.yaml) as closed-loop Scenario fields."""
    sc = load_scenario(Path(get_package_share_directory('ardrone_sim'), 'sim', f'{name}.yaml'))
    return {'air': Air(tuple(sc.wind), sc.gust_sigma, sc.gust_tau), 'flow_bias': tuple(sc.flow_bias),
            'flow_bias_walk': sc.flow_bias_walk, 'flow_scale': sc.flow_scale,
            'ground_effect_height': sc.ground_effect_height}


def _room(room: dict, rng: np.random.Generator) -> dict:
    """The family's room with this trial's draws: the wind turned to any heading, the flow bias within the
    family's in each axis."""
    heading = rng.uniform(-math.pi, math.pi)
    c, s = math.cos(heading), math.sin(heading)
    w = room['air'].wind
    air = Air((c * w[0] - s * w[1], s * w[0] + c * w[1]), room['air'].gust_sigma, room['air'].gust_tau)
    bias = tuple(float(b) * rng.uniform(-1.0, 1.0) for b in room['flow_bias'])
    return {**room, 'air': air, 'flow_bias': bias}


def random_scenario(k: int, room: dict) -> Scenario:
    rng = np.random.default_rng(10_000 + k)
    r = rng.uniform(1.5, 4.0) if k % 4 else rng.uniform(0.0, 1.5)
    bearing = rng.uniform(-math.pi, math.pi)
    occlusions = []
    if rng.random() < 0.3:
        start = rng.uniform(2.0, 12.0)
        occlusions.append((start, start + rng.uniform(0.3, 2.0)))
    return Scenario(start=(r * math.cos(bearing), r * math.sin(bearing), rng.uniform(0.5, 1.2)),
                    yaw=rng.uniform(-math.pi, math.pi), occlusions=occlusions,
                    drift_rate=rng.uniform(0.005, 0.03), latency=rng.uniform(0.02, 0.08), duration=120.0, seed=k,
                    **_room(room, rng))


def paper_scenario(k: int, room: dict, extra_latency: float = 0.0) -> Scenario:
    rng = np.random.default_rng(50_000 + k)
    return Scenario(seed=50_000 + k, latency=0.04 + 0.02 * (k % 3) + extra_latency, **_room(room, rng))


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
    parser.add_argument('--runs', type=int, default=1000, help='random starts per family')
    parser.add_argument('--paper-runs', type=int, default=100, help="runs from the paper's start per family")
    parser.add_argument('--families', nargs='+', default=['calm', 'indoor', 'gusty'])
    parser.add_argument('--out', default='runs/bench_landing.json')
    args = parser.parse_args(argv)
    start = time.perf_counter()
    sets = {}
    for name in args.families:
        room = family(name)
        for label, make, count in (('random starts', lambda k: random_scenario(k, room), args.runs),
                                   ("paper's start", lambda k: paper_scenario(k, room), args.paper_runs),
                                   ("paper's, +100 ms", lambda k: paper_scenario(k, room, 0.1), args.paper_runs)):
            outcomes = []
            for k in range(count):
                outcomes.append(simulate(make(k)))
                if (k + 1) % max(1, count // 20) == 0:
                    print(f'\r{name} {label}: {k + 1}/{count}', end='', file=sys.stderr, flush=True)
            print(file=sys.stderr)
            sets[f'{name}: {label}'] = summarise(outcomes)
    width = max(len(k) for k in sets)
    print(f'{"set":{width}} {"runs":>5} {"landed":>8} {"unsafe":>6} {"aborted":>7} {"error mean":>11} {"p95":>7} '
          f'{"max":>7} {"time mean":>10} {"p95":>6}')
    for name, r in sets.items():
        print(f'{name:{width}} {r["runs"]:5d} {100 * r["success_rate"]:7.1f}% {r["unsafe"]:6d} {r["aborted"]:7d} '
              f'{100 * r["error_mean_m"]:8.2f} cm {100 * r["error_p95_m"]:4.1f}cm {100 * r["error_max_m"]:4.1f}cm '
              f'{r["time_mean_s"]:8.1f} s {r["time_p95_s"]:5.1f}s')
    print(f'{"paper (2017)":{width}} {10:5d} {100.0:7.1f}% {"":>6} {"":>7} {100 * PAPER["error_m"]:8.2f} cm '
          f'{"":>7} {"":>7} {PAPER["time_s"]:8.1f} s')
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
