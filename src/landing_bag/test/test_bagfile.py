"""Bags written through rosbags from rclpy-serialised messages read back exactly; broken bags are refused by name
and left as they were."""
import hashlib
import shutil

import pytest
from bags import T0, write_flight
from rclpy.duration import Duration
from rclpy.qos import QoSDurabilityPolicy, QoSProfile, QoSReliabilityPolicy
from rclpy.serialization import deserialize_message
from rosbags.rosbag2 import Writer
from sensor_msgs.msg import Imu

from landing_bag.bagfile import TYPESTORE, Bag, BagError, BagWriter, decode, offered_qos


def _digest(folder):
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(folder.iterdir())}


@pytest.mark.parametrize('storage, suffix', [('mcap', '.mcap'), ('sqlite3', '.db3')])
def test_both_storages_round_trip_rclpy_messages(tmp_path, storage, suffix):
    path = write_flight(tmp_path / 'bag', storage)
    assert (path / f'bag_0{suffix}').is_file()  # Jazzy's recorder's name: the bag's, then the split's number
    metadata = (path / 'metadata.yaml').read_text()
    assert 'version: 9' in metadata and 'ros_distro: jazzy' in metadata and f'bag_0{suffix}' in metadata
    with Bag(path) as bag:
        assert bag.topics['/ardrone/imu'] == 'sensor_msgs/msg/Imu' and bag.counts['/ardrone/imu'] == 400
        assert bag.start == T0 and bag.duration == pytest.approx(3.99, abs=0.02)
        imus = [m for m in bag.messages() if m.topic == '/ardrone/imu']
    assert [m.timestamp for m in imus] == sorted(m.timestamp for m in imus)
    back = deserialize_message(imus[7].data, Imu)  # rclpy reads what rosbags stored
    assert (back.header.stamp.sec, back.header.stamp.nanosec) == divmod(T0 + 70_000_000, 1_000_000_000)
    assert decode(imus[7]).header.stamp.nanosec == back.header.stamp.nanosec  # and so does rosbags


def test_topic_selection_and_start_offset(tmp_path):
    with Bag(write_flight(tmp_path / 'bag'), topics=['aruco_pose/pose']) as bag:
        assert list(bag.topics) == ['/aruco_pose/pose']  # given without its slash
        assert len(list(bag.messages(start_offset=2.0))) == 10
    with pytest.raises(BagError, match='no topic /nope in the bag'):
        Bag(tmp_path / 'bag', topics=['nope'])


def _broken(tmp_path, how):
    path = write_flight(tmp_path / 'bag')
    if how == 'no metadata':
        (path / 'metadata.yaml').unlink()
    elif how == 'bad metadata':
        (path / 'metadata.yaml').write_text('rosbag2_bagfile_information: [\n')
    elif how == 'no storage file':
        (path / 'bag_0.mcap').unlink()
    elif how == 'truncated mcap':
        data = (path / 'bag_0.mcap').read_bytes()
        (path / 'bag_0.mcap').write_bytes(data[:len(data) // 2])
    elif how == 'not a folder':
        shutil.rmtree(path)
        path.write_text('hello')
    return path


@pytest.mark.parametrize('how, message', [
    ('no metadata', 'missing metadata.yaml'),
    ('bad metadata', 'cannot open: Could not load YAML'),
    ('no storage file', 'cannot open'),
    ('truncated mcap', 'cannot open'),
    ('not a folder', 'not a bag folder'),
])
def test_broken_bags_are_refused_by_name_and_left_untouched(tmp_path, how, message):
    path = _broken(tmp_path, how)
    before = _digest(path) if path.is_dir() else path.read_bytes()
    with pytest.raises(BagError, match=message) as caught:
        with Bag(path) as bag:
            list(bag.messages())
    assert str(path) in str(caught.value)
    assert (_digest(path) if path.is_dir() else path.read_bytes()) == before


def test_a_topic_of_a_type_jazzy_does_not_know_is_named(tmp_path):
    path = tmp_path / 'bag'
    with Writer(path, version=9) as writer:
        writer.add_connection('ardrone/imu', 'sensor_msgs/msg/Imu', typestore=TYPESTORE)
        writer.add_connection('secret', 'my_pkg/msg/Secret', msgdef='int32 a', rihs01='RIHS01_' + '0' * 64)
    with pytest.raises(BagError, match='topic /secret has type my_pkg/msg/Secret, which ROS 2 Jazzy does not know'):
        Bag(path)
    with Bag(path, topics=['ardrone/imu']) as bag:  # the rest of the bag stays usable
        assert bag.counts['/ardrone/imu'] == 0


def test_the_writer_refuses_unknown_types_and_existing_bags(tmp_path):
    writer = BagWriter(tmp_path / 'bag', 'sqlite3')
    assert not writer.write('secret', 'my_pkg/msg/Secret', b'\x00\x01\x00\x00', 1)
    assert writer.refused == {'/secret': 'unknown type my_pkg/msg/Secret'}
    writer.close()
    with pytest.raises(BagError, match='cannot create'):
        BagWriter(tmp_path / 'bag')
    with pytest.raises(BagError, match="storage 'zip'"):
        BagWriter(tmp_path / 'other', 'zip')


def test_a_topic_is_listed_with_its_publishers_qos_even_without_a_message(tmp_path):
    latched = QoSProfile(depth=1, reliability=QoSReliabilityPolicy.RELIABLE,
                         durability=QoSDurabilityPolicy.TRANSIENT_LOCAL, lifespan=Duration(seconds=2.5))
    writer = BagWriter(tmp_path / 'bag')
    assert writer.add_topic('tf_static', 'tf2_msgs/msg/TFMessage', offered_qos([latched]))
    assert not writer.add_topic('/odd', 'no_msgs/msg/Odd') and writer.refused['/odd'] == 'unknown type no_msgs/msg/Odd'
    writer.close()
    with Bag(tmp_path / 'bag') as bag:
        assert bag.topics == {'/tf_static': 'tf2_msgs/msg/TFMessage'} and bag.counts['/tf_static'] == 0
        (qos,) = bag.qos['/tf_static']
    assert (qos.reliability.name, qos.durability.name, qos.depth) == ('RELIABLE', 'TRANSIENT_LOCAL', 1)
    assert (qos.lifespan.sec, qos.lifespan.nsec) == (2, 500_000_000)
