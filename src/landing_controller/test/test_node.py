"""The node over real DDS: odometry and drone state in, cmd_vel, camera requests and phases out."""
import math
import time

import numpy as np
import pytest
import rclpy
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from std_msgs.msg import String
from std_srvs.srv import SetBool, Trigger

from landing_common.testing import peer_node, process_domain_id, set_parameter, spun_nodes, wait_until
from landing_controller.node import LandingControllerNode


@pytest.fixture
def graph():
    def controller(context):
        return LandingControllerNode(context=context, parameter_overrides=[Parameter('switch_distance', value=0.9)])
    with spun_nodes(process_domain_id(5), controller, peer_node) as nodes:
        yield nodes


def _odom(node, position, yaw=0.0, sigma=0.01):
    msg = Odometry()
    msg.header.stamp = node.get_clock().now().to_msg()
    msg.header.frame_id, msg.child_frame_id = 'landing_pad', 'base_link'
    msg.pose.pose.position.x, msg.pose.pose.position.y, msg.pose.pose.position.z = position
    msg.pose.pose.orientation.z, msg.pose.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
    cov = np.eye(6) * sigma ** 2
    msg.pose.covariance = [float(v) for v in cov.reshape(-1)]
    return msg


def test_approach_signs_limits_camera_switch_and_stale_hover(graph):
    node, peer = graph
    cmds, phases, camera_calls = [], [], []
    peer.create_subscription(Twist, 'cmd_vel', cmds.append, 50)
    peer.create_subscription(String, 'landing/phase', lambda m: phases.append(m.data), 50)
    peer.create_service(SetBool, 'ardrone/camera',
                        lambda req, res: (camera_calls.append(req.data), setattr(res, 'success', True), res)[-1])
    odom = peer.create_publisher(Odometry, 'landing/odom', 10)
    state = peer.create_publisher(String, 'ardrone/state', 10)
    start = peer.create_client(Trigger, 'landing/start')
    assert start.wait_for_service(timeout_sec=5)

    def feed(position, yaw, until, timeout=5.0):
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            odom.publish(_odom(node, position, yaw))
            state.publish(String(data='flying'))
            if until():
                return True
            time.sleep(0.04)
        return False

    feed((-2.0, 0.0, 0.75), 0.0, lambda: node.drone_state == 'flying' and node.estimate is not None)
    future = start.call_async(Trigger.Request())
    assert wait_until(future.done) and future.result().success
    assert feed((-2.0, 0.0, 0.75), 0.0, lambda: 'approach' in phases)
    cmds.clear()
    feed((-2.0, 0.0, 0.75), 0.0, lambda: len(cmds) > 10)
    last = cmds[-1]
    assert last.linear.x > 0.2 and abs(last.linear.y) < 0.05       # the pad is ahead: forward, not sideways
    assert all(abs(c.linear.x) <= 1.0 and abs(c.linear.y) <= 1.0 and abs(c.angular.z) <= 1.0 for c in cmds)
    feed((0.0, -2.0, 0.75), math.pi / 2, lambda: len(cmds) > 25)     # 2 m from the pad, facing it along +y
    assert cmds[-1].linear.x > 0.2 and abs(cmds[-1].linear.y) < 0.1  # facing it, the pad is ahead again
    feed((-0.5, 0.0, 0.75), 0.0, lambda: 'align' in phases)          # close: the bottom camera takes over
    assert wait_until(lambda: camera_calls and camera_calls[-1] is True)
    count = len(cmds)
    assert wait_until(lambda: len(cmds) > count + 15)                     # no odometry any more: stale
    assert all(c.linear.x == c.linear.y == c.linear.z == c.angular.z == 0.0 for c in cmds[-5:])


def test_abort_and_bad_parameters(graph):
    node, peer = graph
    abort = peer.create_client(Trigger, 'landing/abort')
    assert abort.wait_for_service(timeout_sec=5)
    future = abort.call_async(Trigger.Request())
    assert wait_until(future.done) and future.result().success
    with pytest.raises(rclpy.exceptions.InvalidParameterValueException, match='acceptance_radius'):
        LandingControllerNode(context=node.context, parameter_overrides=[Parameter('acceptance_radius', value=5.0)])
    with pytest.raises(rclpy.exceptions.ParameterException, match='failsafe'):
        LandingControllerNode(context=node.context, parameter_overrides=[Parameter('failsafe', value='pray')])


def test_gains_change_in_flight_and_what_cannot_change_is_refused_with_a_reason(graph):
    node, peer = graph
    client = AsyncParameterClient(peer, 'landing_controller')
    assert client.wait_for_services(timeout_sec=5)
    node.controller.pid[0].integral = 0.05
    assert set_parameter(client, 'ki', 4.0) == (True, '')
    assert set_parameter(client, 'kp', 3.0) == (True, '')
    assert node.controller.c.kp == 3.0 and node.controller.pid[0].g.kp == 3.0 and node.controller.pid[1].g.ki == 4.0
    assert node.controller.pid[0].integral == pytest.approx(0.1)  # the integral's push kept: 8 x 0.05 = 4 x 0.1
    assert set_parameter(client, 'failsafe', 'hover') == (True, '') and node.controller.c.failsafe == 'hover'
    refused = {'rate': (50.0, 'read-only'), 'euler_angle_max': (0.3, 'read-only'),
               'failsafe': ('circle', 'is not one of land, hover'),
               'retreat_radius': (0.05, 'must exceed acceptance_radius'), 'kp': (50.0, '')}
    for name, (value, reason) in refused.items():
        ok, said = set_parameter(client, name, value)
        assert not ok and reason in said, (name, said)
    assert node.controller.c.kp == 3.0 and node.controller.c.retreat_radius == 0.25
    assert node.get_parameter('failsafe').value == 'hover'
