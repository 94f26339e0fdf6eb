"""The main job until the simulator exists: the aruco_pose node, as its own process over DDS, estimates the drone's pose
from a rendered approach (front camera, then bottom camera); this command prints the estimate against the truth.

It publishes ardrone/image_raw, ardrone/camera_info and ardrone/imu as the driver will, collects
aruco_pose/pose_with_covariance, and writes report.json and the node's log into a run folder.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from datetime import datetime
from pathlib import Path

import numpy as np
import rclpy
from ardrone_sim.render import PadRenderer
from aruco_pose.camera import CameraModel
from aruco_pose.pad import PadError, load_pad
from geometry_msgs.msg import PoseWithCovarianceStamped
from rclpy.qos import qos_profile_sensor_data
from rclpy.time import Time
from sensor_msgs.msg import CameraInfo, Image, Imu

from .approach import MOUNTS, approach_frames, marker_visible
from . import domains
from .processes import ProcessGroup, executable, graph_environment, join_graph

FRAME_IDS = {'front': 'ardrone_front_optical', 'bottom': 'ardrone_bottom_optical'}


def _share(package: str, *parts: str) -> str:
    from ament_index_python.packages import get_package_share_directory
    return str(Path(get_package_share_directory(package), *parts))


def _camera_info(camera: CameraModel, frame_id: str, stamp) -> CameraInfo:
    msg = CameraInfo(width=camera.width, height=camera.height, distortion_model='plumb_bob')
    msg.header.frame_id, msg.header.stamp = frame_id, stamp
    msg.k = [float(v) for v in camera.K.reshape(-1)]
    msg.d = [float(v) for v in camera.D]
    return msg


def _image(gray: np.ndarray, frame_id: str, stamp) -> Image:
    rgb = np.repeat(gray[..., None], 3, axis=2)
    msg = Image(height=gray.shape[0], width=gray.shape[1], encoding='rgb8', step=gray.shape[1] * 3,
                data=rgb.tobytes())
    msg.header.frame_id, msg.header.stamp = frame_id, stamp
    return msg


def _imu(q, stamp) -> Imu:
    msg = Imu()
    msg.header.frame_id, msg.header.stamp = 'base_link', stamp
    msg.orientation.x, msg.orientation.y, msg.orientation.z, msg.orientation.w = (float(v) for v in q)
    return msg


def _noisy_attitude(T: np.ndarray, sigma_rad: float, rng: np.random.Generator) -> np.ndarray:
    from scipy.spatial.transform import Rotation
    tilt = Rotation.from_rotvec([rng.normal(0, sigma_rad), rng.normal(0, sigma_rad), 0.0])
    return (tilt * Rotation.from_matrix(T[:3, :3])).as_quat()


def parse_args(argv):
    """The pose demo's command line."""
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--pad-file', default=None, help='landing pad YAML (default: the paper\'s 130 mm marker)')
    parser.add_argument('--params-file', default=None, help='node parameters (default: config/landing.yaml)')
    parser.add_argument('--rate', type=float, default=10.0, help='frames per second published')
    parser.add_argument('--seconds', type=float, default=7.0, help='length of the approach, s')
    parser.add_argument('--imu-noise-deg', type=float, default=0.2, help='attitude noise of the IMU, deg')
    parser.add_argument('--runs-dir', default='runs', help='where the run folder is written')
    parser.add_argument('--domain-id', type=int, default=None, help='ROS domain (default: a free one)')
    parser.add_argument('--seed', type=int, default=0)
    return parser.parse_args(argv)


def main(argv=None) -> int:
    """The pose_demo command."""
    args = parse_args(argv)
    run_dir = Path(args.runs_dir) / datetime.now().strftime('pose_demo-%Y%m%d-%H%M%S-%f')
    try:
        pad_file = args.pad_file or _share('aruco_pose', 'pads', 'paper_130mm.yaml')
        pad = load_pad(pad_file)
        # The front camera streams 720p, as the paper's start needs (the 360p calibration scaled by 2).
        cameras = {'front': CameraModel.from_yaml(_share('ardrone_sim', 'camera', 'ardrone_front.yaml')).scaled(2),
                   'bottom': CameraModel.from_yaml(_share('ardrone_sim', 'camera', 'ardrone_bottom.yaml'))}
        node_exe = executable('aruco_pose', 'aruco_pose_node')
    except (PadError, FileNotFoundError, OSError, ValueError) as exc:
        print(f'pose_demo: {exc}', file=sys.stderr)
        return 2
    node_args = [node_exe, '--ros-args', '-p', f'pad_file:={pad_file}']
    if args.params_file:
        node_args += ['--params-file', args.params_file]
    try:
        claim = domains.claim(args.domain_id)
    except domains.DomainInUse as exc:
        print(f'pose_demo: {exc}', file=sys.stderr)
        return 2
    args.domain_id = claim.domain_id
    env = graph_environment(claim.domain_id)
    join_graph(env)
    children = ProcessGroup(run_dir)
    children.start('aruco_pose', node_args, env)
    rclpy.init()
    try:
        return _run(args, pad, cameras, children, run_dir)
    except KeyboardInterrupt:
        print('pose_demo: interrupted', file=sys.stderr)
        return 130
    finally:
        children.stop()
        rclpy.try_shutdown()


def _run(args, pad, cameras, children, run_dir: Path) -> int:
    node = rclpy.create_node('pose_demo')
    images = node.create_publisher(Image, 'ardrone/image_raw', qos_profile_sensor_data)
    infos = node.create_publisher(CameraInfo, 'ardrone/camera_info', qos_profile_sensor_data)
    imus = node.create_publisher(Imu, 'ardrone/imu', qos_profile_sensor_data)
    received: dict[int, PoseWithCovarianceStamped] = {}
    node.create_subscription(PoseWithCovarianceStamped, 'aruco_pose/pose_with_covariance',
                             lambda m: received.setdefault(Time.from_msg(m.header.stamp).nanoseconds, m), 10)
    print(f'pose_demo: waiting for aruco_pose (domain {args.domain_id}, log in {run_dir})', flush=True)
    deadline = time.monotonic() + 30.0
    while images.get_subscription_count() == 0 or imus.get_subscription_count() == 0:
        if children.dead():
            return _died(children)
        if time.monotonic() > deadline:
            print('pose_demo: aruco_pose did not subscribe within 30 s', file=sys.stderr)
            return 2
        rclpy.spin_once(node, timeout_sec=0.1)

    renderers = {'front': PadRenderer(cameras['front'], pad, supersample=1),
                 'bottom': PadRenderer(cameras['bottom'], pad, supersample=2)}
    frames = approach_frames(args.rate, front_seconds=args.seconds * 4 / 7, bottom_seconds=args.seconds * 3 / 7)
    rng = np.random.default_rng(args.seed)
    t0 = node.get_clock().now().nanoseconds
    sent = []
    print(f'{"t":>5} {"camera":6} {"true x, y, z (m)":>22} {"estimate x, y, z (m)":>22} {"error":>8} {"sigma":>8}')
    for k, frame in enumerate(frames):
        T_pad_camera = frame.T_pad_base @ MOUNTS[frame.camera]
        gray = renderers[frame.camera].render(T_pad_camera, noise_sigma=2.0, blur_sigma=0.5, rng=rng)
        stamp = Time(nanoseconds=t0 + int(frame.time * 1e9)).to_msg()
        frame_id = FRAME_IDS[frame.camera]
        imus.publish(_imu(_noisy_attitude(frame.T_pad_base, np.radians(args.imu_noise_deg), rng), stamp))
        _spin_for(node, 0.01)  # the IMU sample first: topics are not ordered with each other
        infos.publish(_camera_info(cameras[frame.camera], frame_id, stamp))
        images.publish(_image(gray, frame_id, stamp))
        sent.append((Time.from_msg(stamp).nanoseconds, frame,
                     marker_visible(cameras[frame.camera], pad, T_pad_camera)))
        _spin_for(node, 1.0 / args.rate)
        if children.dead():
            return _died(children)
        _print_ready(sent, received, k)
    _spin_for(node, 1.0)
    return _report(sent, received, run_dir, args)


def _spin_for(node, seconds: float) -> None:
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        rclpy.spin_once(node, timeout_sec=max(0.0, end - time.monotonic()))


def _print_ready(sent, received, upto: int) -> None:
    """Print the frame two behind the newest one, so its pose has had time to come back."""
    if upto >= 2:
        _print_row(*sent[upto - 2], received)


def _print_row(stamp_ns, frame, visible, received) -> None:
    true = frame.T_pad_base[:3, 3]
    msg = received.get(stamp_ns)
    text = f'{frame.time:5.1f} {frame.camera:6} ({true[0]:6.3f},{true[1]:6.3f},{true[2]:6.3f})'
    if msg is None:
        print(text + ('   not detected' if visible else '   marker out of view'))
        return
    p = msg.pose.pose.position
    est = np.array([p.x, p.y, p.z])
    sigma = np.sqrt(np.trace(np.array(msg.pose.covariance).reshape(6, 6)[:3, :3]))
    print(f'{text} ({est[0]:6.3f},{est[1]:6.3f},{est[2]:6.3f}) {100 * np.linalg.norm(est - true):5.1f} cm'
          f' {100 * sigma:5.1f} cm')


def _died(children) -> int:
    for label, code in children.dead().items():
        print(f'pose_demo: {label} exited with code {code}:\n{children.log_tail(label)}', file=sys.stderr)
    return 2


def _report(sent, received, run_dir: Path, args) -> int:
    for row in sent[-2:]:
        _print_row(*row, received)
    rows = []
    for stamp_ns, frame, visible in sent:
        msg = received.get(stamp_ns)
        true = frame.T_pad_base[:3, 3]
        row = {'time': round(frame.time, 3), 'camera': frame.camera, 'visible': visible,
               'true': np.round(true, 4).tolist(), 'estimate': None, 'error_m': None}
        if msg is not None:
            p = msg.pose.pose.position
            row['estimate'] = [round(p.x, 4), round(p.y, 4), round(p.z, 4)]
            row['error_m'] = round(float(np.linalg.norm(np.array([p.x, p.y, p.z]) - true)), 5)
            row['range_m'] = round(float(np.linalg.norm(true)), 4)
        rows.append(row)
    visible = [r for r in rows if r['visible']]
    found = [r for r in visible if r['error_m'] is not None]
    errors = np.array([r['error_m'] / r['range_m'] for r in found]) * 100
    summary = {
        'frames': len(rows), 'visible': len(visible), 'detected': len(found),
        'detection_rate': round(len(found) / max(len(visible), 1), 4),
        'gross_errors': sum(1 for r in rows if r['error_m'] is not None and r['error_m'] > 0.2 * r['range_m']),
        'median_error_pct_of_range': round(float(np.median(errors)), 3) if len(found) else None,
        'max_error_m': max((r['error_m'] for r in found), default=None),
    }
    ok = (summary['detection_rate'] >= 0.9 and len(found) > 0 and summary['median_error_pct_of_range'] < 2.0
          and summary['gross_errors'] == 0)
    summary['outcome'] = 'ok' if ok else 'poor estimates'
    run_dir.mkdir(parents=True, exist_ok=True)
    (run_dir / 'report.json').write_text(json.dumps({'summary': summary, 'frames': rows,
                                                     'arguments': vars(args)}, indent=1))
    print(f"\ndetected {summary['detected']} of {summary['visible']} frames with the marker in view "
          f"({100 * summary['detection_rate']:.0f} %), median error {summary['median_error_pct_of_range']} % of "
          f"range, max {summary['max_error_m']} m -> {summary['outcome']}\nreport: {run_dir / 'report.json'}")
    return 0 if ok else 1


if __name__ == '__main__':
    sys.exit(main())
