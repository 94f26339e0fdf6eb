"""The Euler angles against scipy's (an independent implementation), REP-103's fixed-axis roll, pitch, yaw."""
import math

import numpy as np
from scipy.spatial.transform import Rotation

from landing_common.quaternions import roll_pitch_yaw, yaw


def test_roll_pitch_yaw_are_scipys_extrinsic_xyz_angles():
    rng = np.random.default_rng(3)
    for q in Rotation.random(200, random_state=rng).as_quat():  # x, y, z, w
        expected = Rotation.from_quat(q).as_euler('xyz')
        got = roll_pitch_yaw(*q)
        assert np.allclose(got, expected, atol=1e-9) or abs(abs(got[1]) - math.pi / 2) < 1e-3
        assert yaw(*q) == got[2]


def test_a_quaternion_a_rounding_off_unit_at_the_pole_gives_pitch_not_nan():
    s = math.sqrt(0.5) * (1 + 1e-12)
    roll, pitch, _ = roll_pitch_yaw(0.0, s, 0.0, s)
    assert pitch == math.pi / 2 and math.isfinite(roll)
