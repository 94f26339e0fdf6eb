"""The driver node (its own process, real DDS) against the emulated drone (real UDP and TCP on 127.0.0.1)."""
import math
import os
import signal
import subprocess
import threading
import time

import numpy as np
import pytest
import rclpy
from ardrone_sim.emulator import DroneEmulator, EmulatorConfig
from geometry_msgs.msg import Twist, TwistStamped
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import qos_profile_sensor_data
from rclpy.time import Time
from sensor_msgs.msg import BatteryState, Image, Imu, Range
from std_msgs.msg import Empty, String
from std_srvs.srv import SetBool, Trigger

from conftest import installed
from landing_bringup.processes import free_ports
from landing_common.testing import wait_until


def _frames(channel, state, markers=True):
    """A picture whose brightness tells the channel: 60 for the front camera, 200 for the bottom one."""
    image = np.full((360, 640, 3), 60 if channel == 0 else 200, np.uint8)
    image[:, :int(state.position[2] * 100) % 640] = 0
    return image


class Graph:
    """The emulator in this process, the driver as a child process, and a peer node recording its topics."""

    def __init__(self, domain_id, tmp_path):
        at, nav, video, local = free_ports(4)
        self.config = EmulatorConfig(at_port=at, navdata_port=nav, video_port=video, video_fps=15.0)
        self.emulator = DroneEmulator(self.config, _frames).start()
        env = {**os.environ, 'ROS_DOMAIN_ID': str(domain_id)}
        self.log_path = tmp_path / 'driver.log'
        self.log = open(self.log_path, 'wb')
        self.driver = subprocess.Popen(
            [installed('ardrone_driver', 'ardrone_driver'), '--ros-args', '-p', 'drone_ip:=127.0.0.1',
             '-p', f'at_port:={at}', '-p', f'navdata_port:={nav}', '-p', f'video_port:={video}',
             '-p', f'navdata_local_port:={local}'], env=env, stdout=self.log, stderr=subprocess.STDOUT,
            start_new_session=True)
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain_id)
        self.node = rclpy.create_node('peer', context=self.context)
        self.seen = {name: [] for name in ('imu', 'velocity', 'sonar', 'battery', 'state', 'image')}
        for topic, kind, key in (('ardrone/imu', Imu, 'imu'), ('ardrone/velocity', TwistStamped, 'velocity'),
                                 ('ardrone/sonar', Range, 'sonar'), ('ardrone/image_raw', Image, 'image')):
            self.node.create_subscription(kind, topic, self.seen[key].append, qos_profile_sensor_data)
        self.node.create_subscription(BatteryState, 'ardrone/battery', self.seen['battery'].append, 10)
        self.node.create_subscription(String, 'ardrone/state', lambda m: self.seen['state'].append(m.data), 10)
        self.cmd = self.node.create_publisher(Twist, 'cmd_vel', 10)
        self.takeoff = self.node.create_publisher(Empty, 'ardrone/takeoff', 10)
        self.land = self.node.create_publisher(Empty, 'ardrone/land', 10)
        self.camera = self.node.create_client(SetBool, 'ardrone/camera')
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.thread = threading.Thread(target=self.executor.spin, daemon=True)
        self.thread.start()

    def state(self):
        return self.seen['state'][-1] if self.seen['state'] else None

    def wait(self, predicate, timeout=15.0):
        return wait_until(predicate, timeout)

    def publish(self, publisher, msg, until, timeout=10.0):
        """Publish msg every 0.1 s until the predicate holds (a reliable way across discovery)."""
        return wait_until(until, timeout, 0.1, lambda: publisher.publish(msg))

    def close(self):
        if self.driver.poll() is None:
            os.killpg(self.driver.pid, signal.SIGINT)
            try:
                self.driver.wait(timeout=10)
            except subprocess.TimeoutExpired:
                os.killpg(self.driver.pid, signal.SIGKILL)
                self.driver.wait()
        self.log.close()
        self.executor.shutdown()
        self.thread.join(timeout=5)
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)
        self.emulator.stop()


@pytest.fixture
def graph(domain_id, tmp_path):
    g = Graph(domain_id, tmp_path)
    yield g
    g.close()
    assert g.driver.returncode == 0, (tmp_path / 'driver.log').read_text()


def test_navdata_becomes_imu_velocity_sonar_battery_with_rep103_signs(graph):
    assert graph.wait(lambda: graph.state() == 'landed' and graph.seen['sonar'] and graph.seen['battery'])
    assert graph.emulator.settings['general:navdata_demo'] == 'FALSE'  # full navdata, configured via the handshake
    imu = graph.seen['imu'][-1]
    assert imu.linear_acceleration.z == pytest.approx(9.80665, abs=0.05) and imu.header.frame_id == 'base_link'
    assert abs(imu.orientation.w) == pytest.approx(1.0, abs=1e-3)
    assert graph.seen['battery'][-1].percentage == pytest.approx(0.9)
    assert graph.seen['battery'][-1].header.frame_id == 'base_link'
    count = len(graph.seen['imu'])
    assert graph.wait(lambda: len(graph.seen['imu']) > count + 30)
    stamps = np.array([Time.from_msg(m.header.stamp).nanoseconds * 1e-9 for m in graph.seen['imu'][count:]])
    assert np.diff(stamps).min() > 0.015  # at navdata_rate (50 Hz), not each of the 200 packets a second
    graph.log.flush()
    assert 'not published' not in (graph.log_path).read_text()  # the packets between are counted, not failed


def test_takeoff_cmd_vel_signs_timeout_to_hover_and_land(graph):
    assert graph.wait(lambda: graph.state() == 'landed')
    assert graph.publish(graph.takeoff, Empty(), lambda: graph.emulator.model.state.position[2] > 0.5)
    assert graph.wait(lambda: graph.state() in ('hovering', 'flying'))
    forward_left_up_turn = Twist()
    forward_left_up_turn.linear.x, forward_left_up_turn.linear.y = 0.5, 0.25
    forward_left_up_turn.linear.z, forward_left_up_turn.angular.z = 0.2, 0.4
    assert graph.publish(graph.cmd, forward_left_up_turn, lambda: graph.emulator.pcmd is not None)
    flag, roll, pitch, gaz, yaw = graph.emulator.pcmd
    assert (flag, roll, pitch, gaz, yaw) == pytest.approx((1, -0.25, -0.5, 0.2, -0.4), abs=1e-6)
    # psi grows turning right: angular.z > 0 turns left
    assert graph.wait(lambda: graph.emulator.model.state.yaw_rate < -0.1, 5.0)
    body = graph.emulator.model.body_velocity
    assert graph.wait(lambda: body()[0] > 0.1 and body()[1] < -0.02, 5.0)  # forward, and left (drone's vy: right)
    assert graph.wait(lambda: graph.emulator.pcmd is None, timeout=2.0)  # silence: hover (PCMD flag 0) in 0.5 s
    assert graph.wait(lambda: graph.seen['velocity'] and graph.seen['velocity'][-1].twist.linear.x > 0.05)
    assert graph.publish(graph.land, Empty(), lambda: graph.emulator.model.state.mode == 'landing')
    assert graph.wait(lambda: graph.state() == 'landed', timeout=20.0)


def test_nan_cmd_vel_is_ignored_and_flat_trim_on_the_ground(graph):
    assert graph.wait(lambda: graph.state() == 'landed')
    bad = Twist()
    bad.linear.x = math.nan
    for _ in range(5):
        graph.cmd.publish(bad)
        time.sleep(0.1)
    assert graph.emulator.pcmd is None and graph.driver.poll() is None
    trim = graph.node.create_client(Trigger, 'ardrone/flat_trim')
    assert trim.wait_for_service(timeout_sec=10.0)
    future = trim.call_async(Trigger.Request())
    assert graph.wait(future.done) and future.result().success
    assert graph.wait(lambda: graph.emulator.stats['at_FTRIM'] == 1)


def test_video_frames_and_the_camera_switch(graph):
    assert graph.wait(lambda: len(graph.seen['image']) >= 5)
    first = graph.seen['image'][-1]
    assert (first.width, first.height, first.encoding) == (640, 360, 'rgb8')
    assert first.header.frame_id == 'ardrone_front_optical' and np.frombuffer(first.data, np.uint8)[-3] < 100
    count, start = len(graph.seen['image']), time.monotonic()
    time.sleep(2.0)
    rate = (len(graph.seen['image']) - count) / (time.monotonic() - start)
    assert 10.0 < rate < 20.0  # the emulator streams at 15 fps
    assert graph.camera.wait_for_service(timeout_sec=10.0)
    future = graph.camera.call_async(SetBool.Request(data=True))
    assert graph.wait(future.done) and future.result().success
    assert graph.wait(lambda: graph.emulator.settings['video:video_channel'] == '1')
    assert graph.wait(lambda: graph.seen['image'][-1].header.frame_id == 'ardrone_bottom_optical' and
                      np.frombuffer(graph.seen['image'][-1].data, np.uint8)[-3] > 150)
    again = graph.camera.call_async(SetBool.Request(data=True))  # the camera it already has: nothing to wait for
    assert graph.wait(again.done) and again.result().success
    time.sleep(1.5)
    images = graph.seen['image'][count:]
    assert all((np.frombuffer(m.data, np.uint8)[-3] > 150) == (m.header.frame_id == 'ardrone_bottom_optical')
               for m in images)  # no frame mislabelled
    stamps = [Time.from_msg(m.header.stamp).nanoseconds * 1e-9 for m in images]
    assert max(np.diff(stamps)) < 0.3  # the decoder runs on across the switch: no wait for the next IDR
    assert any('CONFIG_IDS' in c for c in graph.emulator.received)


def test_emulator_restart_is_reported_and_recovered(graph, tmp_path):
    assert graph.wait(lambda: graph.state() == 'landed')
    graph.emulator.stop()
    assert graph.wait(lambda: graph.state() == 'disconnected', timeout=5.0)
    graph.emulator = DroneEmulator(graph.config, _frames).start()
    assert graph.wait(lambda: graph.state() == 'landed', timeout=10.0)
    images = len(graph.seen['image'])
    assert graph.wait(lambda: len(graph.seen['image']) > images + 5, timeout=10.0)  # video reconnected too
    log = (tmp_path / 'driver.log').read_text()
    # The restarted drone is unconfigured (bootstrap) until the driver has configured it again.
    assert 'landed -> disconnected' in log and 'disconnected -> bootstrap' in log and 'bootstrap -> landed' in log
