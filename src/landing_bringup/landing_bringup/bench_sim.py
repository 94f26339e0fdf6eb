"""Benchmark of whole simulated landings through the real graph (simulated drone on its sockets, driver, aruco_pose,
landing_ekf, landing_controller), one `land` run per trial: the paper's scenario on its own, and randomised starts
(1.5-4 m from the pad at 0.5-1 m, any yaw, with the paper's noise, a marker occlusion in one camera, and in some
runs a gust or a navdata dropout). Prints a progress bar, a table of success rate, landing error, time and time per
phase; writes JSON, and keeps the run folders of the runs that did not land beside it (bench_sim_failures/). Each run
takes about 20-60 s on two cores."""
from __future__ import annotations

import argparse
import json
import math
import shutil
import subprocess
import sys
import tempfile
from collections import defaultdict
from pathlib import Path

import numpy as np
import yaml

from .processes import executable


def _scenario(k: int, paper: bool, folder: Path) -> Path:
    rng = np.random.default_rng(700 + k)
    data = {'pad': 'paper_130mm.yaml', 'video_fps': 15.0, 'video_latency': float(rng.uniform(0.075, 0.2)),
            'image_noise': 2.0, 'flow_sigma': 0.03, 'flow_bias': [float(v) for v in rng.uniform(-0.04, 0.04, 2)],
            'attitude_sigma': 0.002, 'accel_sigma': 0.1, 'sonar_sigma': 0.01, 'seed': int(k)}
    if paper:
        data.update(start=[-2.3, -1.5, 0.75], yaw=0.58)
    else:
        r, bearing = rng.uniform(1.5, 4.0), rng.uniform(-math.pi, math.pi)
        data.update(start=[float(r * math.cos(bearing)), float(r * math.sin(bearing)), float(rng.uniform(0.5, 1.0))],
                    yaw=float(rng.uniform(-math.pi, math.pi)), **_disturbances(rng))
    path = folder / f'{"paper" if paper else "random"}_{k}.yaml'
    path.write_text(yaml.safe_dump(data))
    return path


def _window(rng: np.random.Generator, shortest: float, longest: float) -> dict:
    return {'at': float(rng.uniform(0.5, 8.0)), 'duration': float(rng.uniform(shortest, longest))}


def _disturbances(rng: np.random.Generator) -> dict:
    """One occlusion of a camera for 0.3-1 s; a gust of up to 0.3 m/s in half the runs; a dropout in a third."""
    data = {'occlusions': [{**_window(rng, 0.3, 1.0), 'camera': str(rng.choice(['front', 'bottom']))}]}
    if rng.random() < 0.5:
        heading, speed = rng.uniform(-math.pi, math.pi), rng.uniform(0.1, 0.3)
        data['gusts'] = [{**_window(rng, 1.0, 2.5), 'velocity': [float(speed * math.cos(heading)),
                                                            float(speed * math.sin(heading))]}]
    if rng.random() < 1 / 3:
        data['navdata_dropouts'] = [_window(rng, 0.1, 0.5)]
    return data


def _trial(scenario: Path, runs_dir: Path, domain_id: int, timeout: float, failures: Path) -> dict:
    """One land run; the run folder (with the scenario) is kept under failures when it did not land."""
    before = set(runs_dir.glob('land-*'))
    done = subprocess.run([executable('landing_bringup', 'land'), '--scenario', str(scenario), '--quiet',
                           '--no-plots', '--timeout', str(timeout), '--runs-dir', str(runs_dir),
                           '--domain-id', str(domain_id)], capture_output=True, text=True, timeout=timeout + 90)
    folder = next(iter(set(runs_dir.glob('land-*')) - before), None)
    summary = json.loads((folder / 'report.json').read_text())['summary'] if folder else {}
    summary['exit_code'] = done.returncode
    summary['scenario'] = yaml.safe_load(scenario.read_text())
    if done.returncode != 0 and folder is not None:
        kept = failures / scenario.stem
        shutil.rmtree(kept, ignore_errors=True)
        shutil.copytree(folder, kept)
        shutil.copy(scenario, kept / 'scenario.yaml')
        summary['kept'] = str(kept)
    return summary


TRIAL_KEYS = ('scenario', 'outcome', 'exit_code', 'landing_error_m', 'time_s', 'unsafe', 'kept')


def _table(name: str, trials: list[dict]) -> dict:
    landed = [t for t in trials if t.get('exit_code') == 0 and t.get('landing_error_m') is not None]
    errors = [t['landing_error_m'] for t in landed]
    times = [t['time_s'] for t in landed if t.get('time_s') is not None]
    per_phase = defaultdict(float)  # seconds per landed run in each phase after the start, summed over its visits
    for t in landed:
        for (t0, phase), (t1, _) in zip(t['phases'], t['phases'][1:]):
            if phase != 'idle':
                per_phase[phase] += (t1 - t0) / len(landed)
    unsafe = [t for t in trials if t.get('unsafe') or not t.get('phases')]  # no report: counted unsafe
    return {'set': name, 'runs': len(trials), 'landed': len(landed), 'success_rate': len(landed) / max(len(trials), 1),
            'unsafe': len(unsafe), 'unsafe_events': [t.get('unsafe') for t in unsafe],
            'error_mean_m': float(np.mean(errors)) if errors else None,
            'error_max_m': float(np.max(errors)) if errors else None,
            'time_mean_s': float(np.mean(times)) if times else None,
            'phase_mean_s': {k: round(v, 3) for k, v in per_phase.items()},
            'trials': [{k: t.get(k) for k in TRIAL_KEYS} for t in trials]}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('--paper-runs', type=int, default=10)
    parser.add_argument('--random-runs', type=int, default=10)
    parser.add_argument('--timeout', type=float, default=60.0, help='seconds a landing may take')
    parser.add_argument('--domain-id', type=int, default=77)
    parser.add_argument('--out', default='runs/bench_sim.json')
    args = parser.parse_args(argv)
    results = []
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        for name, paper, count in (("paper's scenario", True, args.paper_runs),
                                   ('random starts', False, args.random_runs)):
            trials = []
            for k in range(count):
                trials.append(_trial(_scenario(k, paper, folder), folder, args.domain_id, args.timeout,
                                     Path(args.out).parent / 'bench_sim_failures'))
                done = int(30 * (k + 1) / count)
                print(f'\r{name:17} [{"#" * done}{"." * (30 - done)}] {k + 1}/{count}', end='', file=sys.stderr,
                      flush=True)
            print(file=sys.stderr)
            results.append(_table(name, trials))
    print(f'{"set":17} {"runs":>5} {"landed":>7} {"unsafe":>7} {"error mean":>11} {"max":>8} {"time mean":>10}')
    for r in results:
        fmt = lambda v, scale=100, unit='cm': '-' if v is None else f'{scale * v:.1f} {unit}'  # noqa: E731
        print(f'{r["set"]:17} {r["runs"]:5d} {100 * r["success_rate"]:6.0f}% {r["unsafe"]:7d} {fmt(r["error_mean_m"]):>11} '
              f'{fmt(r["error_max_m"]):>8} {fmt(r["time_mean_s"], 1, "s"):>10}')
        print(f'{"":17} per phase: ' + ', '.join(f'{k} {v:.1f} s' for k, v in r['phase_mean_s'].items()))
    print(f'{"paper (2017)":17} {10:5d} {100:6d}% {"":>7} {"6.0 cm":>11} {"":>8} {"16.5 s":>10}')
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps({'results': results, 'arguments': vars(args)}, indent=1))
    print(f'written {out}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
