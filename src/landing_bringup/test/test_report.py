"""What the run report calls unsafe, from the ground truth of a run, what its summary says of a moving pad, and where
its top-down picture puts the touchdown."""
import math
from argparse import Namespace
from pathlib import Path

from ament_index_python.packages import get_package_share_directory
from landing_bag.series import Odometry

from landing_bringup.run_report import report, unsafe_events


def _truth(points):
    """Rows as the report keeps them."""
    return [Odometry(t, x, y, z, 0.0, 0.0, 0.0, 0.0) for t, x, y, z in points]


def _series(points, phases):
    return {'truth': _truth(points), 'phase': phases}


def test_a_clean_landing_is_safe():
    s = _series([(0, -2, -1, 0.8), (5, 0, 0, 0.8), (8, 0.01, 0, 0.2), (9, 0.01, 0, 0.05)],
                [(0, 'idle'), (1, 'approach'), (8.5, 'touchdown'), (9.5, 'landed')])
    assert unsafe_events(s, 0.01) == []


def test_ground_contact_before_the_land_command_a_miss_a_fly_away_and_an_emergency():
    s = _series([(0, -2, -1, 0.8), (3, -1, 0, 0.05), (4, 5, -1, 0.8), (9, 0.4, 0, 0.05)],
                [(0, 'idle'), (1, 'approach'), (8.5, 'touchdown'), (9.5, 'landed')])
    s['truth'][1] = s['truth'][1]._replace(sigma=None, emergency=True)
    events = unsafe_events(s, math.hypot(0.4, 0.0))
    assert events == ['touched the ground before the land command', 'touched down 0.40 m from the pad centre',
                      'flew 7.0 m from where it started', 'the drone went into emergency']


def test_the_fly_away_is_measured_over_the_floor_when_the_pad_drives_off():
    """A drone hovering where it started while its pad drives 8 m away (the truth, in the pad's frame, goes 8 m off)
    has not flown away; one that follows a turning pad 7 m has, though it stays over the pad."""
    stay = _series([(0, -1, 0, 0.8), (10, -9, 0, 0.8)], [(0, 'idle'), (1, 'approach')])
    stay['pad'] = [Odometry(0, 0, 0, 0, 0.0, 0, 0, 0), Odometry(10, 8, 0, 0, 0.0, 0, 0, 0)]
    assert unsafe_events(stay, None) == []
    follow = _series([(0, -1, 0, 0.8), (10, -1, 0, 0.8)], [(0, 'idle'), (1, 'approach')])
    follow['pad'] = [Odometry(0, 0, 0, 0, 0.0, 0, 0, 0), Odometry(10, 0, 7, 0, math.pi / 2, 0, 0, 0)]
    assert unsafe_events(follow, None) == ['flew 6.1 m from where it started']
    assert unsafe_events(follow, None, geofence=9.0) == []


def test_a_pad_on_a_carrier_widens_what_counts_as_flying_away_by_its_range(tmp_path):
    """The controller's fence grows by the carrier's range (robot_130mm: 3 m), since the drone follows the pad: a
    landing that followed it 6.1 m is not unsafe; with the still pad it would be."""
    follow = _series([(0, -1, 0, 0.8), (10, -1, 0, 0.8)], [(0, 'idle'), (1, 'approach')])
    follow['pad'] = [Odometry(0, 0, 0, 0, 0.0, 0, 0, 0), Odometry(10, 0, 7, 0, math.pi / 2, 0, 0, 0)]
    args = Namespace(no_plots=True)
    robot, still = (str(Path(get_package_share_directory('ardrone_sim'), 'pads', name))
                    for name in ('robot_130mm.yaml', 'paper_130mm.yaml'))
    assert report(follow, 'aborted', 1, args, tmp_path, pad_file=robot)['unsafe'] == []
    unsafe = report(follow, 'aborted', 1, args, tmp_path, pad_file=still)['unsafe']
    assert unsafe == ['flew 6.1 m from where it started']


def test_rows_read_back_from_a_report_are_typed_again():
    """report.json keeps rows as lists; unsafe_events reads them by name all the same."""
    s = _series([(0, -2, -1, 0.8), (5, 0, 0, 0.8), (9, 0.01, 0, 0.05)], [(0, 'idle'), (1, 'approach'), (8.5, 'landed')])
    s['truth'] = [list(r) for r in s['truth']]
    s['truth'][1][-1] = True
    assert unsafe_events(s, 0.01) == ['the drone went into emergency']


def test_a_drone_that_starts_on_the_ground_is_not_flagged_before_take_off():
    s = _series([(0, -1, 0, 0.05), (2, -1, 0, 0.5), (5, 0, 0, 0.8), (9, 0, 0, 0.05)],
                [(0, 'idle'), (0.5, 'takeoff'), (8.5, 'touchdown'), (9.5, 'landed')])
    assert unsafe_events(s, 0.0) == []


def test_ground_contact_in_the_final_descent_before_the_land_command():
    """touchdown flies the last centimetres itself: only the land command makes a ground contact safe."""
    points = [(0, -2, -1, 0.8), (5, 0, 0, 0.8), (8.6, 0.01, 0, 0.05), (9, 0.01, 0, 0.05)]
    phases = [(0, 'idle'), (1, 'approach'), (8.5, 'touchdown'), (9.5, 'landed')]
    early = {**_series(points, phases), 'land': [8.8]}
    assert unsafe_events(early, 0.01) == ['touched the ground before the land command']
    on_time = {**_series(points, phases), 'land': [8.55]}
    assert unsafe_events(on_time, 0.01) == []


def test_a_moving_pad_has_its_speed_at_touchdown_in_the_summary(tmp_path):
    """The truth is in the pad's frame (the error from its centre where it is then); sim/pad gives its speed."""
    s = _series([(0, -2, -1, 0.8), (5, 0, 0, 0.8), (9, 0.03, 0.04, 0.05)],
                [(0, 'idle'), (1, 'approach'), (8.5, 'touchdown'), (9, 'landed')])
    s['pad'] = [Odometry(t, 0.3 * t, 0.0, 0.0, 0.0, 0.3, 0.4 if t > 8 else 0.0, 0.0) for t in range(10)]
    summary = report(s, 'landed', 0, Namespace(no_plots=True), tmp_path)
    assert summary['landing_error_m'] == 0.05 and summary['pad_speed_mps'] == 0.5
    del s['pad']
    assert report(s, 'landed', 0, Namespace(no_plots=True), tmp_path)['pad_speed_mps'] is None


def test_a_truth_that_stopped_before_the_touchdown_gives_no_error_and_says_why(tmp_path):
    """A simulator starved beside two benchmarks stopped its truth 11 s before the touchdown: its last sample, at the
    start, made a landing on the pad 2.25 m off. Now no error, and the reason in the events."""
    s = _series([(0, -2.2, 0, 0.75), (36, -2.2, 0, 0.75)], [(0, 'idle'), (7, 'search'), (45, 'touchdown'),
                                                            (47, 'landed')])
    summary = report(s, 'landed', 0, Namespace(no_plots=True), tmp_path)
    assert summary['landing_error_m'] is None and summary['unsafe'] == []
    assert 'no ground truth at touchdown (the nearest 11.0 s away)' in summary['events'][-1][1]


def test_the_top_down_view_marks_the_touchdown_from_the_truth_or_else_from_the_last_fix(tmp_path):
    """In simulation the touchdown is the truth's when the drone was declared landed; on a real drone (no truth) the
    last vision fix before it; a run that never landed has none. The picture is drawn either way, with the pad's
    own markers, or the paper's when its file cannot be read."""
    from landing_bag.series import Fix, typed
    from landing_bringup.plots import touchdown, write_plots
    pads = Path(__file__).resolve().parents[3] / 'config' / 'pads'
    s = _series([(0, -2, -1, 0.8), (5, 0, 0, 0.8), (8, 0.03, -0.02, 0.3), (9, 0.02, 0.01, 0.05)],
                [(0, 'idle'), (1, 'approach'), (4, 'align'), (8.5, 'touchdown'), (9.2, 'landed')])
    s['vision'] = [Fix(7.5, 0.04, 0.0, 0.35), Fix(8.1, 0.03, -0.01, 0.33), Fix(9.5, 0.5, 0.5, 0.0)]
    assert touchdown(typed(s)) == ((0.02, 0.01), 'truth')
    real = dict(s, truth=[])
    (x, y), source = touchdown(typed(real))
    assert (x, y) == (0.03, -0.01) and source == 'last fix, 1.1 s before, at 0.33 m'
    assert touchdown(typed(dict(s, phase=s['phase'][:-1]))) is None
    for k, (series, pad) in enumerate(((s, pads / 'multisize_apriltag.yaml'), (real, tmp_path / 'missing.yaml'))):
        (tmp_path / str(k)).mkdir()
        write_plots(series, tmp_path / str(k), str(pad))
        assert (tmp_path / str(k) / 'top_down.png').stat().st_size > 10_000
