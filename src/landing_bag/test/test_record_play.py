"""The recorder and the player as processes over real DDS: what synthetic publishers send is in the bag, closed by
Ctrl-C; what the player plays arrives with its /clock, in order, at the asked rate."""
import signal
import subprocess
import time
from pathlib import Path

import pytest
import yaml
from ament_index_python.packages import get_package_prefix
from bags import T0, write_flight
from mcap.reader import make_reader
from rclpy.qos import qos_profile_sensor_data
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu
from std_msgs.msg import String

from landing_bag.bagfile import Bag, decode
from landing_common.testing import peer_node, spun_nodes, wait_until


def _executable(name: str) -> str:
    return str(Path(get_package_prefix('landing_bag')) / 'lib' / 'landing_bag' / name)


@pytest.fixture
def peer(domain_id):
    with spun_nodes(domain_id, peer_node) as (node,):
        yield node


def _stop(child: subprocess.Popen) -> str:
    if child.poll() is None:
        child.send_signal(signal.SIGINT)
    try:
        out, _ = child.communicate(timeout=10)
    except subprocess.TimeoutExpired:
        child.kill()
        out, _ = child.communicate()
    return out


@pytest.mark.parametrize('storage', ['mcap', 'sqlite3'])
def test_the_recorder_writes_what_the_graph_publishes_and_closes_on_ctrl_c(tmp_path, peer, process_env, storage):
    imu = peer.create_publisher(Imu, 'ardrone/imu', qos_profile_sensor_data)  # best effort, as the driver's
    phase = peer.create_publisher(String, 'landing/phase', 10)
    phase_hash = peer.get_publishers_info_by_topic('/landing/phase')[0].topic_type_hash
    out, log = tmp_path / 'bag', tmp_path / 'record.log'
    with open(log, 'w') as stdout:
        child = subprocess.Popen([_executable('record'), str(out), '--storage', storage, '--exclude', 'ignored',
                                  '--await-publishers', 'ardrone/imu', '/landing/phase'],
                                 env=process_env, stdout=stdout, stderr=subprocess.STDOUT, text=True)
    ignored = peer.create_publisher(String, 'ignored_topic', 10)
    try:
        # Ready means matched: from then on nothing published may go unrecorded, without a sleep to make sure.
        ready = 'record: ready (/ardrone/imu /landing/phase)'
        assert wait_until(lambda: ready in log.read_text(), 15.0), log.read_text()
        for k in range(50):
            msg = Imu()
            msg.header.stamp.sec = k
            imu.publish(msg)
            ignored.publish(String(data='x'))
            if k % 10 == 0:
                phase.publish(String(data=f'phase {k}'))
            time.sleep(0.01)
    finally:
        _stop(child)
    assert child.returncode == 0, log.read_text()
    assert 'closed' in log.read_text()
    with Bag(out) as bag:
        # Everything but the excluded topic, the graph's logs and parameter events included (as ros2 bag --all).
        assert set(bag.topics) == {'/ardrone/imu', '/landing/phase', '/rosout', '/parameter_events'}
        messages = list(bag.messages())
    if storage == 'mcap':
        imu_hash = peer.get_publishers_info_by_topic('/ardrone/imu')[0].topic_type_hash
        _check_type_hashes(out, {'/ardrone/imu': str(imu_hash), '/landing/phase': str(phase_hash)})
    stamps = [decode(m).header.stamp.sec for m in messages if m.topic == '/ardrone/imu']
    assert len(stamps) >= 45 and stamps == sorted(stamps)
    assert [decode(m).data for m in messages if m.topic == '/landing/phase'] == [f'phase {k}' for k in range(0, 50, 10)]


def _check_type_hashes(bag: Path, expected: dict[str, str]) -> None:
    """Each mcap channel carries its type's hash as Jazzy's recorder writes it: the one rmw gives the publisher,
    and the one in metadata.yaml."""
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    listed = {t['topic_metadata']['name']: t['topic_metadata']['type_description_hash']
              for t in info['topics_with_message_count']}
    with open(bag / 'bag_0.mcap', 'rb') as stream:
        channels = {c.topic: c for c in make_reader(stream).get_summary().channels.values()}
    for topic, digest in expected.items():
        assert channels[topic].metadata['topic_type_hash'] == listed[topic] == digest
    assert all(c.metadata['topic_type_hash'].startswith('RIHS01_') for c in channels.values())


def test_the_recorder_refuses_an_existing_folder(tmp_path, process_env):
    done = subprocess.run([_executable('record'), str(tmp_path)], env=process_env, capture_output=True, text=True,
                          timeout=30)
    assert done.returncode == 2 and 'exists already' in done.stderr


def test_the_player_replays_in_order_with_clock_at_the_rate(tmp_path, peer, process_env):
    bag = write_flight(tmp_path / 'bag', seconds=2.0)
    got, clocks = [], []
    peer.create_subscription(Imu, 'ardrone/imu', lambda m: got.append((time.monotonic(), m.header.stamp)),
                             qos_profile_sensor_data)
    peer.create_subscription(Clock, '/clock', lambda m: clocks.append(m.clock.sec * 10**9 + m.clock.nanosec), 100)
    child = subprocess.Popen([_executable('play'), str(bag), '--rate', '2', '--start', '0.5', '--topics',
                              'ardrone/imu', '--wait', '10'], env=process_env, stdout=subprocess.PIPE,
                             stderr=subprocess.STDOUT, text=True)
    try:
        out, _ = child.communicate(timeout=30)
    finally:
        _stop(child)
    assert child.returncode == 0, out
    assert 'play: 150 messages' in out
    assert wait_until(lambda: len(got) >= 145, 5.0), len(got)  # best-effort reader on loopback; the last in flight
    sent = [s.sec * 10**9 + s.nanosec for _, s in got]
    assert sent == sorted(sent) and sent[0] >= T0 + 500_000_000
    span = got[-1][0] - got[0][0]
    assert 0.6 < span < 1.2  # 1.5 s of bag at rate 2
    # the player's last /clock may still be in flight when the last IMU message is in (beside a benchmark on two
    # cores it came 10 ms short): wait for it as for the messages
    assert wait_until(lambda: clocks and clocks[-1] >= T0 + 1_980_000_000, 5.0), clocks[-3:]
    assert clocks == sorted(clocks)


@pytest.mark.parametrize('how', ['no metadata', 'unknown topic'])
def test_the_player_refuses_a_broken_bag_with_exit_2(tmp_path, process_env, how):
    bag = write_flight(tmp_path / 'bag', seconds=0.5)
    args = []
    if how == 'no metadata':
        (bag / 'metadata.yaml').unlink()
    else:
        args = ['--topics', 'nope']
    done = subprocess.run([_executable('play'), str(bag), *args], env=process_env, capture_output=True, text=True,
                          timeout=30)
    assert done.returncode == 2
    assert ('missing metadata.yaml' if how == 'no metadata' else 'no topic /nope') in done.stderr
