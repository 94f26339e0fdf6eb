"""FilterInputs on real message types (no node): what a busy node's out-of-order messages do to the output."""
from landing_ekf.filter import FilterConfig
from landing_ekf.inputs import FilterInputs
from sensor_msgs.msg import Imu


def _imu(t: float, yaw_rate: float) -> Imu:
    msg = Imu()
    msg.header.stamp.sec, msg.header.stamp.nanosec = int(t), int(round((t - int(t)) * 1e9))
    msg.orientation.w = 1.0
    msg.linear_acceleration.z = 9.81
    msg.angular_velocity.z = yaw_rate
    return msg


def test_a_late_imu_sample_does_not_turn_the_published_rate_back():
    inputs = FilterInputs(FilterConfig())
    inputs.imu(_imu(10.00, 0.1), now=10.01)
    inputs.imu(_imu(10.02, 0.3), now=10.03)
    inputs.imu(_imu(10.01, 0.2), now=10.04)  # taken after the newer one
    assert inputs.angular == (0.0, 0.0, 0.3)
    inputs.time_jumped(5.0)  # a replay looping: its samples are new again
    inputs.imu(_imu(5.00, 0.5), now=5.01)
    assert inputs.angular == (0.0, 0.0, 0.5)


def test_a_malformed_vision_delay_is_rejected_and_counted():
    inputs = FilterInputs(FilterConfig(), 'landing_pad')
    for bad in ([0.1], [float('nan'), 0.01], [2.0, 0.01], [0.1, 0.0]):
        inputs.delay(bad)
    assert inputs.counters['vision_delay: expected [delay in 0-1 s, sigma > 0], rejected'] == 4
    inputs.delay([0.2, 0.01])
    assert inputs.counters['delay_before_start'] == 1 and inputs.filter.vision_delay is None
