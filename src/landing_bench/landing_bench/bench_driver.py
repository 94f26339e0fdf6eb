"""Benchmark of the AR.Drone driver: navdata decoding rate, navdata-to-Imu latency at 200 Hz, video capture-to-Image
latency and frame rate at 30 fps, and the driver's CPU per stream. The driver runs as its own process (as with a real
drone) against the emulated drone in this process; this process also subscribes, so one clock times everything.

Packets carry their sequence number in the yaw they report, and frames their number as a pattern of blocks, so every
Imu and Image is matched to the moment its packet or frame left the emulator.
"""
from __future__ import annotations

import argparse
import math
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import rclpy
from ardrone_driver.navdata import decode
from ardrone_sim.emulator import DroneEmulator, EmulatorConfig
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import Image, Imu

from landing_bringup.processes import executable, free_ports, graph_environment
from landing_common.quaternions import yaw_of
from landing_common.reports import print_and_write

BITS, BLOCK = 12, 40


def decode_rate(path: Path, seconds: float = 2.0) -> float:
    """Full navdata packets decoded per second, over the capture again and again for seconds."""
    data = path.read_bytes()
    count, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        for _ in range(1000):
            decode(data)
        count += 1000
    return count / (time.perf_counter() - start)


class TaggedEmulator(DroneEmulator):
    """Reports each packet's sequence number as its yaw (0.1 degree steps) and remembers when it was sent."""

    def __init__(self, config: EmulatorConfig):
        self.sent_packets: dict[int, float] = {}
        self.captured: dict[int, float] = {}
        self._frame = 0
        super().__init__(config, self._frames)

    def packet(self, full: bool) -> bytes:
        """The next navdata packet, its heading turned a little each time (every packet differs)."""
        with self.lock:
            self.model.state.psi = math.radians(((self.sequence + 1) % 3600) / 10.0 - 180.0)
        data = super().packet(full)
        self.sent_packets[self.sequence] = time.monotonic()
        return data

    def _frames(self, channel, state, markers: bool = True) -> np.ndarray:
        self._frame += 1
        image = np.full((360, 640, 3), 128, np.uint8)
        for bit in range(BITS):
            if self._frame >> bit & 1:
                image[40:40 + BLOCK, 20 + bit * (BLOCK + 10):20 + bit * (BLOCK + 10) + BLOCK] = 255
            else:
                image[40:40 + BLOCK, 20 + bit * (BLOCK + 10):20 + bit * (BLOCK + 10) + BLOCK] = 0
        self.captured[self._frame] = time.monotonic()
        return image


def frame_number(image: np.ndarray) -> int:
    """The number the emulator drew into a frame as blocks."""
    value = 0
    for bit in range(BITS):
        x = 20 + bit * (BLOCK + 10) + BLOCK // 2
        value |= int(image[40 + BLOCK // 2, x, 0] > 128) << bit
    return value


def _cpu_seconds(pid: int) -> float:
    fields = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


def run_phase(video: bool, seconds: float, domain_id: int, fps: float) -> dict:
    """One run of the driver against the emulator: latencies and rates over `seconds` after warm-up."""
    at, nav, vid, local = free_ports(4)
    emulator = TaggedEmulator(EmulatorConfig(at_port=at, navdata_port=nav, video_port=vid, video_fps=fps,
                                             video_latency=0.0)).start()
    env = graph_environment(domain_id)
    driver = subprocess.Popen([executable('ardrone_driver', 'ardrone_driver'), '--ros-args',
                               '-p', 'drone_ip:=127.0.0.1', '-p', f'at_port:={at}', '-p', f'navdata_port:={nav}',
                               '-p', f'video_port:={vid}', '-p', f'navdata_local_port:={local}',
                               '-p', f'video:={"true" if video else "false"}',
                               '-p', 'navdata_rate:=0.0'],  # every packet: what the driver can do at 200 Hz
                              env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    saved = dict(os.environ)
    os.environ.update(env)
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=domain_id)
    os.environ.clear()
    os.environ.update(saved)
    node = rclpy.create_node('bench_driver', context=context)
    imu_latency, image_latency, image_times = [], [], []
    recording = threading.Event()

    def on_imu(msg: Imu) -> None:
        now = time.monotonic()
        if not recording.is_set():
            return
        psi = -math.degrees(yaw_of(msg.orientation))
        residue = int(round((psi + 180.0) * 10.0)) % 3600
        candidates = [s for s in range(emulator.sequence, max(0, emulator.sequence - 3600), -1) if s % 3600 == residue]
        if candidates and candidates[0] in emulator.sent_packets:
            imu_latency.append(now - emulator.sent_packets[candidates[0]])

    def on_image(msg: Image) -> None:
        now = time.monotonic()
        if not recording.is_set():
            return
        image = np.frombuffer(msg.data, np.uint8).reshape(msg.height, msg.width, 3)
        number = frame_number(image)
        image_times.append(now)
        if number in emulator.captured:
            image_latency.append(now - emulator.captured[number])

    node.create_subscription(Imu, 'ardrone/imu', on_imu, qos_profile_sensor_data)
    node.create_subscription(Image, 'ardrone/image_raw', on_image, qos_profile_sensor_data)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    spinner = threading.Thread(target=executor.spin, daemon=True)
    spinner.start()
    try:
        time.sleep(4.0)  # discovery, configuration handshake, first IDR
        cpu0, t0 = _cpu_seconds(driver.pid), time.monotonic()
        recording.set()
        time.sleep(seconds)
        recording.clear()
        cpu = (_cpu_seconds(driver.pid) - cpu0) / (time.monotonic() - t0)
    finally:
        os.killpg(driver.pid, signal.SIGINT)
        try:
            driver.wait(timeout=10)
        except subprocess.TimeoutExpired:
            os.killpg(driver.pid, signal.SIGKILL)
        executor.shutdown()
        spinner.join(timeout=5)
        node.destroy_node()
        rclpy.try_shutdown(context=context)
        emulator.stop()
    result = {'driver_cpu_fraction': cpu, 'imu_messages': len(imu_latency),
              'imu_rate_hz': len(imu_latency) / seconds,
              'imu_latency_median_ms': 1000 * float(np.median(imu_latency)) if imu_latency else None,
              'imu_latency_p95_ms': 1000 * float(np.percentile(imu_latency, 95)) if imu_latency else None}
    if video:
        result.update({'images': len(image_times),
                       'image_fps': (len(image_times) - 1) / (image_times[-1] - image_times[0])
                       if len(image_times) > 1 else 0.0,
                       'image_latency_median_ms': 1000 * float(np.median(image_latency)) if image_latency else None,
                       'image_latency_p95_ms': 1000 * float(np.percentile(image_latency, 95))
                       if image_latency else None})
    return result


def main(argv=None) -> int:
    """The bench_driver command."""
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--seconds', type=float, default=8.0, help='measured seconds per phase')
    parser.add_argument('--fps', type=float, default=30.0, help='emulated video frame rate')
    parser.add_argument('--domain-id', type=int, default=86)
    parser.add_argument('--capture', default=None, help='full navdata capture for the decode rate')
    parser.add_argument('--out', default='runs/bench_driver.json')
    args = parser.parse_args(argv)
    capture = Path(args.capture) if args.capture else _fixture_capture()
    rate = decode_rate(capture)
    navdata = run_phase(False, args.seconds, args.domain_id, args.fps)
    video = run_phase(True, args.seconds, args.domain_id, args.fps)
    data = {'decode_rate_per_s': rate, 'navdata_phase': navdata, 'video_phase': video,
            'video_cpu_fraction': video['driver_cpu_fraction'] - navdata['driver_cpu_fraction'],
            'arguments': vars(args)}
    print_and_write(data, table, args.out)
    return 0


def table(data: dict) -> str:
    """The benchmark's table from the JSON it writes."""
    navdata, video = data['navdata_phase'], data['video_phase']
    rows = [
        ('navdata decode, full packets/s (one core)', f"{data['decode_rate_per_s']:,.0f}", '>= 50,000'),
        ('navdata -> Imu rate, Hz', f"{navdata['imu_rate_hz']:.0f}", '200'),
        ('navdata -> Imu latency, median / p95 ms', f"{navdata['imu_latency_median_ms']:.2f} / "
                                                    f"{navdata['imu_latency_p95_ms']:.2f}", 'median < 2'),
        ('driver CPU, navdata at 200 Hz', f"{100 * navdata['driver_cpu_fraction']:.1f} % of a core", ''),
        (f"video -> Image, fps (emulator at {data['arguments']['fps']:.0f})", f"{video['image_fps']:.1f}", '30'),
        ('video capture -> Image latency, median / p95 ms', f"{video['image_latency_median_ms']:.1f} / "
                                                             f"{video['image_latency_p95_ms']:.1f}", ''),
        ('driver CPU, video 640x360 (beyond navdata)', f"{100 * data['video_cpu_fraction']:.1f} % of a core", '< 15 %'),
    ]
    width = max(len(r[0]) for r in rows)
    return '\n'.join([f'{"measure":{width}}  {"value":>24}  target'] +
                     [f'{name:{width}}  {value:>24}  {target}'.rstrip() for name, value, target in rows])


def _fixture_capture() -> Path:
    """The workspace's real full-navdata capture (test/fixtures/ardrone), found above this file."""
    for parent in Path(__file__).resolve().parents:
        candidate = parent / 'test' / 'fixtures' / 'ardrone' / 'navdata_full_landed.bin'
        if candidate.exists():
            return candidate
    raise FileNotFoundError('navdata_full_landed.bin not found; pass --capture')


if __name__ == '__main__':
    sys.exit(main())
