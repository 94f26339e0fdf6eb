"""Benchmark of the fusion on generated flights with exact truth: this filter, vision alone and the paper's scheme on
the same sensor streams. Position and velocity RMSE while the marker is seen, position error at the end of each 2 s
dropout (the drift), and ms per update of this filter on one core. Vision arrives 100-200 ms late at 15 Hz with
outliers; the flow velocity carries a bias; IMU and sonar are noisy."""
from __future__ import annotations

import argparse
import sys

import numpy as np

from landing_common.reports import print_and_write

from landing_ekf.flight_runs import FilterEstimator, in_view, run
from landing_ekf.flights import SensorConfig, approach_flight, cruise_flight, sensor_events

from .ekf_baselines import PaperScheme, VisionOnly

ESTIMATORS = {'landing_ekf': FilterEstimator, 'vision alone': VisionOnly, 'paper scheme': PaperScheme}


def flights(count: int):
    """Alternating approaches and cruises at 0.5 m/s, each with two 2 s dropouts and two vision outliers."""
    for k in range(count):
        rng = np.random.default_rng(100 + k)
        if k % 2 == 0:
            trajectory = approach_flight(speed=0.5)
            duration = trajectory.times[-1] + 1.0
            starts = (rng.uniform(4.0, 6.0), rng.uniform(9.0, 11.0))
        else:
            trajectory, duration = cruise_flight(speed=0.5), 20.0
            starts = (3.0 + 8 * rng.integers(0, 2), 11.0)
        config = SensorConfig(dropouts=[(s, s + 2.0) for s in starts],
                              outliers=[float(rng.uniform(2.0, duration - 1.0)) for _ in range(2)],
                              flow_bias=tuple(rng.uniform(-0.08, 0.08, 2)), yaw_offset=float(rng.uniform(-3, 3)),
                              stamp_lag=float(rng.uniform(0.0, 0.125)))
        yield trajectory, duration, config, k


def evaluate(count: int) -> dict:
    """Each estimator's errors, drift and cost over count generated flights."""
    results = {name: {'position_sq': [], 'velocity_sq': [], 'drift': [], 'seconds': 0.0, 'updates': 0}
               for name in ESTIMATORS}
    for trajectory, duration, config, seed in flights(count):
        events = sensor_events(trajectory, duration, config, seed=seed)
        for name, make in ESTIMATORS.items():
            track = run(make(), trajectory, events)
            a = track.arrays()
            err = np.linalg.norm(a['position'] - a['true_position'], axis=1)
            verr = np.linalg.norm(a['velocity'] - a['true_velocity'], axis=1)
            seen = in_view(a['t'], config)
            r = results[name]
            r['position_sq'] += list(err[seen] ** 2)
            r['velocity_sq'] += list(verr[seen] ** 2)
            r['drift'] += [float(err[np.searchsorted(a['t'], end) - 1]) for _, end in config.dropouts]
            r['seconds'] += track.seconds
            r['updates'] += track.updates
    return {name: {'position_rmse_m': float(np.sqrt(np.mean(r['position_sq']))),
                   'velocity_rmse_mps': float(np.sqrt(np.mean(r['velocity_sq']))),
                   'drift_mean_m': float(np.mean(r['drift'])), 'drift_max_m': float(np.max(r['drift'])),
                   'ms_per_update': 1000 * r['seconds'] / max(r['updates'], 1)}
            for name, r in results.items()}


def main(argv=None) -> int:
    """The bench_ekf command."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('--flights', type=int, default=10)
    parser.add_argument('--out', default='runs/bench_ekf.json')
    args = parser.parse_args(argv)
    data = {'results': evaluate(args.flights), 'arguments': vars(args)}
    print_and_write(data, table, args.out)
    return 0


def table(data: dict) -> str:
    """The benchmark's table from the JSON it writes."""
    results = data['results']
    lines = [f'{"estimator":14} {"pos RMSE (seen)":>16} {"vel RMSE":>9} {"drift 2 s mean":>15} {"max":>7} '
             f'{"ms/update":>10}']
    for name, r in results.items():
        lines.append(f'{name:14} {100 * r["position_rmse_m"]:13.2f} cm {r["velocity_rmse_mps"]:7.3f}/s '
                     f'{100 * r["drift_mean_m"]:12.1f} cm {100 * r["drift_max_m"]:5.1f}cm {r["ms_per_update"]:10.3f}')
    ours, paper = results['landing_ekf'], results['paper scheme']
    lines += ['', f'position RMSE: {paper["position_rmse_m"] / ours["position_rmse_m"]:.1f}x better than the paper\'s '
                  f'scheme; drift after 2 s: {paper["drift_mean_m"] / ours["drift_mean_m"]:.1f}x smaller']
    return '\n'.join(lines)


if __name__ == '__main__':
    sys.exit(main())
