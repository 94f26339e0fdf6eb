"""Navdata -> REP-103 quantities on the real captures."""
import math

import pytest

from ardrone_driver import conversions
from ardrone_driver.navdata import decode


def test_landed_capture_at_rest(captures):
    p = decode((captures / 'navdata_full_landed.bin').read_bytes())
    att = conversions.attitude(p)
    assert att.roll == pytest.approx(math.radians(0.550)) and att.pitch == pytest.approx(math.radians(-2.974))
    assert att.yaw == pytest.approx(math.radians(-1.933))
    ax, ay, az = conversions.linear_acceleration(p)
    assert az == pytest.approx(0.942528 * 9.80665, rel=1e-4) and ay == pytest.approx(0.033319 * 9.80665, rel=1e-3)
    gx, gy, gz = conversions.angular_velocity(p)
    assert (gx, gy, gz) == pytest.approx((math.radians(-0.11236), math.radians(-0.06872), math.radians(-0.06201)),
                                         rel=1e-3)
    assert conversions.sonar_range(p) == pytest.approx(0.243)
    assert conversions.battery(p) == (0.5, pytest.approx(11.686))
    assert conversions.state_name(p) == 'landed'


def test_flying_capture_velocity_and_quaternion(captures):
    p = decode((captures / 'navdata_demo_inflight.bin').read_bytes())
    assert conversions.velocity(p) == pytest.approx((0.26848, 0.19525, 0.0), abs=1e-5)
    assert conversions.sonar_range(p) is None  # demo mode has no raw sonar
    x, y, z, w = conversions.attitude(p).quaternion()
    assert x * x + y * y + z * z + w * w == pytest.approx(1.0)
    assert conversions.state_name(p) == 'flying'
