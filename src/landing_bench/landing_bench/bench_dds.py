"""Benchmark: latency and loss of 640x360 rgb8 images between two processes over DDS, with config/fastdds.xml (large
shared-memory segment) and with Fast DDS's defaults, side by side. Publisher and subscriber are separate processes,
as the driver and aruco_pose are; best-effort sensor QoS, 30 Hz."""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time

import numpy as np
import rclpy
from rclpy.qos import qos_profile_sensor_data
from rclpy.time import Time
from sensor_msgs.msg import Image

from landing_bringup.processes import graph_environment
from landing_common.reports import print_and_write

TOPIC = 'bench_dds/image'


def _subscribe(seconds: float) -> None:
    """Child process: print one latency (ms) per received image as JSON at the end."""
    rclpy.init()
    node = rclpy.create_node('bench_dds_sub')
    latencies = []
    node.create_subscription(Image, TOPIC, lambda m: latencies.append(
        (node.get_clock().now().nanoseconds - Time.from_msg(m.header.stamp).nanoseconds) / 1e6),
        qos_profile_sensor_data)
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        rclpy.spin_once(node, timeout_sec=0.05)
    print(json.dumps(latencies), flush=True)
    rclpy.try_shutdown()


def _publish(count: int, rate: float, width: int, height: int) -> None:
    """Child process: wait for the subscriber, then publish count images stamped with their send time."""
    rclpy.init()
    node = rclpy.create_node('bench_dds_pub')
    pub = node.create_publisher(Image, TOPIC, qos_profile_sensor_data)
    deadline = time.monotonic() + 10.0
    while pub.get_subscription_count() == 0 and time.monotonic() < deadline:
        time.sleep(0.05)
    time.sleep(0.5)
    data = np.random.default_rng(0).integers(0, 255, width * height * 3, dtype=np.uint8).tobytes()
    for _ in range(count):
        msg = Image(height=height, width=width, encoding='rgb8', step=width * 3, data=data)
        msg.header.stamp = node.get_clock().now().to_msg()
        pub.publish(msg)
        time.sleep(1.0 / rate)
    rclpy.try_shutdown()


def _run(env: dict, count: int, rate: float, size: str) -> dict:
    """Publisher and subscriber as two fresh processes in env (Fast DDS reads its profile once per process)."""
    me = [sys.executable, '-m', 'landing_bench.bench_dds']
    sub = subprocess.Popen(me + ['--subscriber', str(count / rate + 8.0)], env=env, stdout=subprocess.PIPE, text=True)
    pub = subprocess.run(me + ['--publisher', '--count', str(count), '--rate', str(rate), '--size', size], env=env,
                         timeout=count / rate + 60)
    out, _ = sub.communicate(timeout=60)
    if pub.returncode != 0 or sub.returncode != 0:
        raise RuntimeError(f'bench_dds: publisher exited {pub.returncode}, subscriber {sub.returncode}')
    latencies = np.array(json.loads(out.strip().splitlines()[-1]))
    return {'sent': count, 'received': int(latencies.size),
            'median_ms': float(np.median(latencies)) if latencies.size else None,
            'p95_ms': float(np.percentile(latencies, 95)) if latencies.size else None}


def main(argv=None) -> int:
    """The bench_dds command (and, with hidden flags, its publisher and subscriber processes)."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('--count', type=int, default=300)
    parser.add_argument('--rate', type=float, default=30.0)
    parser.add_argument('--size', default='640x360', help='image size WxH')
    parser.add_argument('--domain-id', type=int, default=88)
    parser.add_argument('--out', default='runs/bench_dds.json')
    parser.add_argument('--subscriber', type=float, help=argparse.SUPPRESS)
    parser.add_argument('--publisher', action='store_true', help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    width, height = (int(v) for v in args.size.split('x'))
    if args.subscriber is not None:
        _subscribe(args.subscriber)
        return 0
    if args.publisher:
        _publish(args.count, args.rate, width, height)
        return 0
    profiled = graph_environment(args.domain_id)
    plain = {k: v for k, v in profiled.items() if k not in ('FASTRTPS_DEFAULT_PROFILES_FILE',
                                                             'FASTDDS_DEFAULT_PROFILES_FILE')}
    results = {'config/fastdds.xml': _run(profiled, args.count, args.rate, args.size),
               'Fast DDS defaults': _run(plain, args.count, args.rate, args.size)}
    data = {'results': results, 'arguments': vars(args)}
    print_and_write(data, table, args.out)
    return 0


def table(data: dict) -> str:
    """The benchmark's table from the JSON it writes."""
    args = data['arguments']
    lines = [f'{args["size"]} rgb8 at {args["rate"]:.0f} Hz, {args["count"]} images, best effort',
             f'{"profile":22} {"received":>9} {"median ms":>10} {"p95 ms":>8}']
    for name, r in data['results'].items():
        lines.append(f'{name:22} {r["received"]:>5}/{r["sent"]:<3} {r["median_ms"] or float("nan"):10.2f} '
                     f'{r["p95_ms"] or float("nan"):8.2f}')
    return '\n'.join(lines)


if __name__ == '__main__':
    sys.exit(main())
