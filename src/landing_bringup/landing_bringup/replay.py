"""The orchestrator's replay mode: a recorded bag played into aruco_pose and landing_ekf alone (no driver, no
controller), under use_sim_time with the parameters given; their new estimates are recorded and evaluated beside the
recorded ones and the ground truth, into a run folder like a live run's. With --offline the bag goes through the two
nodes' cores in this process instead, in the bag's order and on its clock: deterministic, and as fast as they run.

Exit codes: 0 played and evaluated, 2 the bag or the arguments are unusable, 3 a node died, 130 interrupted.
"""
from __future__ import annotations

import json
import threading
import time
from pathlib import Path

from aruco_pose.stream import ParameterError
from landing_bag.bagfile import Bag, BagError, qualified
from landing_bag.evaluation import IMAGES, evaluate, summarise

from . import offline
from .plots import write_plots
from .processes import ProcessGroup, executable

INPUTS = ('/ardrone/image_raw', '/ardrone/camera_info', '/ardrone/imu', '/ardrone/velocity', '/ardrone/sonar',
          '/sim/ground_truth')
SIM_TIME = ['-p', 'use_sim_time:=true']
# What the replay's bag keeps: the two nodes' estimates and what draws them, and the truth the player sends. Not the
# played inputs (the source bag has them) nor /clock: at 4x they were some 700 messages a second more for a recorder
# sharing two cores with the nodes it judges.
ESTIMATES = ('/aruco_pose/pose', '/aruco_pose/pose_with_covariance', '/aruco_pose/pad_markers', '/landing/odom',
             '/landing/path', '/tf', '/tf_static', '/sim/ground_truth')
# The nodes' outputs the player waits for the recorder to be matched with: discovery on a busy machine once took 3 s,
# and the first eight detections of a replay went unrecorded.
JUDGED = ('/aruco_pose/pose', '/landing/odom')
READY_TIMEOUT = 60.0  # s for the recorder to be matched with the nodes' publishers


def commands(args, params: str, pad: str, topics: list[str], run_dir: Path) -> dict[str, list[str]]:
    """The processes of a replay: the recorder, the two nodes, and the player, started once the recorder is matched
    with the nodes' estimates (the player itself waits until each topic it plays has a reader)."""
    return {
        'record': [executable('landing_bag', 'record'), str(run_dir / 'bag'), '--storage', args.storage,
                   '--topics', *ESTIMATES, '--await-publishers', *JUDGED, '--ros-args', *SIM_TIME],
        'aruco_pose': [executable('aruco_pose', 'aruco_pose_node'), '--ros-args', '--params-file', params,
                       '-p', f'pad_file:={pad}', *SIM_TIME],
        'landing_ekf': [executable('landing_ekf', 'landing_ekf_node'), '--ros-args', '--params-file', params,
                        *SIM_TIME],
        'play': [executable('landing_bag', 'play'), str(args.replay), '--rate', str(args.rate), '--start',
                 str(args.start), '--wait', '20', '--topics', *topics],
    }


def run(args, params: str, pad: str, run_dir: Path, env: dict, interrupted: threading.Event) -> int:
    """A live replay into the two nodes, evaluated into run_dir; the exit code."""
    try:
        with Bag(args.replay) as source:
            topics = [qualified(t) for t in args.topics] if args.topics else [t for t in INPUTS if t in source.topics]
            Bag(args.replay, topics).close()  # refuse unknown or missing topics before anything starts
            recorded, recorded_series = evaluate(Bag(args.replay, [t for t in source.topics if t != IMAGES]),
                                                 frames=source.counts.get(IMAGES, 0))
            origin, frames = source.start, _frames(args, source)
    except BagError as exc:
        print(f'land: {exc}')
        return 2
    children = ProcessGroup(run_dir)
    processes = commands(args, params, pad, topics, run_dir)
    player = processes.pop('play')
    for label, command in processes.items():
        children.start(label, command, env)
    code, outcome = _wait_until_recording(children, interrupted)
    if code == 0:
        children.start('play', player, env)
        code, outcome = _wait(children, interrupted, args.quiet)
    time.sleep(1.0 if code == 0 else 0.0)  # the last estimates reach the recorder
    children.stop()
    summary = {'mode': 'replay', 'bag': str(args.replay), 'outcome': outcome, 'exit_code': code,
               'recorded': recorded}
    series = {'odom_recorded': recorded_series['odom'], 'vision_recorded': recorded_series['vision']}
    try:
        with Bag(run_dir / 'bag') as new:
            replayed, new_series = evaluate(new, frames=frames, origin=origin)
        summary['replayed'] = replayed
        series.update(new_series)
    except BagError as exc:
        summary['replayed'] = None
        outcome += f'; no replay bag: {exc}'
        code = code or 3
    run_dir.mkdir(parents=True, exist_ok=True)
    (run_dir / 'report.json').write_text(json.dumps({'summary': summary, 'series': series, 'arguments': vars(args)},
                                                    default=str))
    if not args.no_plots:
        write_plots(series, run_dir, pad)
    print(comparison(summary) + f'\n{outcome}\nrun folder: {run_dir}')
    return code


def run_offline(args, params: str, pad: str, run_dir: Path) -> int:
    """The bag through the cores themselves, in its order, without DDS or a wall clock (offline.py): the same bag
    and parameters give the same estimates on every run, whatever the machine's load."""
    started = time.perf_counter()
    try:
        with Bag(args.replay) as source:
            series, latency, counters, (recorded_series, recorded_latency) = offline.rerun(
                source, params, pad, start=args.start)
            recorded = summarise(recorded_series, recorded_latency, source.counts.get(IMAGES, 0))
            frames, duration = _frames(args, source), source.duration - args.start
    except (BagError, ParameterError) as exc:
        print(f'land: {exc}')
        return 2
    seconds = time.perf_counter() - started
    replayed = summarise(series, latency, frames)
    summary = {'mode': 'offline', 'bag': str(args.replay), 'outcome': f'evaluated offline in {seconds:.1f} s',
               'exit_code': 0, 'recorded': recorded, 'replayed': replayed, 'counters': counters,
               'seconds': round(seconds, 3), 'faster_than_real_time': round(duration / max(seconds, 1e-9), 1)}
    series.update(odom_recorded=recorded_series['odom'], vision_recorded=recorded_series['vision'])
    run_dir.mkdir(parents=True, exist_ok=True)
    (run_dir / 'report.json').write_text(json.dumps({'summary': summary, 'series': series, 'arguments': vars(args)},
                                                    default=str))
    if not args.no_plots:
        write_plots(series, run_dir, pad)
    print(comparison(summary) + f"\n{summary['outcome']} ({summary['faster_than_real_time']}x real time)"
                                f'\nrun folder: {run_dir}')
    return 0


def _frames(args, source: Bag) -> int:
    """Camera frames the replay plays (the bag's count, or those after the start offset)."""
    if args.start <= 0 or IMAGES not in source.topics:
        return source.counts.get(IMAGES, 0)
    with Bag(args.replay, [IMAGES]) as images:
        return sum(1 for _ in images.messages(args.start))


def _wait_until_recording(children: ProcessGroup, interrupted: threading.Event) -> tuple[int, str]:
    """(0, '') once the recorder says it is matched with the nodes' estimates; else why not, with an exit code."""
    end = time.monotonic() + READY_TIMEOUT
    while 'record: ready' not in children.log_tail('record', 1000):
        dead = children.dead()
        if dead:
            return 3, 'a node died: ' + '; '.join(f'{label} exited with code {c}: {children.log_tail(label, 3)}'
                                                  for label, c in dead.items())
        if interrupted.is_set():
            return 130, 'interrupted'
        if time.monotonic() > end:
            return 3, f'the recorder was not matched with {", ".join(JUDGED)} within {READY_TIMEOUT:.0f} s'
        time.sleep(0.1)
    return 0, ''


def _wait(children: ProcessGroup, interrupted: threading.Event, quiet: bool) -> tuple[int, str]:
    while True:
        time.sleep(0.1)
        dead = children.dead()
        if 'play' in dead:
            if dead['play'] != 0:
                return 2, f'the player failed: {children.log_tail("play", 3)}'
            return 0, 'replayed: ' + children.log_tail('play', 1)
        if dead:
            return 3, 'a node died: ' + '; '.join(f'{label} exited with code {c}: {children.log_tail(label, 3)}'
                                                  for label, c in dead.items())
        if interrupted.is_set():
            return 130, 'interrupted'


def comparison(summary: dict) -> str:
    """The recorded and the replayed estimates side by side."""
    rows = [('detections', lambda s: s['detections'], '{}'),
            ('detection rate', lambda s: s['detection_rate'], '{:.1%}'),
            ('vision error median (cm)', lambda s: 100 * s['vision_error_m']['horizontal']['median'], '{:.2f}'),
            ('filter error RMSE (cm)', lambda s: 100 * s['filter_error_m']['horizontal_rmse'], '{:.2f}'),
            ('vision latency median (ms)', lambda s: s['latency_ms']['vision']['median'], '{:.1f}')]
    lines = [f'{"":28} {"recorded":>10} {"replayed":>10}']
    for name, get, fmt in rows:
        cells = []
        for key in ('recorded', 'replayed'):
            try:
                cells.append(fmt.format(get(summary[key])))
            except (TypeError, KeyError):
                cells.append('-')
        lines.append(f'{name:28} {cells[0]:>10} {cells[1]:>10}')
    return '\n'.join(lines)
