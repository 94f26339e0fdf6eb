"""Benchmark of whole simulated landings through the real graph (simulated drone on its sockets, driver, aruco_pose,
landing_ekf, landing_controller), one `land` run per trial, per scenario family (config/sim/calm.yaml, indoor.yaml,
gusty.yaml): trials from the paper's start, and random starts within 4 m of the pad (under, beside, behind or ahead of
the drone) at 0.5-1.2 m, facing any way. Each trial draws its own seed, wind heading, flow and attitude biases (within
the family's) and, in the calm family, video latency. The trials run in parallel on Dask (campaign.py: local
workers, or a cluster's scheduler), each land run in a ROS domain and on ports of its own; with --lockstep each is
flown in lockstep on a simulated clock instead (land --lockstep), so its outcome does not depend on the load.
Prints a progress bar and, per set, success rate with its 95 % interval, landing error and time percentiles, time
per phase, unsafe events and aborts; writes JSON with every trial and the plots, and keeps the run folders of the
trials that did not land (or landed off the mark) beside it (bench_sim_failures/). Each live run takes about 20-60 s
on two cores, a lockstep one 5-25 s."""
from __future__ import annotations

import argparse
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml
from ament_index_python.packages import get_package_share_directory

from landing_bringup.processes import executable

from .campaign import Campaign, report, summarise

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


def as_trial(summary: dict) -> dict:
    """A land report's summary as a campaign trial (a run that left no report counts as unsafe)."""
    landed = summary.get('exit_code') == 0 and summary.get('landing_error_m') is not None
    unsafe = list(summary.get('unsafe') or []) or ([] if summary.get('phases') else ['no report'])
    events = summary.get('events') or []
    return {'landed': landed, 'error_m': summary.get('landing_error_m'), 'time_s': summary.get('time_s'),
            'touchdown': summary.get('touchdown_m'), 'unsafe': unsafe,
            'aborted': (summary.get('outcome') or '').startswith('aborted'),  # 'aborted, then landed in place'
            'phases': summary.get('phases') or [], 'events': events,
            'dropouts': sum(text.startswith('dropout:') for _, text in events),
            **{k: summary.get(k) for k in ('outcome', 'exit_code', 'scenario', 'kept', 'link_dropped_at',
                                           'vision_delay_s', 'pad_speed_mps')}}


def trial(spec: dict) -> dict:
    """One whole landing through the graph, as a campaign's trial: the scenario is drawn and written in the worker,
    land runs in a folder of its own (it claims a free ROS domain and free ports itself), and the run folder is
    kept under spec['failures'] when it is worth keeping."""
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        base = dict(family(spec['family']), **spec.get('extra', {}))  # a campaign's own keys (bench_link's drops)
        scenario = _scenario(base, spec['k'], spec['paper'], folder, spec['family'])
        command = [executable('landing_bringup', 'land'), '--scenario', str(scenario), '--quiet', '--no-plots',
                   '--timeout', str(spec['timeout']), '--runs-dir', str(folder)]
        command += (['--domain-id', str(spec['domain_id'])] if spec.get('domain_id') is not None else []) + (
            ['--params-file', spec['params']] if spec.get('params') else []) + (
            ['--lockstep'] if spec.get('lockstep') else []) + (
            ['--real-time-factor', str(spec['real_time_factor'])] if spec.get('real_time_factor') else [])
        # Not a Dask worker's MALLOC_TRIM_THRESHOLD_ (campaign.py), nor the shell's ROS_DOMAIN_ID: each trial claims
        # a free domain unless given one.
        env = {k: v for k, v in os.environ.items() if k not in ('MALLOC_TRIM_THRESHOLD_', 'ROS_DOMAIN_ID')}
        done = subprocess.run(command, capture_output=True, text=True, timeout=spec['timeout'] + 90, env=env)
        run = next(iter(folder.glob('lockstep-*' if spec.get('lockstep') else 'land-*')), None)
        content = json.loads((run / 'report.json').read_text()) if run else {}
        summary = content.get('summary', {})
        summary['exit_code'] = done.returncode
        summary['link_dropped_at'] = content.get('counters', {}).get('emulator', {}).get('link_dropped_at')
        summary['scenario'] = yaml.safe_load(scenario.read_text())
        if run is not None and worth_keeping(summary, spec['keep_beyond']):
            kept = Path(spec['failures']) / scenario.stem
            shutil.rmtree(kept, ignore_errors=True)
            shutil.copytree(run, kept)
            shutil.copy(scenario, kept / 'scenario.yaml')
            summary['kept'] = str(kept)
    return as_trial(summary)


def main(argv=None) -> int:
    """The bench_sim command."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('--families', nargs='+', default=['calm', 'indoor', 'gusty'])
    parser.add_argument('--paper-runs', type=int, default=20, help="trials from the paper's start per family")
    parser.add_argument('--random-runs', type=int, default=20, help='trials from random starts per family')
    parser.add_argument('--timeout', type=float, default=150.0, help='seconds a landing may take')
    parser.add_argument('--params-file', default=None, help='node parameters (default: config/landing.yaml)')
    parser.add_argument('--workers', type=int, default=None,
                        help='landings at once on local workers (default: one per two cores: a landing keeps '
                             'about one and a half busy)')
    parser.add_argument('--scheduler', default=None,
                        help='a Dask scheduler address (tcp://HOST:8786): run on that cluster instead')
    parser.add_argument('--domain-id', type=int, default=None,
                        help='ROS domain of every trial (only with --workers 1; default: each claims a free one)')
    parser.add_argument('--keep-beyond', type=float, default=0.04,
                        help='keep the run folders of landings farther than this from the centre, m (and of every '
                             'trial that did not land or was unsafe)')
    parser.add_argument('--lockstep', action='store_true',
                        help='fly each landing in lockstep on a simulated clock (land --lockstep: every node\'s core '
                             'in one process, no DDS or sockets), instead of through the live graph')
    parser.add_argument('--real-time-factor', type=float, default=None, metavar='R',
                        help='run each landing through the graph on the simulator\'s clock at R times real time')
    parser.add_argument('--out', default='runs/bench_sim.json')
    args = parser.parse_args(argv)
    workers = args.workers or max(1, (os.cpu_count() or 2) // 2)
    if args.lockstep and args.real_time_factor:
        parser.error('--real-time-factor is for landings through the graph; a lockstep one has no wall clock')
    if args.domain_id is not None and (workers > 1 or args.scheduler):
        parser.error('--domain-id: trials at once need a domain each; leave it out, or give --workers 1')
    out = Path(args.out)
    failures = (out.parent / 'bench_sim_failures').resolve()
    params = str(Path(args.params_file).resolve()) if args.params_file else None
    sets, trials = {}, {}
    start = time.perf_counter()
    with Campaign(args.scheduler, workers) as campaign:
        workers = campaign.workers
        for name in args.families:
            for label, paper, count in (("paper's start", True, args.paper_runs),
                                        ('random starts', False, args.random_runs)):
                if not count:
                    continue
                specs = [{'family': name, 'k': k, 'paper': paper, 'timeout': args.timeout, 'params': params,
                          'domain_id': args.domain_id, 'keep_beyond': args.keep_beyond, 'failures': str(failures),
                          'lockstep': args.lockstep, 'real_time_factor': args.real_time_factor}
                         for k in range(count)]
                key = f'{name}: {label}'
                trials[key] = campaign.map(trial, specs, key)
                sets[key] = summarise(trials[key])
    report(sets, trials, Path(args.out), PAPER, vars(args), workers, time.perf_counter() - start)
    return 0


if __name__ == '__main__':
    sys.exit(main())
