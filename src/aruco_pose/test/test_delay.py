"""The vision delay measured from the tilt (delay.py): the world's up as the images show it, lined up with the IMU's,
on generated tilts with a known delay, an attitude bias and noise; and how the stream uses it."""
import math

import numpy as np
import pytest

from aruco_pose.delay import TiltDelay
from aruco_pose.frames import up_in_base


def _quaternion(roll: float, pitch: float) -> tuple:
    """(x, y, z, w) of Ry(pitch) Rx(roll)."""
    cr, sr, cp, sp = math.cos(roll / 2), math.sin(roll / 2), math.cos(pitch / 2), math.sin(pitch / 2)
    return (sr * cp, cr * sp, -sr * sp, cr * cp)


def _tilt(t: float) -> tuple[float, float]:
    """A drone correcting its position in gusts: a few hundredths of a radian at 0.3-1.5 Hz."""
    return (0.04 * math.sin(2.1 * t) + 0.02 * math.sin(7.3 * t + 1.0),
            0.05 * math.sin(1.7 * t + 0.4) + 0.015 * math.sin(9.1 * t))


def _measure(delay: float, tilt=_tilt, seconds: float = 12.0, seed: int = 0):
    rng = np.random.default_rng(seed)
    estimator, estimates = TiltDelay(prior=0.06, prior_sigma=0.1), []
    bias = np.array([0.006, -0.009])  # the IMU's attitude bias: a constant difference, fitted away
    for k, t in enumerate(np.arange(0.0, seconds, 0.005)):
        estimator.add_imu(t, _quaternion(*(np.array(tilt(t)) + bias)))
        if k % 13 == 0 and t > 1.0:  # 15 images a second, each showing the tilt `delay` before its stamp
            seen = up_in_base(_quaternion(*tilt(t - delay)))[:2] + rng.normal(0, 0.005, 2)
            up = np.array([seen[0], seen[1], math.sqrt(1 - seen @ seen)])
            measured = estimator.add_view(t, up, 0.005)
            if measured is not None:
                estimates.append(measured)
    return estimates


@pytest.mark.parametrize('delay', [0.025, 0.175, 0.325])
def test_the_delay_is_found_within_two_windows(delay):
    estimates = _measure(delay)
    assert len(estimates) >= 3
    for e in estimates[1:]:
        assert e.delay == pytest.approx(delay, abs=0.015) and e.sigma < 0.02
        assert abs(e.delay - delay) < 3 * e.sigma


def test_a_drone_that_does_not_tilt_says_nothing_and_the_prior_stays():
    estimates = _measure(0.3, tilt=lambda t: (0.01, -0.02))
    assert estimates and all(e.delay == pytest.approx(0.06, abs=0.02) and e.sigma > 0.09 for e in estimates)


def test_a_gap_in_the_views_ends_a_window_and_a_camera_change_drops_it():
    estimator = TiltDelay()
    for k, t in enumerate(np.arange(0.0, 4.0, 0.005)):
        estimator.add_imu(t, _quaternion(*_tilt(t)))
    for t in np.arange(1.0, 2.5, 1 / 15):  # 1.5 s of views, then none for over a second
        assert estimator.add_view(t, up_in_base(_quaternion(*_tilt(t - 0.1))), 0.005) is None
    measured = estimator.add_view(3.8, up_in_base(_quaternion(*_tilt(3.7))), 0.005)
    assert measured is not None and measured.windows == 1 and measured.delay == pytest.approx(0.1, abs=0.02)
    estimator.break_window()
    assert estimator.windows == 1 and estimator.estimate == measured


def test_the_delay_is_used_only_once_measured():
    """Until the tilt pins the delay down an image counts as stamped at its capture (a rendered approach is)."""
    estimator = TiltDelay(prior=0.06, prior_sigma=0.1)
    assert estimator.measured() == 0.0
    for k, t in enumerate(np.arange(0.0, 12.0, 0.005)):
        estimator.add_imu(t, _quaternion(*_tilt(t)))
        if k % 13 == 0 and t > 1.0:
            estimator.add_view(t, up_in_base(_quaternion(*_tilt(t - 0.2))), 0.005)
    assert estimator.measured() == pytest.approx(0.2, abs=0.015)
