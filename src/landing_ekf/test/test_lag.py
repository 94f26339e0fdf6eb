"""The vision delay measured by aligning the fixes with the flow's track (lag.py), alone and inside the filter, on
generated flights whose images are stamped a known time late."""
import numpy as np
import pytest

from landing_ekf.flight_runs import FilterEstimator, run
from landing_ekf.flights import SensorConfig, approach_flight, cruise_flight, sensor_events
from landing_ekf.lag import LagEstimator


def _unturned(_times, velocities):
    return velocities


def _measure(trajectory, delay: float, fix_noise: float, seed: int = 0):
    """The lag estimator fed a flight's noisy, biased flow and its fixes `delay` late; every measurement made."""
    rng = np.random.default_rng(seed)
    lag, out = LagEstimator(prior=0.06, prior_sigma=0.1), []
    for k, t in enumerate(np.arange(0.0, 20.0, 0.005)):
        velocity = trajectory(t)[1][:2]
        lag.add_flow(t, velocity + (0.03, -0.02) + rng.normal(0, 0.03, 2))
        if k % 13 == 0 and t > 1.0:
            fix = trajectory(t - delay)[0][:2] + rng.normal(0, fix_noise, 2)
            measured = lag.add_fix(t, fix, np.full(2, fix_noise ** 2 + 1e-6), _unturned)
            if measured is not None:
                out.append(measured)
    return out


@pytest.mark.parametrize('delay', [0.025, 0.175, 0.325])
def test_the_delay_of_a_flight_with_speed_changes_is_found(delay):
    measured = _measure(approach_flight(), delay, fix_noise=0.008)
    assert len(measured) >= 5
    assert measured[-1].delay == pytest.approx(delay, abs=0.03)
    assert abs(measured[-1].delay - delay) < 3 * measured[-1].sigma


def test_a_window_at_a_steady_velocity_measures_nothing_and_says_so():
    """Flown straight at 0.5 m/s, a late fix is only an offset: the curve is flat, the prior stays."""
    def straight(t):
        return np.array([0.5 * t, 0.1 * t, 0.8]), np.array([0.5, 0.1, 0.0])

    measured = _measure(straight, 0.3, fix_noise=0.008)
    assert measured and all(m.sigma > 0.085 and abs(m.delay - 0.06) < m.sigma for m in measured)  # the prior's


@pytest.mark.parametrize('stamp_lag', [0.025, 0.175, 0.325])
def test_the_filter_covers_100_to_400_ms_of_latency_without_retuning(stamp_lag):
    """Issue 27: 0.1-0.4 s of video latency (stamps 0.025-0.325 s late, the driver assuming 75 ms), the filter's
    defaults. Learnt by the filter's own fixes, the delay stopped at two thirds of the truth."""
    for trajectory in (approach_flight(), cruise_flight()):
        estimator = FilterEstimator()
        config = SensorConfig(stamp_lag=stamp_lag)
        a = run(estimator, trajectory, sensor_events(trajectory, trajectory.times[-1] + 1, config, seed=1)).arrays()
        assert estimator.filter.vision_delay == pytest.approx(stamp_lag, abs=0.03)
        settled = a['t'] > 8.0
        err = np.linalg.norm(a['position'] - a['true_position'], axis=1)[settled]
        assert np.sqrt(np.mean(err ** 2)) < 0.035
