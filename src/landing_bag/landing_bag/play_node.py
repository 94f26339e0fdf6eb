"""Plays a rosbag2 bag into the graph with its timing: serialised messages published as recorded, a rate factor,
a start offset, a topic selection, and /clock (rosgraph_msgs/Clock) at the bag's time so that nodes run with
use_sim_time:=true. Exits 0 when the bag is played, 2 when it cannot be read.

  ros2 run landing_bag play BAG [--rate 2] [--start 5] [--topics ardrone/image_raw ardrone/imu ...]
"""
from __future__ import annotations

import argparse
import signal
import sys
import time

import rclpy
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.qos import QoSDurabilityPolicy, QoSProfile, QoSReliabilityPolicy
from rosgraph_msgs.msg import Clock

from .bagfile import Bag, BagError
from .pacing import Pacing
from .messages import message_class

CLOCK_PERIOD = 0.01  # s of wall time between /clock messages while waiting for the next message


def _played_qos(recorded: list) -> QoSProfile:
    """Reliable, which best-effort readers match too, and latched when every recorded publisher was (/tf_static:
    a reader that joins late still gets it), as ros2 bag play adapts the recorded QoS."""
    latched = bool(recorded) and all(q.durability.name == 'TRANSIENT_LOCAL' for q in recorded)
    return QoSProfile(depth=100, reliability=QoSReliabilityPolicy.RELIABLE,
                      durability=QoSDurabilityPolicy.TRANSIENT_LOCAL if latched else QoSDurabilityPolicy.VOLATILE)


class Player(Node):
    """Publishes a bag's messages with their recorded QoS, and /clock."""
    def __init__(self, bag: Bag, publish_clock: bool):
        super().__init__('bag_player')
        self.pubs = {t: self.create_publisher(message_class(m), t, _played_qos(bag.qos.get(t, [])))
                     for t, m in bag.topics.items()}
        self.clock = self.create_publisher(Clock, '/clock', 10) if publish_clock else None
        self.published = 0

    def tick(self, bag_time: int) -> None:
        """Publish /clock at bag_time (ns), when playing on the bag's clock."""
        if self.clock is not None:
            msg = Clock()
            msg.clock.sec, msg.clock.nanosec = divmod(bag_time, 1_000_000_000)
            self.clock.publish(msg)

    def wait_for_readers(self, timeout: float, reader: str | None = None) -> list[str]:
        """Wait until every played topic has a reader (one of node reader, if given), at most timeout s; the topics
        that still have none."""
        end = time.monotonic() + timeout
        while True:
            lonely = [t for t, p in self.pubs.items() if not self._read(t, p, reader)]
            if not lonely or time.monotonic() >= end:
                return lonely
            time.sleep(0.05)

    def _read(self, topic: str, publisher, reader: str | None) -> bool:
        if reader is None:
            return publisher.get_subscription_count() > 0
        # Discovered is not yet matched: a reliable message goes only to the readers matched when it is sent.
        readers = self.get_subscriptions_info_by_topic(topic)
        return any(info.node_name == reader for info in readers) and \
            publisher.get_subscription_count() >= len(readers)

    def wait_for_acks(self, timeout: float) -> bool:
        """Until every reliable reader has acknowledged what was published (at most timeout s): a writer destroyed
        sooner takes its unacknowledged messages with it."""
        end = time.monotonic() + timeout
        return all(p.wait_for_all_acked(Duration(seconds=max(0.0, end - time.monotonic())))
                   for p in self.pubs.values())


def play(node: Player, bag: Bag, start: float, rate: float, stopping: list) -> int:
    """Publish the bag's messages from start s at rate; the number published."""
    pacing = None
    began = time.monotonic()
    for message in bag.messages(start):
        if pacing is None:
            pacing = Pacing(message.timestamp, rate)
        while not stopping:
            wait = pacing.due(message.timestamp) - (time.monotonic() - began)
            if wait <= 0:
                break
            node.tick(pacing.bag_time(time.monotonic() - began))
            time.sleep(min(wait, CLOCK_PERIOD))
        if stopping:
            break
        node.tick(message.timestamp)
        node.pubs[message.topic].publish(message.data)
        node.published += 1
    return node.published


def parse_args(argv):
    """The player's command line."""
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('bag')
    parser.add_argument('--rate', type=float, default=1.0, help='speed factor (default 1: real time)')
    parser.add_argument('--start', type=float, default=0.0, help='seconds into the bag to start from')
    parser.add_argument('--topics', nargs='+', default=None, help='only these topics (default: all)')
    parser.add_argument('--no-clock', action='store_true', help='do not publish /clock')
    parser.add_argument('--wait', type=float, default=0.0,
                        help='wait up to this many seconds for every topic to have a reader before playing')
    parser.add_argument('--wait-for-reader', default=None, metavar='NODE',
                        help='with --wait: the reader must be this node (a recorder that must miss nothing)')
    return parser.parse_args(argv)


def main(argv=None) -> int:
    """The play command; exit code 0 played, 2 the bag or the arguments are unusable."""
    argv = sys.argv if argv is None else argv
    args = parse_args(rclpy.utilities.remove_ros_args(argv)[1:])
    if not args.rate > 0 or args.start < 0:
        print('play: --rate must be > 0 and --start >= 0', file=sys.stderr)
        return 2
    try:
        bag = Bag(args.bag, args.topics)
    except BagError as exc:
        print(f'play: {exc}', file=sys.stderr)
        return 2
    rclpy.init(args=argv)
    stopping: list = []
    signal.signal(signal.SIGINT, lambda *_: stopping.append(True))
    signal.signal(signal.SIGTERM, lambda *_: stopping.append(True))
    try:
        node = Player(bag, not args.no_clock)
    except ValueError as exc:
        print(f'play: {exc}', file=sys.stderr)
        bag.close()
        rclpy.try_shutdown()
        return 2
    code = 0
    try:
        lonely = node.wait_for_readers(args.wait, args.wait_for_reader) if args.wait > 0 else []
        if lonely:
            print(f'play: no reader{" " + args.wait_for_reader if args.wait_for_reader else ""} yet for '
                  f'{", ".join(lonely)}; playing anyway', flush=True)
        began = time.monotonic()
        count = play(node, bag, args.start, args.rate, stopping)
        elapsed = time.monotonic() - began
        if not stopping and not node.wait_for_acks(10.0):
            print('play: some readers did not acknowledge every message within 10 s', flush=True)
        print(f'play: {count} messages of {args.bag} in {elapsed:.1f} s'
              + (' (interrupted)' if stopping else ''), flush=True)
    except BagError as exc:
        print(f'play: {exc}', file=sys.stderr)
        code = 2
    finally:
        bag.close()
        node.destroy_node()
        rclpy.try_shutdown()
    return code


if __name__ == '__main__':
    sys.exit(main())
