"""The evaluation of a bag whose errors and latencies are known by construction."""
import pytest
from bags import landing_error, write_flight

from landing_bag.bagfile import Bag
from landing_bag.evaluation import evaluate
from landing_bag.pacing import Pacing


def test_errors_latencies_and_detection_rate_are_the_constructed_ones(tmp_path):
    with Bag(write_flight(tmp_path / 'bag', vision_offset=0.02, latency=0.1)) as bag:
        summary, series = evaluate(bag)
    assert summary['frames'] == 40 and summary['detections'] == 20 and summary['detection_rate'] == 0.5
    assert summary['vision_error_m']['horizontal']['median'] == pytest.approx(0.02, abs=1e-6)
    assert summary['vision_error_m']['vertical']['max'] == pytest.approx(0.0, abs=1e-6)
    assert summary['filter_error_m']['horizontal_rmse'] == pytest.approx(0.0, abs=1e-9)
    assert summary['latency_ms']['vision']['median'] == pytest.approx(100.0, abs=0.01)
    assert summary['latency_ms']['odom']['median'] == pytest.approx(5.0, abs=0.01)
    assert summary['outcome'] == 'landed' and summary['time_s'] == pytest.approx(2.5)
    assert summary['landing_error_m'] == pytest.approx(landing_error(3.0), abs=1e-3)
    assert [p for _, p in series['phase']] == ['idle', 'approach', 'landed']


def test_a_frame_count_from_elsewhere_for_bags_without_images(tmp_path):
    with Bag(write_flight(tmp_path / 'bag'), topics=['aruco_pose/pose', 'sim/ground_truth']) as bag:
        summary, _ = evaluate(bag, frames=80)
    assert summary['detection_rate'] == 0.25 and summary['outcome'] is None


def test_pacing_scales_bag_time_by_the_rate():
    pacing = Pacing(first=10_000_000_000, rate=2.0)
    assert pacing.due(14_000_000_000) == pytest.approx(2.0)
    assert pacing.bag_time(2.0) == 14_000_000_000
    with pytest.raises(ValueError, match='rate must be > 0'):
        Pacing(0, 0.0)
