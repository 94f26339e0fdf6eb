"""Benchmark of landings through a Wi-Fi link that drops: the indoor room (gusts, the real camera), the paper's start
with each trial's own draws (seed, wind heading, biases: bench_sim's), and the link gone both ways (AT commands,
navdata, video) for 1, 2 or 3 s in each phase of the landing: the approach, the align, the descent and the touchdown.
Each drop starts where that phase is flown (a link drop's `within` and `below`: the scenario keys). Each landing is
flown in lockstep (land --lockstep: the emulated drone, the driver's, aruco_pose's, landing_ekf's and the
controller's cores, on a simulated clock), so its outcome does not depend on the load. Prints, per phase and drop,
the success rate with its 95 % interval, the landing error and time, unsafe events, aborts, and the phase the
controller was in when the link went; writes JSON with every trial."""
from __future__ import annotations

import argparse
import sys
import time
from collections import Counter
from pathlib import Path

from landing_common.reports import print_and_write

from .bench_sim import PAPER, trial
from .campaign import Campaign, report_table, summarise, write_plots

# Where each phase is flown from the paper's start: the approach from 2.75 m to the switch at 0.9 m, the align over
# the pad at 0.75 m, the descent from there to the cut-off height (base_link 0.34 m), the touchdown below it (a drop's
# height is the skids', 5 cm under base_link).
PHASE_DROPS = {'approach': {'within': 2.3}, 'align': {'within': 0.6}, 'descend': {'within': 0.1, 'below': 0.6},
               'touchdown': {'within': 0.1, 'below': 0.22}}


def phase_at(phases: list, t: float | None) -> str | None:
    """The controller's phase at time t of a trial's phases [(t, phase)], None without a time."""
    if t is None:
        return None
    now = None
    for t0, phase in phases:
        if t0 > t:
            break
        now = phase
    return now


def main(argv=None) -> int:
    """The bench_link command."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('--family', default='indoor', help='the scenario family the drops happen in')
    parser.add_argument('--phases', nargs='+', default=list(PHASE_DROPS), choices=list(PHASE_DROPS))
    parser.add_argument('--drops', nargs='+', type=float, default=[1.0, 2.0, 3.0], help='drop lengths, s')
    parser.add_argument('--runs', type=int, default=10, help='trials per phase and drop')
    parser.add_argument('--timeout', type=float, default=150.0, help='seconds a landing may take')
    parser.add_argument('--params-file', default=None, help='node parameters (default: config/landing.yaml)')
    parser.add_argument('--workers', type=int, default=None, help='landings at once (default: one per core)')
    parser.add_argument('--keep-beyond', type=float, default=0.05,
                        help='keep the run folders of landings farther than this from the centre, m')
    parser.add_argument('--out', default='runs/bench_link.json')
    args = parser.parse_args(argv)
    out = Path(args.out)
    failures = (out.parent / 'bench_link_failures').resolve()
    params = str(Path(args.params_file).resolve()) if args.params_file else None
    sets, trials = {}, {}
    start = time.perf_counter()
    with Campaign(None, args.workers) as campaign:
        workers = campaign.workers
        for phase in args.phases:
            for seconds in args.drops:
                drop = {'at': 0.0, 'duration': seconds, **PHASE_DROPS[phase]}
                specs = [{'family': args.family, 'k': k, 'paper': True, 'timeout': args.timeout, 'params': params,
                          'keep_beyond': args.keep_beyond, 'failures': str(failures), 'lockstep': True,
                          'extra': {'link_drops': [drop]}} for k in range(args.runs)]
                key = f'{phase}, {seconds:g} s drop'
                trials[key] = campaign.map(trial, specs, key)
                sets[key] = summarise(trials[key])
                sets[key]['dropped_in'] = dict(Counter(str(phase_at(t.get('phases') or [], t.get('link_dropped_at')))
                                                       for t in trials[key]))
    data = {'sets': sets, 'trials': trials, 'paper': PAPER, 'arguments': vars(args), 'workers': workers,
            'seconds': time.perf_counter() - start}
    print_and_write(data, table, out)
    write_plots(sets, trials, out.parent / (out.stem + '_plots'), PAPER)
    return 0


def table(data: dict) -> str:
    """The campaign's table, and in which phase the controller was when each set's link went."""
    lines = [report_table(data)]
    for key, r in data['sets'].items():
        where = ', '.join(f'{phase} ({count})' for phase, count in r['dropped_in'].items())
        lines.append(f'{key}: the link went in the {where}')
    return '\n'.join(lines)


if __name__ == '__main__':
    sys.exit(main())
