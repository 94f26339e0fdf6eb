"""Evaluates a recorded bag offline into a run folder like a live run's: report.json (outcome, landing error,
detection rate, pose and filter error against the ground truth where recorded, latencies) and the plots.

  ros2 run landing_bringup evaluate BAG [--runs-dir runs]

Exit codes: 0 evaluated, 2 the bag cannot be read (the bag is never modified).
"""
from __future__ import annotations

import argparse
import json
import sys
from datetime import datetime
from pathlib import Path

from landing_bag.bagfile import Bag, BagError
from landing_bag.evaluation import evaluate

from .plots import write_plots


def _cm(stats: dict | None, key: str = 'median') -> str:
    return '-' if not stats else f'{100 * stats[key]:.2f} cm'


def report_lines(summary: dict) -> list[str]:
    """The figures of an evaluation, a line each."""
    error, rate = summary['landing_error_m'], summary['detection_rate']
    vision, filtered = summary['vision_error_m']['horizontal'], summary['filter_error_m']['horizontal']
    latency = summary['latency_ms']['vision']
    return [
        f"outcome: {summary['outcome'] or '-'}; landing error: {'-' if error is None else f'{100 * error:.1f} cm'}; "
        f"time: {summary['time_s'] or '-'} s",
        f"detections: {summary['detections']} of {summary['frames']} frames"
        + ('' if rate is None else f' ({100 * rate:.0f} %)'),
        f'vision error (horizontal): median {_cm(vision)}, p95 {_cm(vision, "p95")}',
        f'filter error (horizontal): median {_cm(filtered)}, max {_cm(filtered, "max")}',
        'vision latency: ' + ('-' if not latency else
                              f"median {latency['median']:.0f} ms, p95 {latency['p95']:.0f} ms"),
    ]


def main(argv=None) -> int:
    """The evaluate command; exit code 2 for an unusable bag."""
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('bag', type=Path)
    parser.add_argument('--runs-dir', default='runs')
    parser.add_argument('--no-plots', action='store_true')
    args = parser.parse_args(argv)
    try:
        with Bag(args.bag) as bag:
            summary, series = evaluate(bag)
            counts = bag.counts
    except BagError as exc:
        print(f'evaluate: {exc}', file=sys.stderr)
        return 2
    run_dir = Path(args.runs_dir) / datetime.now().strftime('evaluate-%Y%m%d-%H%M%S-%f')
    run_dir.mkdir(parents=True, exist_ok=True)
    summary.update(mode='evaluate', bag=str(args.bag), messages=counts)
    (run_dir / 'report.json').write_text(json.dumps({'summary': summary, 'series': series,
                                                     'arguments': vars(args)}, default=str))
    if not args.no_plots:
        write_plots(series, run_dir)
    print('\n'.join(report_lines(summary)))
    print(f'run folder: {run_dir}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
