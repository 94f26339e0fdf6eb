"""The pad on a ground robot (pad_motion.py): its paths over the floor, the drone's state taken in its moving frame
(what the cameras see and the truth), and the scenario key."""
import math

import numpy as np
import pytest
import yaml

from ardrone_sim.build import truth_message
from ardrone_sim.emulator import DroneEmulator, EmulatorConfig
from ardrone_sim.motion import DroneState
from ardrone_sim.pad_motion import STILL, PadMotion, in_pad
from ardrone_sim.scenario import ScenarioError, load_scenario

PATHS = [PadMotion('line', speed=0.5, half_length=1.0, heading=0.4), PadMotion('circle', speed=0.5, radius=1.5),
         PadMotion('wander', speed=0.5, turn_rate=0.6, accel=0.4, seed=3)]


@pytest.mark.parametrize('motion', PATHS, ids=lambda m: m.kind)
def test_each_path_starts_at_the_origin_keeps_its_speed_and_its_velocity_is_its_derivative(motion):
    assert motion.pose(None) is STILL and motion.pose(0.0) is STILL
    h = 1e-4
    for t in np.arange(0.05, 30.0, 0.37):
        pose, ahead, behind = motion.pose(t), motion.pose(t + h), motion.pose(t - h)
        assert pose.speed <= 0.5 + 1e-9
        if motion.kind != 'wander':  # the wander's rates hold over its 10 ms steps
            assert (ahead.x - behind.x) / (2 * h) == pytest.approx(pose.vx, abs=1e-4)
            assert (ahead.y - behind.y) / (2 * h) == pytest.approx(pose.vy, abs=1e-4)
            assert (ahead.yaw - behind.yaw) / (2 * h) == pytest.approx(pose.yaw_rate, abs=1e-4)


def test_the_line_turns_back_at_its_ends_and_the_circle_turns_with_its_path():
    line = PATHS[0]
    end = line.pose(math.pi / 2 * 1.0 / 0.5)  # a quarter period: the far end, standing
    assert math.hypot(end.x, end.y) == pytest.approx(1.0) and end.speed == pytest.approx(0.0, abs=1e-9)
    assert math.atan2(end.y, end.x) == pytest.approx(0.4) and end.yaw == 0.0
    circle = PATHS[1]
    for t in (1.0, 5.0, 9.4):
        pose = circle.pose(t)
        assert math.hypot(pose.x, pose.y - 1.5) == pytest.approx(1.5)
        assert pose.yaw == pytest.approx(math.atan2(pose.vy, pose.vx))  # its x along the motion
        assert pose.speed == pytest.approx(0.5)


def test_the_wander_is_seeded_bounded_and_starts_when_asked():
    a, b = PadMotion('wander', speed=0.4, turn_rate=0.5, accel=0.2, seed=7, start=2.0), \
        PadMotion('wander', speed=0.4, turn_rate=0.5, accel=0.2, seed=7, start=2.0)
    assert a.pose(1.9) is STILL
    poses = [a.pose(t) for t in np.arange(2.0, 40.0, 0.1)]
    assert [b.pose(t) for t in np.arange(2.0, 40.0, 0.1)] == poses
    assert max(abs(p.yaw_rate) for p in poses) <= 0.5 and max(p.speed for p in poses) == pytest.approx(0.4)
    assert a.pose(2.0 + 1.0).speed == pytest.approx(0.2, abs=0.01)  # speeding up at 0.2 m/s^2


def test_a_drone_carried_along_with_the_pad_sees_it_still_below():
    circle = PATHS[1]
    pad = circle.pose(4.0)
    state = DroneState(position=np.array([pad.x, pad.y, 0.8]), velocity=np.array([pad.vx, pad.vy, 0.0]),
                       psi=-pad.yaw, yaw_rate=-pad.yaw_rate)
    seen = in_pad(state, pad)
    assert np.allclose(seen.position, (0.0, 0.0, 0.8)) and np.allclose(seen.velocity, 0.0, atol=1e-12)
    assert seen.psi == pytest.approx(0.0) and seen.yaw_rate == pytest.approx(0.0)
    ahead = in_pad(DroneState(position=np.array([pad.x + math.cos(pad.yaw), pad.y + math.sin(pad.yaw), 0.8])), pad)
    assert np.allclose(ahead.position, (1.0, 0.0, 0.8))  # 1 m along the pad's x
    assert state.position[0] == pad.x  # the floor-frame state is not changed


def test_the_truth_is_taken_in_the_moving_pad_frame():
    emulator = DroneEmulator(EmulatorConfig(start=(0.0, 0.0, 0.8), pad_motion=PadMotion('line', speed=0.5)))
    now = [100.0]
    emulator.clock = lambda: now[0]
    emulator.flight_start = 100.0 - 2 * math.pi  # x = L sin(v t / L), L 1 m: back at the start, going -x
    pad = emulator.pad_pose()
    assert pad.x == pytest.approx(0.0, abs=1e-9) and pad.vx == pytest.approx(-0.5)
    emulator.flight_start = 100.0 - math.pi  # the far end, +1 m
    truth = truth_message(emulator, None)
    assert truth.pose.pose.position.x == pytest.approx(-1.0) and truth.pose.pose.position.y == pytest.approx(0.0)


@pytest.mark.parametrize('value, message', [
    ({'kind': 'zigzag'}, "kind 'zigzag'"), ({'kind': 'line', 'speed': -1}, 'speed must be at least 0'),
    ({'kind': 'circle', 'radius': 0}, 'radius must be above 0'), ({'kind': 'line', 'sped': 1}, "unknown key 'sped'"),
    ('line', 'pad_motion must be a dict'), ({'kind': 'line', 'speed': 'fast'}, 'pad_motion')])
def test_a_bad_pad_motion_is_refused_with_its_key(tmp_path, value, message):
    path = tmp_path / 'bad.yaml'
    path.write_text(yaml.safe_dump({'pad_motion': value}))
    with pytest.raises(ScenarioError, match=message):
        load_scenario(path)
