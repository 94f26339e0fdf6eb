"""Recording a simulated landing to a rosbag2 bag, evaluating it offline, replaying it into aruco_pose and
landing_ekf alone, and refusing broken bags: the installed commands, each run in a ROS domain of its own."""
import hashlib
import json
import math
import os
import shutil
import signal
import subprocess
import time

import pytest
import yaml
from conftest import WORKSPACE, installed
from test_landing_e2e import _alive, _children
from geometry_msgs.msg import TwistStamped
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from landing_bag.bagfile import TYPESTORE, Bag, BagWriter
from nav_msgs.msg import Odometry
from rclpy.serialization import serialize_message
from rosbags.rosbag2 import Writer
from sensor_msgs.msg import Imu, Range

RECORDED_TOPICS = {'/ardrone/image_raw', '/ardrone/imu', '/ardrone/velocity', '/ardrone/sonar', '/aruco_pose/pose',
                   '/landing/odom', '/landing/phase', '/sim/ground_truth', '/cmd_vel'}


def _run(args, tmp, domain=None, timeout=240):
    """An installed command with its run folder under tmp (and a ROS domain, for the commands that start nodes)."""
    extra = ['--runs-dir', str(tmp)] + ([] if domain is None else ['--domain-id', str(domain)])
    return subprocess.run(args + extra, capture_output=True, text=True, timeout=timeout, cwd=WORKSPACE)


def _report(folder):
    return json.loads((folder / 'report.json').read_text())['summary']


@pytest.fixture(scope='module')
def recorded(tmp_path_factory):
    """One recorded landing from the paper's start in the calm world (replay is judged here, not the room): (run
    folder, its live report)."""
    runs = tmp_path_factory.mktemp('runs')
    domain = 1 + (os.getpid() * 11) % 100
    done = _run([installed('landing_bringup', 'land'), '--record', '--quiet', '--no-plots', '--timeout', '60',
                 '--scenario', str(WORKSPACE / 'config' / 'sim' / 'calm.yaml')], runs, domain)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    folder = next(runs.glob('land-*'))
    return folder, _report(folder)


def test_a_recorded_landing_is_an_ordinary_bag_that_evaluates_like_the_live_run(recorded, tmp_path):
    folder, live = recorded
    with Bag(folder / 'bag') as bag:
        assert RECORDED_TOPICS <= set(bag.topics)
        assert bag.topics['/ardrone/image_raw'] == 'sensor_msgs/msg/Image'
    _check_what_a_viewer_needs(folder / 'bag')
    _check_with_an_independent_reader(folder / 'bag')
    assert any(p.suffix == '.mcap' for p in (folder / 'bag').iterdir())
    done = _run([installed('landing_bringup', 'evaluate'), str(folder / 'bag')], tmp_path)
    assert done.returncode == 0, done.stderr
    offline = _report(next(tmp_path.glob('evaluate-*')))
    assert offline['outcome'] == 'landed'
    assert offline['landing_error_m'] == pytest.approx(live['landing_error_m'], abs=0.01)
    assert offline['time_s'] == pytest.approx(live['time_s'], abs=0.5)
    # How many frames aruco_pose had time for depends on the machine's load; that it found the pad, and how well,
    # does not.
    assert offline['detections'] >= 20 and offline['vision_error_m']['horizontal']['median'] < 0.03
    assert 75 <= offline['latency_ms']['vision']['median'] < 400  # the drone's 75-200 ms video latency and more
    assert (next(tmp_path.glob('evaluate-*')) / 'xyz.png').exists()


def _check_with_an_independent_reader(path):
    """The mcap library (not rosbags, which wrote it) reads the bag as metadata.yaml describes it: the file Jazzy's
    recorder would name, each topic's type, type hash and message count, the publishers' QoS on each channel
    (latched ones latched), the logs too, and messages that decode."""
    info = yaml.safe_load((path / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert info['ros_distro'] == 'jazzy' and info['relative_file_paths'] == ['bag_0.mcap']
    listed = {t['topic_metadata']['name']: t for t in info['topics_with_message_count']}
    with open(path / 'bag_0.mcap', 'rb') as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        channels = {c.topic: c for c in summary.channels.values()}
        assert set(channels) == set(listed) and {'/rosout', '/tf_static'} <= set(channels)
        for topic, channel in channels.items():
            assert summary.schemas[channel.schema_id].name == listed[topic]['topic_metadata']['type']
            assert summary.statistics.channel_message_counts.get(channel.id, 0) == listed[topic]['message_count']
            assert channel.metadata['topic_type_hash'] == listed[topic]['topic_metadata']['type_description_hash']
            qos = yaml.safe_load(channel.metadata['offered_qos_profiles'])
            assert qos and qos == listed[topic]['topic_metadata']['offered_qos_profiles']
        assert {q['durability'] for q in yaml.safe_load(channels['/tf_static'].metadata['offered_qos_profiles'])} \
            == {'transient_local'}
        decoded = next(m.decoded_message for m in reader.iter_decoded_messages(topics=['/tf_static']))
    assert {t.child_frame_id for t in decoded.transforms} == {'ardrone_front_optical', 'ardrone_bottom_optical'}


def _check_what_a_viewer_needs(path):
    """The camera mountings (latched, sent before the recorder subscribed), the pad, the drone's transform each
    time the filter published, and the flown path: what RViz draws a landing from."""
    viewer = {'/tf_static', '/tf', '/aruco_pose/pad_markers', '/landing/path'}
    with Bag(path, topics=viewer | {'/landing/odom'}) as bag:
        assert bag.topics['/tf'] == bag.topics['/tf_static'] == 'tf2_msgs/msg/TFMessage'
        got = {topic: [] for topic in viewer | {'/landing/odom'}}
        for m in bag.messages():
            got[m.topic].append(TYPESTORE.deserialize_cdr(m.data, m.msgtype))
    (static,) = got['/tf_static']
    assert {(t.header.frame_id, t.child_frame_id) for t in static.transforms} == {
        ('base_link', 'ardrone_front_optical'), ('base_link', 'ardrone_bottom_optical')}
    (pad,) = got['/aruco_pose/pad_markers']
    assert [m.text for m in pad.markers if m.text] == ['42']
    # Each odometry has its transform; a recorder starved beside two CPU burners lost 3 of 576 more of one than
    # of the other: 1 in 100 of either may go.
    assert abs(len(got['/tf']) - len(got['/landing/odom'])) <= max(2, 0.01 * len(got['/landing/odom']))
    # One tree rooted at odom: the pad and the drone each in it, at the same stamp, the drone landed on the pad.
    pad_tf, drone_tf = got['/tf'][-1].transforms
    assert (pad_tf.header.frame_id, pad_tf.child_frame_id) == ('odom', 'landing_pad')
    assert (drone_tf.header.frame_id, drone_tf.child_frame_id) == ('odom', 'base_link')
    assert pad_tf.header.stamp == drone_tf.header.stamp
    apart = [getattr(drone_tf.transform.translation, k) - getattr(pad_tf.transform.translation, k) for k in 'xyz']
    assert math.hypot(*apart) < 0.2
    assert got['/landing/path'] and len(got['/landing/path'][-1].poses) > 50


def test_replaying_into_the_estimator_and_filter_gives_the_same_detections(recorded, tmp_path, domain_id):
    folder, _ = recorded
    before = _digest(folder / 'bag')
    done = _run([installed('landing_bringup', 'land'), '--replay', str(folder / 'bag'), '--no-plots'], tmp_path,
                domain_id)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    run = json.loads((next(tmp_path.glob('replay-*')) / 'report.json').read_text())
    recorded_run, replayed = run['summary']['recorded'], run['summary']['replayed']
    # Live, aruco_pose shares the 2 cores with the simulator and the driver and skips frames when busy; replayed, it
    # gets more of them. It must lose none of the live detections (within 10 %) and detect no frame twice. (The
    # player starts once the recorder is matched with the nodes: a replay on a busy machine lost its first eight.)
    assert 0.9 * recorded_run['detections'] <= replayed['detections'] <= replayed['frames']
    # A frame analysed live and on replay gives the same pose: the same image, the same IMU up to its stamp; within
    # 2 cm when one of the two had to go on without the IMU at its stamp (beside two CPU burners: 1 frame of 86,
    # 1.6 mm).
    live = {round(row[0], 3): row[1:] for row in run['series']['vision_recorded']}
    both = [max(abs(a - b) for a, b in zip(live[round(row[0], 3)], row[1:]))
            for row in run['series']['vision'] if round(row[0], 3) in live]
    assert len(both) >= 0.5 * len(live)
    assert sum(d < 1e-4 for d in both) >= 0.9 * len(both) and max(both) < 0.02
    assert replayed['vision_error_m']['horizontal']['median'] == pytest.approx(
        recorded_run['vision_error_m']['horizontal']['median'], abs=0.01)
    # The median, not the RMSE: a live replay once initialised its filter on a mirrored first fix at 2.7 m (x and y
    # sign-flipped for 2.3 s, 1.7 m RMSE) that the recorded run and the offline replay of the same bag did not have.
    # Within 2 cm of the live run's: the filter's run-to-run spread through live nodes. Beside a lockstep benchmark a
    # replay erred 2.2 cm against the live run's 0.9 (4-6 cm late in the approach, where the fixes ride on the
    # measured vision delay, 1.5-2 cm live); another, beside two burners, 1.4 against the live run's 2.1.
    median = recorded_run['filter_error_m']['horizontal']['median']
    assert replayed['filter_error_m']['horizontal']['median'] < median + 0.02
    assert _digest(folder / 'bag') == before


def test_a_replay_at_four_times_real_time_gives_no_mirrored_fix_and_never_loses_the_filter(recorded, tmp_path,
                                                                                          domain_id):
    """At 4x aruco_pose skips frames and landing_ekf takes 200 navdata messages a second, out of order when busy.
    Images wait for the IMU to reach their stamp (without the tilt prior a far marker's pose came out mirrored,
    5.7 m off, and the filter started on it: 1.3-2.2 m RMSE) and the filter merges late IMU samples in stamp order.
    What the bound holds is that cliff: no mirrored fix, the filter never lost. It does not hold issue 14's 3 cm:
    with a third to two thirds of the frames analysed, the flow bias the filter takes into the blind stretch (the
    3-4 s between the front camera's last fix and the bottom camera's first) is learnt from fewer fixes, and the
    drift there spreads from run to run on the same bag: 4-35 cm RMSE measured on one (offline 3.3 cm), 6-11 cm
    on another (offline 5.3 cm), idle, on this 2-core machine."""
    folder, _ = recorded
    done = _run([installed('landing_bringup', 'land'), '--replay', str(folder / 'bag'), '--offline', '--no-plots'],
                tmp_path / 'offline')
    assert done.returncode == 0, done.stdout[-3000:]
    offline = _report(next((tmp_path / 'offline').glob('offline-*')))['replayed']
    done = _run([installed('landing_bringup', 'land'), '--replay', str(folder / 'bag'), '--rate', '4', '--no-plots'],
                tmp_path / 'fast', domain_id)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    fast = _report(next((tmp_path / 'fast').glob('replay-*')))['replayed']
    assert fast['detections'] >= 0.1 * offline['detections']
    assert fast['vision_error_m']['horizontal']['max'] < 0.3  # no mirrored fix
    assert fast['filter_error_m']['horizontal_rmse'] < 0.6, (fast['filter_error_m'], offline['filter_error_m'])
    assert fast['filter_error_m']['horizontal']['max'] < 1.5


def test_an_offline_replay_gives_the_same_estimates_every_time_even_beside_a_cpu_hog(recorded, tmp_path):
    """land --replay --offline: the bag through the cores in this process, in its order: every recorded frame is
    analysed (none skipped for lack of time), and the estimates are the same bit for bit on an idle and on a busy
    machine."""
    folder, _ = recorded
    before = _digest(folder / 'bag')
    reports = []
    for k, hogs in enumerate((0, 2)):
        burners = [subprocess.Popen(['python3', '-c', 'while True: pass']) for _ in range(hogs)]
        try:
            done = _run([installed('landing_bringup', 'land'), '--replay', str(folder / 'bag'), '--offline'],
                        tmp_path / str(k))
        finally:
            for burner in burners:
                burner.kill()
                burner.wait()
        assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
        run = next((tmp_path / str(k)).glob('offline-*'))
        reports.append(json.loads((run / 'report.json').read_text()))
    assert (run / 'xyz.png').exists()
    idle, busy = reports
    assert idle['series']['odom'] == busy['series']['odom'] and idle['series']['vision'] == busy['series']['vision']
    summary = idle['summary']
    assert summary['mode'] == 'offline' and summary['replayed']['frames'] == summary['recorded']['frames']
    # Each frame is analysed with the IMU sample the live node waited for (offline.Cores). What may still differ is
    # what a frame's analysis carries over from the frames before it (the tracking window, the last pose's rotation):
    # the live node, short of time, skipped frames that the offline run analyses. So a frame read live may, rarely,
    # not be read offline (none in 7 runs, idle and beside two burners; the run lost 1 of 80): 1 in 20 at most.
    live = {round(fix[0], 4) for fix in idle['series']['vision_recorded']}
    offline = {round(fix[0], 4) for fix in idle['series']['vision']}
    assert len(live - offline) <= 0.05 * len(live) and len(offline) >= 0.95 * len(live)
    assert summary['replayed']['vision_error_m']['horizontal']['median'] < 0.02
    assert summary['replayed']['filter_error_m']['horizontal_rmse'] < _rmse_bound(summary['recorded'])
    assert len(idle['series']['odom']) > 100 and _digest(folder / 'bag') == before


def test_a_bag_written_through_rosbags_from_rclpy_messages_replays(tmp_path, domain_id):
    """What `ros2 bag record` writes on Jazzy: CDR from rmw, here an sqlite3 bag of the filter's inputs."""
    source = BagWriter(tmp_path / 'source', 'sqlite3')
    t0 = 1_800_000_000_000_000_000
    for k in range(200):  # 2 s
        t = t0 + k * 10_000_000
        stamp = divmod(t, 1_000_000_000)
        imu, velocity, sonar, truth = Imu(), TwistStamped(), Range(), Odometry()
        for msg in (imu, velocity, sonar, truth):
            msg.header.stamp.sec, msg.header.stamp.nanosec = stamp
        imu.orientation.w, imu.linear_acceleration.z = 1.0, 9.80665
        sonar.range, sonar.min_range, sonar.max_range = 0.8, 0.2, 6.0
        truth.pose.pose.position.z = 0.8
        source.write('ardrone/imu', 'sensor_msgs/msg/Imu', serialize_message(imu), t)
        if k % 5 == 0:
            source.write('ardrone/velocity', 'geometry_msgs/msg/TwistStamped', serialize_message(velocity), t)
            source.write('ardrone/sonar', 'sensor_msgs/msg/Range', serialize_message(sonar), t)
            source.write('sim/ground_truth', 'nav_msgs/msg/Odometry', serialize_message(truth), t)
    source.close()
    done = _run([installed('landing_bringup', 'land'), '--replay', str(tmp_path / 'source'), '--rate', '2',
                 '--no-plots', '--storage', 'sqlite3'], tmp_path, domain_id)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    folder = next(tmp_path.glob('replay-*'))
    with Bag(folder / 'bag') as bag:
        counts = bag.counts
    # The truth played, every message recorded again; the inputs not (the source bag has them).
    assert counts['/sim/ground_truth'] == 40 and '/ardrone/imu' not in counts


def _rmse_bound(recorded_run):
    """A replayed filter's whole-flight RMSE may be at most twice the live filter's on the same flight, or 10 cm:
    it catches a filter lost or started on a wrong fix (metres), not the spread of the blind stretch before the
    bottom camera has the pad, whose drift grows with the flow bias learnt from the fixes before it, and a replay
    that analyses other frames than the live run did learns it differently. Measured: live 6.04 cm, offline 7.14;
    and a flight recorded beside two CPU burners (the live run analysed 76 of 174 frames): live 4.78 cm, offline
    7.26, where a bound of a quarter over the live figure failed."""
    live = recorded_run['filter_error_m']['horizontal_rmse']
    return max(0.10, 2.0 * live)


def _digest(folder):
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(folder.iterdir())}


def _broken(tmp_path, how):
    path = tmp_path / 'bag'
    writer = BagWriter(path)
    imu = Imu()
    for k in range(500):
        writer.write('ardrone/imu', 'sensor_msgs/msg/Imu', serialize_message(imu), 1_000_000 * k + 1)
    writer.close()
    if how == 'missing metadata.yaml':
        (path / 'metadata.yaml').unlink()
    elif how == 'corrupt metadata.yaml':
        (path / 'metadata.yaml').write_text('rosbag2_bagfile_information:\n  version: [9\n')
    elif how == 'truncated mcap':
        data = (path / 'bag_0.mcap').read_bytes()
        (path / 'bag_0.mcap').write_bytes(data[:len(data) * 2 // 3])
    elif how == 'unknown type':
        shutil.rmtree(path)
        with Writer(path, version=9) as raw:
            raw.add_connection('ardrone/imu', 'sensor_msgs/msg/Imu', typestore=TYPESTORE)
            raw.add_connection('secret', 'my_pkg/msg/Secret', msgdef='int32 a', rihs01='RIHS01_' + '0' * 64)
    return path


@pytest.mark.parametrize('how, said', [
    ('missing metadata.yaml', 'missing metadata.yaml'),
    ('corrupt metadata.yaml', 'Could not load YAML'),
    ('truncated mcap', 'cannot open'),
    ('unknown type', 'my_pkg/msg/Secret, which ROS 2 Jazzy does not know'),
])
def test_broken_bags_are_refused_with_their_fault_and_left_untouched(tmp_path, domain_id, how, said):
    path = _broken(tmp_path, how)
    before = _digest(path)
    for command in ([installed('landing_bringup', 'evaluate'), str(path)],
                    [installed('landing_bringup', 'land'), '--replay', str(path)],
                    [installed('landing_bringup', 'land'), '--replay', str(path), '--offline']):
        done = _run(command, tmp_path / 'runs', domain_id if 'land' == command[0].rsplit('/', 1)[1] else None,
                    timeout=60)
        assert done.returncode == 2, done.stdout + done.stderr
        assert said in done.stdout + done.stderr and str(path) in done.stdout + done.stderr
    assert _digest(path) == before


def test_an_orchestrator_killed_mid_run_leaves_no_node_running_and_a_readable_bag(tmp_path, domain_id):
    land = subprocess.Popen([installed('landing_bringup', 'land'), '--record', '--timeout', '60', '--runs-dir',
                             str(tmp_path), '--domain-id', str(domain_id), '--no-plots'], stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, cwd=WORKSPACE)
    children = []
    try:
        for line in land.stdout:
            if ' approach ' in line:
                break
        children = _children(land.pid)
        land.kill()  # no chance to stop anything itself
        land.wait(timeout=10)
        end = time.monotonic() + 20
        while time.monotonic() < end and any(_alive(pid) for pid, _ in children):
            time.sleep(0.2)
        alive = [cmd for pid, cmd in children if _alive(pid)]
    finally:
        for pid, _ in children:
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
    assert len(children) == 6 and not alive, alive
    with Bag(next(tmp_path.glob('land-*')) / 'bag') as bag:
        assert bag.counts['/ardrone/imu'] > 25 and bag.counts['/aruco_pose/pose'] > 0  # IMU at 50 Hz
