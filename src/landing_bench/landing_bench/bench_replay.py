"""Benchmark of replay: a recorded landing played into aruco_pose and landing_ekf (land --replay) at rising rate
factors, against real time (rate 1). Per rate: camera images played per second, the share of the recorded
detections the estimator still makes (it drops frames it cannot keep up with), and the replayed vision and filter
errors. Prints a table, writes JSON. Without --bag it first records one landing of the paper's scenario."""
from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
import tempfile
from pathlib import Path

from landing_bringup.processes import executable


def _land(args: list[str], runs: Path, domain_id: int | None, prefix: str) -> Path:
    domain = ['--domain-id', str(domain_id)] if domain_id is not None else []
    done = subprocess.run([executable('landing_bringup', 'land'), *args, '--quiet', '--no-plots', '--runs-dir',
                           str(runs), *domain], capture_output=True, text=True, timeout=600)
    folders = sorted(runs.glob(f'{prefix}-*'))
    if done.returncode != 0 or not folders:
        raise RuntimeError(f'land {" ".join(args)} failed ({done.returncode}): {done.stdout[-2000:]}')
    return folders[-1]


def _trial(bag: Path, rate: float, runs: Path, domain_id: int | None) -> dict:
    folder = _land(['--replay', str(bag), '--rate', str(rate)], runs, domain_id, 'replay')
    report = json.loads((folder / 'report.json').read_text())['summary']
    played = re.search(r'play: (\d+) messages of .* in ([\d.]+) s', (folder / 'play.log').read_text())
    seconds = float(played.group(2))
    new, old = report['replayed'], report['recorded']
    return {'rate': rate, 'seconds': seconds, 'frames': new['frames'], 'images_per_s': new['frames'] / seconds,
            'detections': new['detections'], 'recorded_detections': old['detections'],
            'kept': new['detections'] / max(old['detections'], 1),
            'vision_error_median_m': new['vision_error_m']['horizontal']['median'],
            'filter_rmse_m': new['filter_error_m']['horizontal_rmse']}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('--bag', type=Path, default=None, help='a recorded landing (default: record one now)')
    parser.add_argument('--rates', type=float, nargs='+', default=[1.0, 2.0, 4.0, 8.0])
    parser.add_argument('--domain-id', type=int, default=None, help='ROS domain of the runs (default: a free one)')
    parser.add_argument('--out', default='runs/bench_replay.json')
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        runs = Path(tmp)
        bag = args.bag or _land(['--record'], runs, args.domain_id, 'land') / 'bag'
        rows = []
        for k, rate in enumerate(args.rates):
            rows.append(_trial(bag, rate, runs, args.domain_id))
            print(f'\rreplay [{"#" * (k + 1)}{"." * (len(args.rates) - k - 1)}] {k + 1}/{len(args.rates)}',
                  end='', file=sys.stderr, flush=True)
        print(file=sys.stderr)
    real_time = rows[0]['images_per_s'] / rows[0]['rate']
    print(f'{"rate":>5} {"images/s":>9} {"x real time":>11} {"detections kept":>16} {"vision err":>11} '
          f'{"filter RMSE":>12}')
    for r in rows:
        print(f'{r["rate"]:5.1f} {r["images_per_s"]:9.1f} {r["images_per_s"] / real_time:11.2f} '
              f'{100 * r["kept"]:15.0f}% {100 * r["vision_error_median_m"]:8.2f} cm {100 * r["filter_rmse_m"]:9.2f} cm')
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps({'real_time_images_per_s': real_time, 'rows': rows, 'bag': str(bag),
                               'arguments': vars(args)}, indent=1, default=str))
    print(f'written {out}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
