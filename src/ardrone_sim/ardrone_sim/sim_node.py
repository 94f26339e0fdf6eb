"""ROS 2 node of the simulated AR.Drone: the emulated drone on its sockets (the driver talks to it as to a real one),
its cameras rendering the pad, and the ground truth on sim/ground_truth (for scoring only). With publish_clock it
owns the run's time: /clock, advancing at real_time_factor, which every other node follows (use_sim_time)."""
from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from ament_index_python.packages import get_package_share_directory
from builtin_interfaces.msg import Time
from nav_msgs.msg import Odometry
from rclpy.exceptions import ParameterException
from rclpy.node import Node
from rosgraph_msgs.msg import Clock

from landing_common.node_parameters import NodeParameters
from landing_common.node_process import run_node
from landing_common.parameters import build, specs_of

from .build import SimNodeConfig, carrier_message, emulator_from_scenario, pad_message, truth_message
from .scenario import ScenarioError

CLOCK_PERIOD = 0.01  # s of wall time between /clock messages (the nodes' time resolution at real time)


class SimNode(Node):
    """The emulated drone as a node: its sockets for the driver, its truth on sim/ground_truth."""
    def __init__(self, **kwargs):
        super().__init__('ardrone_sim', **kwargs)
        share = Path(get_package_share_directory('ardrone_sim'))
        specs = specs_of(SimNodeConfig, scenario=str(share / 'sim' / 'indoor.yaml'))
        c = build(SimNodeConfig, NodeParameters(self, specs, check=lambda values: build(SimNodeConfig, values)).values)
        path, host, ports, rate = c.scenario, c.host, (c.at_port, c.navdata_port, c.video_port), c.real_time_factor
        self._publishes_clock = c.publish_clock
        try:
            self.emulator = emulator_from_scenario(path, host, tuple(ports), rate)
        except ScenarioError as exc:
            raise ValueError(f'parameter scenario: {exc}') from exc
        self._epoch_ns, self._sim_origin = time.time_ns(), self.emulator.clock()
        self.truth = self.create_publisher(Odometry, 'sim/ground_truth', 10)
        moving = self.emulator.config.pad_motion.moving
        self.pad = self.create_publisher(Odometry, 'sim/pad', 10) if moving else None
        # The robot under a moving pad says how it drives (carrier/odom, a pad YAML's carrier.odom_topic), every
        # other truth (25 Hz).
        self.carrier = self.create_publisher(Odometry, 'carrier/odom', 10) if moving else None
        self._carrier_rng, self._truths = np.random.default_rng([self.emulator.config.seed, 7]), 0
        self.emulator.on_truth = self.publish_truth  # from the physics thread, at 50 Hz of the drone's clock
        if self._publishes_clock:
            self.clock_pub = self.create_publisher(Clock, '/clock', 10)
            self.create_timer(CLOCK_PERIOD, lambda: self.clock_pub.publish(Clock(clock=self.sim_time())))
        self._frame_errors = self._truth_errors = 0
        self.create_timer(1.0, self.report_frame_errors)
        self.emulator.start()
        clock = f', /clock at {rate:g}x real time' if self._publishes_clock else ''
        self.get_logger().info(f'simulated AR.Drone from {path} on {host}: AT {self.emulator.ports[0]}, navdata '
                               f'{self.emulator.ports[1]}, video {self.emulator.ports[2]}{clock}')

    def sim_time(self) -> Time:
        """The simulated time: the wall time the node started at, plus the simulated seconds since."""
        ns = self._epoch_ns + int((self.emulator.clock() - self._sim_origin) * 1e9)
        return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)

    def publish_truth(self) -> None:
        """sim/ground_truth: the drone's true pose and velocity in landing_pad; sim/pad, where a moving pad is, and
        carrier/odom, what its robot's odometry says."""
        stamp = self.sim_time() if self._publishes_clock else self.get_clock().now().to_msg()
        self.truth.publish(truth_message(self.emulator, stamp))
        if self.pad is not None:
            self.pad.publish(pad_message(self.emulator, stamp))
        self._truths += 1
        if self.carrier is not None and self._truths % 2 == 0:
            self.carrier.publish(carrier_message(self.emulator, stamp, self._carrier_rng))

    def report_frame_errors(self) -> None:
        """A warning when the renderer failed on a frame, or the truth on a message, since the last look (the stream
        goes on without it)."""
        errors = self.emulator.stats['video_frame_errors']
        if errors > self._frame_errors:
            self.get_logger().warning(f'{errors} frames not rendered so far, the last: '
                                      f'{self.emulator.last_frame_error}')
            self._frame_errors = errors
        truth_errors = self.emulator.stats['truth_errors']
        if truth_errors > self._truth_errors:
            self.get_logger().warning(f'{truth_errors} truth messages not published so far, the last: '
                                      f'{self.emulator.last_truth_error}')
            self._truth_errors = truth_errors

    def destroy_node(self):
        """Stop the emulated drone and log what it sent."""
        self.emulator.on_truth = None
        self.emulator.stop()
        stats = self.emulator.stats
        self.get_logger().info(f'stopped: {stats["navdata_sent"]} navdata packets sent, {stats["navdata_dropped"]} '
                               f'dropped by the scenario, {stats["video_frames_sent"]} video frames sent, '
                               f'{stats["video_frames_lost"]} lost, {stats["video_frame_errors"]} not rendered')
        return super().destroy_node()


def main(args=None, stop=None) -> int:
    """Run the node until Ctrl-C or SIGTERM (stop, when the entry point took them before the imports)."""
    return run_node('ardrone_sim', SimNode, (ValueError, OSError, ParameterException), args, stop)
