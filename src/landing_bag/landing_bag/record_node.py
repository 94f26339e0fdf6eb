"""Records the graph's topics into a rosbag2 bag (mcap by default, sqlite3 on request) as they arrive: serialised
bytes straight from DDS (raw subscriptions), stamped with this node's clock (sim time under use_sim_time), topics
picked up as they appear. The bag is closed, and so readable, on Ctrl-C, SIGTERM, SIGHUP or an error (the
orchestrator's children get SIGINT when it dies). Only a SIGKILL of the recorder itself leaves the bag without its
metadata.yaml.

  ros2 run landing_bag record runs/my_flight [--storage sqlite3] [--topics a b ...] [--exclude REGEX ...]
                                            [--await-publishers a b ...]

With --await-publishers it prints `record: ready` once each of those topics has a publisher matched to its
subscription: the moment a player may start without the first messages going unrecorded.
"""
from __future__ import annotations

import argparse
import re
import signal
import sys
import time

import rclpy
from rclpy.clock import Clock, ClockType
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import QoSDurabilityPolicy, QoSProfile, QoSReliabilityPolicy
from rclpy.signals import SignalHandlerOptions

from .bagfile import STORAGES, BagError, BagWriter, offered_qos, qualified
from .messages import message_class



class Recorder(Node):
    """Subscribes to each topic that qualifies as it appears and writes what comes into the bag."""
    def __init__(self, writer: BagWriter, topics: list[str] | None, exclude: list[str],
                 awaited: list[str] | None = None):
        super().__init__('bag_recorder')
        self.writer = writer
        self.wanted = None if topics is None else {qualified(t) for t in topics}
        self.exclude = [re.compile(e) for e in exclude]
        self.awaited = [qualified(t) for t in awaited or []]
        self.subscriptions_by_topic: dict = {}
        # Wall time: under use_sim_time a node timer waits for /clock, and the player waits for this recorder.
        self.discovery = self.create_timer(0.2, self.discover, clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.discover()

    def discover(self) -> None:
        """Subscribe to every new topic that qualifies, with the publishers' reliability, and transient local when
        every publisher latches (/tf_static: sent before the recorder came), as ros2 bag does."""
        for topic, types in self.get_topic_names_and_types():
            if topic in self.subscriptions_by_topic or not self._qualifies(topic):
                continue
            msgtype = types[0]
            try:
                cls = message_class(msgtype)
            except ValueError as exc:
                self.subscriptions_by_topic[topic] = None
                self.get_logger().warning(f'not recording {topic}: {exc}')
                continue
            publishers = self.get_publishers_info_by_topic(topic)
            if not publishers:
                continue
            best_effort = any(p.qos_profile.reliability == QoSReliabilityPolicy.BEST_EFFORT for p in publishers)
            latched = all(p.qos_profile.durability == QoSDurabilityPolicy.TRANSIENT_LOCAL for p in publishers)
            qos = QoSProfile(depth=200,
                             durability=QoSDurabilityPolicy.TRANSIENT_LOCAL if latched else
                             QoSDurabilityPolicy.VOLATILE,
                             reliability=QoSReliabilityPolicy.BEST_EFFORT if best_effort else
                             QoSReliabilityPolicy.RELIABLE)
            self.writer.add_topic(topic, msgtype, offered_qos(p.qos_profile for p in publishers))
            self.subscriptions_by_topic[topic] = self.create_subscription(
                cls, topic, lambda data, t=topic, m=msgtype: self.record(t, m, data), qos,
                raw=True)
            self.get_logger().info(f'recording {topic} ({msgtype})')
        self._announce_ready()

    def _announce_ready(self) -> None:
        """Say once that every awaited topic's publisher is matched: DDS delivers to this recorder from then on."""
        if not self.awaited:
            return
        subscriptions = [self.subscriptions_by_topic.get(t) for t in self.awaited]
        if all(s is not None and s.get_publisher_count() > 0 for s in subscriptions):
            print(f'record: ready ({" ".join(self.awaited)})', flush=True)
            self.awaited = []

    def _qualifies(self, topic: str) -> bool:
        if any(e.search(topic) for e in self.exclude):
            return False
        return self.wanted is None or topic in self.wanted

    def record(self, topic: str, msgtype: str, data: bytes) -> None:
        """Write one serialized message, stamped with its arrival."""
        if not self.writer.write(topic, msgtype, data, self.get_clock().now().nanoseconds):
            self.get_logger().warning(f'not recording {topic}: {self.writer.refused[topic]}', once=True)


def parse_args(argv):
    """The recorder's command line."""
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('output', help='the bag folder to create (must not exist)')
    parser.add_argument('--storage', choices=sorted(STORAGES), default='mcap')
    parser.add_argument('--topics', nargs='+', default=None, help='only these topics (default: all)')
    parser.add_argument('--exclude', nargs='+', default=[], help='regular expressions of topics to leave out')
    parser.add_argument('--await-publishers', nargs='+', default=[], metavar='TOPIC',
                        help="print 'record: ready' once each of these topics has a matched publisher")
    return parser.parse_args(argv)


STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)


def _interrupt(*_) -> None:
    """The first stop signal ends the recording; the ones after it are ignored from here on, so none can cut the
    metadata short (with an orchestrator killed outright, a second one came while the first was being handled)."""
    for sig in STOP_SIGNALS:
        signal.signal(sig, signal.SIG_IGN)
    raise KeyboardInterrupt


def _drain(executor: SingleThreadedExecutor, node: Recorder, quiet: float = 0.1, limit: float = 3.0) -> None:
    """Write what DDS still holds for the recorder when it is stopped: the graph's last messages (the landing's
    final phase), which a busy machine hands over late. Until nothing comes for `quiet` s, at most `limit` s."""
    node.destroy_timer(node.discovery)
    end = time.monotonic() + limit
    while time.monotonic() < end:
        before = sum(node.writer.counts.values())
        try:
            executor.spin_once(timeout_sec=quiet)
        except (KeyboardInterrupt, ExternalShutdownException):
            return
        if sum(node.writer.counts.values()) == before:
            return


def main(argv=None) -> int:
    """The record command: records until stopped, then closes the bag; exit code 2 when it cannot create it."""
    argv = sys.argv if argv is None else argv
    args = parse_args(rclpy.utilities.remove_ros_args(argv)[1:])
    try:
        writer = BagWriter(args.output, args.storage)
    except BagError as exc:
        print(f'record: {exc}', file=sys.stderr)
        return 2
    # Our own signal handling: rclpy's would shut the context down before the last messages are taken.
    rclpy.init(args=argv, signal_handler_options=SignalHandlerOptions.NO)
    for sig in STOP_SIGNALS:
        signal.signal(sig, _interrupt)
    node = Recorder(writer, args.topics, args.exclude, args.await_publishers)
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    try:
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        for sig in STOP_SIGNALS:
            signal.signal(sig, signal.SIG_IGN)  # stopped by other means than a signal: none may cut it short now
        _drain(executor, node)
        writer.close()
        counts = ', '.join(f'{t} {n}' for t, n in sorted(writer.counts.items()))
        print(f'record: closed {args.output}: {sum(writer.counts.values())} messages ({counts})', flush=True)
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
