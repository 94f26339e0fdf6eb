"""What a bag says about a run: the series a live run's report holds (phase, filter, vision, truth, commands), and
the figures: detection rate, pose and filter error against the ground truth where it was recorded, latencies from
capture to estimate. Pure: messages are decoded by rosbags, no rclpy."""
from __future__ import annotations

import math

import numpy as np

from landing_common.quaternions import yaw_of

from .bagfile import Bag, BagMessage, decode
from .series import Command, Fix, Odometry, PhaseChange

IMAGES = '/ardrone/image_raw'
TOPICS = {'/landing/phase': 'phase', '/landing/odom': 'odom', '/sim/ground_truth': 'truth',
          '/aruco_pose/pose': 'vision', '/cmd_vel': 'cmd'}


def _stamp(header) -> int:
    return int(header.stamp.sec) * 1_000_000_000 + int(header.stamp.nanosec)


def odometry_row(t: float, msg) -> Odometry:
    """An Odometry message as the row land's report keeps (an infinite covariance: the simulator's emergency)."""
    p, q, v = msg.pose.pose.position, msg.pose.pose.orientation, msg.twist.twist.linear
    var = float(msg.pose.covariance[0])
    finite = math.isfinite(var) and var >= 0
    return Odometry(t, p.x, p.y, p.z, yaw_of(q), v.x, v.y, math.sqrt(var) if finite else None, math.isinf(var))


def read_series(bag: Bag, origin: int | None = None) -> tuple[dict, dict, int]:
    """Series keyed like land's report (times in s from origin, ns, by default the bag's start; estimates at their
    header stamps), the latencies in s (vision: capture -> pose received; odom: stamp -> received), and the number
    of camera frames."""
    series, latency = empty_series()
    frames = 0
    for m in bag.messages():
        frames += m.topic == IMAGES
        add_message(series, latency, m, bag.start if origin is None else origin)
    return series, latency, frames


def empty_series() -> tuple[dict, dict]:
    """(series, latency) with nothing in them yet, as add_message fills them."""
    return {'phase': [], 'odom': [], 'vision': [], 'truth': [], 'cmd': []}, {'vision': [], 'odom': []}


def add_message(series: dict, latency: dict, m: BagMessage, origin: int) -> None:
    """One message into the series (and latencies) it belongs to, if any."""
    key = TOPICS.get(m.topic)
    if key is not None:
        _add(series, latency, key, m, origin)


def _add(series: dict, latency: dict, key: str, m: BagMessage, start: int) -> None:
    msg = decode(m)
    received = (m.timestamp - start) * 1e-9
    if key == 'phase':
        if not series['phase'] or series['phase'][-1].phase != msg.data:
            series['phase'].append(PhaseChange(received, msg.data))
    elif key == 'cmd':
        series['cmd'].append(Command(received, msg.linear.x, msg.linear.y, msg.linear.z, msg.angular.z))
    elif key == 'vision':
        t = (_stamp(msg.header) - start) * 1e-9
        series['vision'].append(Fix(t, msg.pose.position.x, msg.pose.position.y, msg.pose.position.z))
        latency['vision'].append(received - t)
    else:
        t = (_stamp(msg.header) - start) * 1e-9
        series[key].append(odometry_row(t, msg))
        if key == 'odom':
            latency['odom'].append(received - t)


def _stats(values, scale: float = 1.0) -> dict | None:
    if len(values) == 0:
        return None
    v = np.asarray(values, float) * scale
    return {'mean': round(float(v.mean()), 4), 'median': round(float(np.median(v)), 4),
            'p95': round(float(np.percentile(v, 95)), 4), 'max': round(float(v.max()), 4), 'n': int(v.size)}


def errors_against_truth(rows: list[Fix | Odometry], truth: list[Odometry]) -> np.ndarray:
    """Horizontal and vertical error (m) of each row against the truth interpolated at its time; rows outside the
    truth's time span are left out."""
    if not rows or len(truth) < 2:
        return np.zeros((0, 2))
    tt = np.array([r.t for r in truth])
    rows = [r for r in rows if tt[0] <= r.t <= tt[-1]]
    if not rows:
        return np.zeros((0, 2))
    t = np.array([r.t for r in rows])
    est = np.array([(r.x, r.y, r.z) for r in rows], float)
    ref = np.column_stack([np.interp(t, tt, [getattr(r, k) for r in truth]) for k in 'xyz'])
    d = est - ref
    return np.column_stack([np.hypot(d[:, 0], d[:, 1]), np.abs(d[:, 2])])


def summarise(series: dict, latency: dict, frames: int) -> dict:
    """The report's figures from read_series' output."""
    phases = series['phase']
    start = next((t for t, p in phases if p != 'idle'), None)
    landed = next((t for t, p in phases if p == 'landed'), None)
    landing_error = None
    if landed is not None and series['truth']:
        at = min(series['truth'], key=lambda r: abs(r.t - landed))
        landing_error = round(math.hypot(at.x, at.y), 4)
    vision = errors_against_truth(series['vision'], series['truth'])
    odom = errors_against_truth(series['odom'], series['truth'])
    return {
        'outcome': phases[-1][1] if phases else None,
        'landing_error_m': landing_error,
        'time_s': None if start is None or landed is None else round(landed - start, 2),
        'frames': frames, 'detections': len(series['vision']),
        'detection_rate': round(len(series['vision']) / frames, 4) if frames else None,
        'vision_error_m': {'horizontal': _stats(vision[:, 0]), 'vertical': _stats(vision[:, 1])},
        'filter_error_m': {'horizontal': _stats(odom[:, 0]), 'vertical': _stats(odom[:, 1]),
                           'horizontal_rmse': round(float(np.sqrt(np.mean(odom[:, 0] ** 2))), 4)
                           if len(odom) else None},
        'latency_ms': {'vision': _stats(latency['vision'], 1000.0), 'odom': _stats(latency['odom'], 1000.0)},
        'phases': [(round(t, 2), p) for t, p in phases],
    }


def evaluate(bag: Bag, frames: int | None = None, origin: int | None = None) -> tuple[dict, dict]:
    """(summary, series) of one bag; frames overrides the camera frame count (a replay bag without images), origin
    (ns) the time series start from (another bag's start, to draw a replay beside its original)."""
    series, latency, counted = read_series(bag, origin)
    return summarise(series, latency, counted if frames is None else frames), series
