"""Benchmark of whole simulated landings through the real graph (simulated drone on its sockets, driver, aruco_pose,
landing_ekf, landing_controller), one `land` run per trial, per scenario family (config/sim/calm.yaml, indoor.yaml,
gusty.yaml): trials from the paper's start, and random starts within 4 m of the pad (under, beside, behind or ahead of
the drone) at 0.5-1.2 m, facing any way. Each trial draws its own seed, wind heading, flow and attitude biases (within
the family's) and, in the calm family, video latency. Prints a progress bar and, per family, a table of success rate,
landing error, time, time per phase, unsafe events and aborts; writes JSON with every trial, and keeps the run folders
of the trials that did not land beside it (bench_sim_failures/). Each run takes about 20-60 s on two cores."""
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
from ament_index_python.packages import get_package_share_directory

from landing_bringup.processes import executable

PAPER = {'runs': 10, 'error_m': 0.06, 'time_s': 16.5}


def family(name: str) -> dict:
    """A scenario family's YAML (installed from config/sim/) as a mapping."""
    return yaml.safe_load(Path(get_package_share_directory('ardrone_sim'), 'sim', f'{name}.yaml').read_text())


def _scenario(base: dict, k: int, paper: bool, folder: Path, name: str) -> Path:
    """Trial k of a family: the family's world with this trial's draws, from the paper's start or a random one."""
    rng = np.random.default_rng(700 + k + (0 if paper else 10_000))
    data = dict(base, seed=int(k))
    heading = rng.uniform(-math.pi, math.pi)
    wx, wy = data.get('wind', (0.0, 0.0))
    data['wind'] = [float(math.cos(heading) * wx - math.sin(heading) * wy),
                    float(math.sin(heading) * wx + math.cos(heading) * wy)]
    for key in ('flow_bias', 'attitude_bias'):
        if key in data:
            data[key] = [float(v * rng.uniform(-1.0, 1.0)) for v in data[key]]
    if not data.get('video_latency_max'):
        data['video_latency'] = float(rng.uniform(0.075, 0.2))  # constant within a trial (the calm world)
    if not paper:
        r = rng.uniform(1.5, 4.0) if k % 4 else rng.uniform(0.0, 1.5)
        bearing = rng.uniform(-math.pi, math.pi)
        data.update(start=[float(r * math.cos(bearing)), float(r * math.sin(bearing)), float(rng.uniform(0.5, 1.2))],
                    yaw=float(rng.uniform(-math.pi, math.pi)))
    path = folder / f'{name}_{"paper" if paper else "random"}_{k}.yaml'
    path.write_text(yaml.safe_dump(data))
    return path


def worth_keeping(summary: dict, keep_beyond: float) -> bool:
    """A trial to look into: it did not land, something unsafe happened, or it landed farther than keep_beyond (m)."""
    error = summary.get('landing_error_m')
    return (summary.get('exit_code') != 0 or bool(summary.get('unsafe'))
            or (error is not None and error > keep_beyond))


def _trial(scenario: Path, runs_dir: Path, domain_id: int | None, timeout: float, failures: Path,
           params: str | None = None, keep_beyond: float = 0.04) -> dict:
    """One land run; the run folder (with the scenario) is kept under failures when it is worth keeping."""
    before = set(runs_dir.glob('land-*'))
    command = [executable('landing_bringup', 'land'), '--scenario', str(scenario), '--quiet', '--no-plots',
               '--timeout', str(timeout), '--runs-dir', str(runs_dir)]
    command += (['--domain-id', str(domain_id)] if domain_id is not None else []) + (
        ['--params-file', params] if params else [])
    done = subprocess.run(command, capture_output=True, text=True,
                          timeout=timeout + 90)
    folder = next(iter(set(runs_dir.glob('land-*')) - before), None)
    summary = json.loads((folder / 'report.json').read_text())['summary'] if folder else {}
    summary['exit_code'] = done.returncode
    summary['scenario'] = yaml.safe_load(scenario.read_text())
    if folder is not None and worth_keeping(summary, keep_beyond):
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
    aborted = [t for t in trials if t.get('outcome') == 'aborted']
    per_phase = defaultdict(float)  # seconds per landed run in each phase after the start, summed over its visits
    for t in landed:
        for (t0, phase), (t1, _) in zip(t['phases'], t['phases'][1:]):
            if phase != 'idle':
                per_phase[phase] += (t1 - t0) / len(landed)
    unsafe = [t for t in trials if t.get('unsafe') or not t.get('phases')]  # no report: counted unsafe
    return {'set': name, 'runs': len(trials), 'landed': len(landed), 'success_rate': len(landed) / max(len(trials), 1),
            'unsafe': len(unsafe), 'unsafe_events': [t.get('unsafe') for t in unsafe],
            'aborted': len(aborted),
            'error_mean_m': float(np.mean(errors)) if errors else None,
            'error_p95_m': float(np.percentile(errors, 95)) if errors else None,
            'error_max_m': float(np.max(errors)) if errors else None,
            'time_mean_s': float(np.mean(times)) if times else None,
            'time_p95_s': float(np.percentile(times, 95)) if times else None,
            'phase_mean_s': {k: round(v, 3) for k, v in per_phase.items()},
            'trials': [{k: t.get(k) for k in TRIAL_KEYS} for t in trials]}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('--families', nargs='+', default=['calm', 'indoor', 'gusty'])
    parser.add_argument('--paper-runs', type=int, default=20, help="trials from the paper's start per family")
    parser.add_argument('--random-runs', type=int, default=20, help='trials from random starts per family')
    parser.add_argument('--timeout', type=float, default=150.0, help='seconds a landing may take')
    parser.add_argument('--params-file', default=None, help='node parameters (default: config/landing.yaml)')
    parser.add_argument('--domain-id', type=int, default=None, help='ROS domain of every trial (default: a free one)')
    parser.add_argument('--keep-beyond', type=float, default=0.04,
                        help='keep the run folders of landings farther than this from the centre, m (and of every '
                             'trial that did not land or was unsafe)')
    parser.add_argument('--out', default='runs/bench_sim.json')
    args = parser.parse_args(argv)
    results = []
    failures = Path(args.out).parent / 'bench_sim_failures'
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        for name in args.families:
            base = family(name)
            for label, paper, count in (("paper's start", True, args.paper_runs),
                                        ('random starts', False, args.random_runs)):
                trials = []
                for k in range(count):
                    trials.append(_trial(_scenario(base, k, paper, folder, name), folder, args.domain_id,
                                         args.timeout, failures, args.params_file, args.keep_beyond))
                    done = int(30 * (k + 1) / count)
                    print(f'\r{name + ": " + label:24} [{"#" * done}{"." * (30 - done)}] {k + 1}/{count}', end='',
                          file=sys.stderr, flush=True)
                print(file=sys.stderr)
                results.append({'family': name, **_table(label, trials)})
    _print(results)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps({'results': results, 'paper': PAPER, 'arguments': vars(args)}, indent=1))
    print(f'written {out}')
    return 0


def _print(results: list[dict]) -> None:
    def fmt(v, scale=100, unit='cm'):
        return '-' if v is None else f'{scale * v:.1f} {unit}'

    print(f'{"family":7} {"set":14} {"runs":>5} {"landed":>7} {"unsafe":>6} {"aborts":>6} {"error mean":>10} '
          f'{"p95":>8} {"max":>8} {"time mean":>9} {"p95":>7}')
    for r in results:
        print(f'{r["family"]:7} {r["set"]:14} {r["runs"]:5d} {100 * r["success_rate"]:6.0f}% {r["unsafe"]:6d} '
              f'{r["aborted"]:6d} {fmt(r["error_mean_m"]):>10} {fmt(r["error_p95_m"]):>8} {fmt(r["error_max_m"]):>8} '
              f'{fmt(r["time_mean_s"], 1, "s"):>9} {fmt(r["time_p95_s"], 1, "s"):>7}')
        print(f'{"":22} per phase: ' + ', '.join(f'{k} {v:.1f} s' for k, v in r['phase_mean_s'].items()))
    print(f'{"paper (2017)":22} {PAPER["runs"]:5d} {100:6d}% {"":>6} {"":>6} {fmt(PAPER["error_m"]):>10} {"":>8} '
          f'{"":>8} {fmt(PAPER["time_s"], 1, "s"):>9}')


if __name__ == '__main__':
    sys.exit(main())
