"""preflight.py's judgement of what the driver showed: each check at its limit, and what a skip does."""
import math

from landing_bringup.preflight import CHECKS, CameraSeen, Limits, Observations, evaluate, verdict


def _sound() -> Observations:
    return Observations(battery=0.9, states={'landed'}, tilt=math.radians(1.0), flat_trim='flat trim sent',
                        flat_trim_sent=True, navdata_packets=1000, navdata_missing=5, navdata_seconds=5.0,
                        round_trips=[0.004, 0.006, 0.05],
                        cameras={c: CameraSeen(30, 2.0, (640, 360), (640, 360)) for c in ('front', 'bottom')})


def _failed(o: Observations, limits: Limits = Limits()) -> set[str]:
    return {c.name for c in evaluate(o, limits) if not c.passed}


def test_a_sound_drone_passes_every_check_in_order():
    checks = evaluate(_sound())
    assert [c.name for c in checks] == list(CHECKS) and all(c.passed for c in checks)
    assert verdict(checks, set())[0]


def test_each_check_fails_past_its_limit_and_says_what_it_saw():
    cases = {'battery': {'battery': 0.29}, 'landed': {'states': {'landed', 'flying'}},
             'level': {'tilt': math.radians(5.5)}, 'flat_trim': {'flat_trim_sent': False},
             'navdata_rate': {'navdata_packets': 790, 'navdata_missing': 0},
             'link_loss': {'navdata_missing': 21}, 'link_latency': {'round_trips': [0.2, 0.3, 0.01]}}
    for name, change in cases.items():
        o = _sound()
        for key, value in change.items():
            setattr(o, key, value)
        assert _failed(o) == {name}, (name, [c for c in evaluate(o) if not c.passed])
    o = _sound()
    o.cameras['bottom'] = CameraSeen(10, 2.0, (640, 360), (640, 360))  # 5 fps
    assert _failed(o) == {'video_bottom'}
    o.cameras['bottom'] = CameraSeen(30, 2.0, (640, 360), (640, 480))
    failed = [c for c in evaluate(o) if not c.passed]
    assert [c.name for c in failed] == ['calibration_bottom'] and 'does not fit the stream' in failed[0].value


def test_nothing_heard_fails_every_check_that_needs_it():
    assert _failed(Observations()) == set(CHECKS)


def test_a_skipped_check_does_not_refuse_and_is_marked():
    o = _sound()
    o.battery = 0.1
    ok, lines = verdict(evaluate(o), {'battery'})
    assert ok and lines[0].split()[:3] == ['skipped', 'battery', '10']
    assert not verdict(evaluate(o), set())[0] and evaluate(o, Limits(battery_min=0.05))[0].passed
