"""Benchmark of replay: a recorded landing played into aruco_pose and landing_ekf (land --replay) at rising rate
factors, against real time (rate 1). Per rate: camera images played per second, the share of the recorded
detections the estimator still makes (it drops frames it cannot keep up with), and the replayed vision and filter
errors. Each rate is replayed --repeats times (a live replay varies with the load). Beside them the offline evaluation of
the same bag (no DDS, no wall clock): its speed, and whether its estimates are identical in two runs and in one beside
two CPU-burning processes. Prints a table, writes JSON. Without --bag it first records one landing of the paper's
scenario."""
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


def _offline(bag: Path, runs: Path, hogs: int) -> dict:
    """land --replay --offline, beside `hogs` processes that burn a core each."""
    burners = [subprocess.Popen([sys.executable, '-c', 'while True: pass']) for _ in range(hogs)]
    try:
        folder = _land(['--replay', str(bag), '--offline'], runs, None, 'offline')
    finally:
        for burner in burners:
            burner.kill()
            burner.wait()
    report = json.loads((folder / 'report.json').read_text())
    summary, new = report['summary'], report['summary']['replayed']
    return {'hogs': hogs, 'seconds': summary['seconds'], 'x_real_time': summary['faster_than_real_time'],
            'detections': new['detections'], 'recorded_detections': summary['recorded']['detections'],
            'vision_error_median_m': new['vision_error_m']['horizontal']['median'],
            'filter_rmse_m': new['filter_error_m']['horizontal_rmse'],
            'estimates': {k: report['series'][k] for k in ('odom', 'vision')}}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('--bag', type=Path, default=None, help='a recorded landing (default: record one now)')
    parser.add_argument('--rates', type=float, nargs='+', default=[1.0, 2.0, 4.0, 8.0])
    parser.add_argument('--repeats', type=int, default=3, help='live replays per rate (they vary with the load)')
    parser.add_argument('--domain-id', type=int, default=None, help='ROS domain of the runs (default: a free one)')
    parser.add_argument('--out', default='runs/bench_replay.json')
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        runs = Path(tmp)
        bag = args.bag or _land(['--record'], runs, args.domain_id, 'land') / 'bag'
        offline = [_offline(bag, runs, hogs) for hogs in (0, 0, 2)]
        rows, total = [], len(args.rates) * args.repeats
        for rate in args.rates:
            for _ in range(args.repeats):
                rows.append(_trial(bag, rate, runs, args.domain_id))
                print(f'\rreplay [{"#" * len(rows)}{"." * (total - len(rows))}] {len(rows)}/{total}', end='',
                      file=sys.stderr, flush=True)
        print(file=sys.stderr)
    identical = all(o['estimates'] == offline[0]['estimates'] for o in offline)
    real_time = sum(r['images_per_s'] / r['rate'] for r in rows if r['rate'] == 1.0) / args.repeats
    print(f'{"mode":>8} {"x real time":>11} {"detections kept":>16} {"vision err":>11} {"filter RMSE":>12} '
          f'{"(min-max)":>13}')
    first = offline[0]
    print(f'{"offline":>8} {first["x_real_time"]:11.1f} {100 * first["detections"] / first["recorded_detections"]:15.0f}% '
          f'{100 * first["vision_error_median_m"]:8.2f} cm {100 * first["filter_rmse_m"]:9.2f} cm '
          f'{"":>13}  estimates {"identical" if identical else "DIFFERENT"} in 3 runs, one beside 2 CPU hogs '
          f'({offline[2]["x_real_time"]:.1f}x there)')
    for rate in args.rates:
        group = [r for r in rows if r['rate'] == rate]
        rmse = [100 * r['filter_rmse_m'] for r in group]
        speed = sum(r['images_per_s'] for r in group) / len(group) / real_time
        kept = sum(r['kept'] for r in group) / len(group)
        vision = sum(r['vision_error_median_m'] for r in group) / len(group)
        print(f'{f"{rate:g}x":>8} {speed:11.2f} {100 * kept:15.0f}% {100 * vision:8.2f} cm '
              f'{sum(rmse) / len(rmse):9.2f} cm {f"{min(rmse):.1f}-{max(rmse):.1f}":>13}')
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    for o in offline:
        o.pop('estimates')
    out.write_text(json.dumps({'real_time_images_per_s': real_time, 'rows': rows, 'offline': offline,
                               'offline_identical': identical, 'bag': str(bag), 'arguments': vars(args)},
                              indent=1, default=str))
    print(f'written {out}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
