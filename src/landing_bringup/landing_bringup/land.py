"""The orchestrator: starts the landing graph as separate processes (the simulated drone when no --drone-ip is given,
the driver, aruco_pose, landing_ekf, landing_controller) with config/landing.yaml, a ROS domain of its own (a free
one, or the one asked for if no other landing graph uses it: domains.py), discovery kept to this machine (to the
subnet with a real drone) and config/fastdds.xml; waits until each is up; starts the landing; shows the phase and
the distance to the pad; stops everything at the end, on Ctrl-C, or when a node dies. Every run writes a folder:
report.json, plots and the logs, and with --record a rosbag2 bag of every topic. --replay BAG plays a recorded bag
into aruco_pose and landing_ekf instead, and --replay BAG --offline runs it through their cores in this process
(replay.py). --lockstep flies the simulated landing in this process on a simulated clock, through every node's core
(lockstep.py): the same landing on every run, under any load, faster than real time.

Exit codes: 0 landed (or replayed), 1 aborted or timed out, 2 could not start (the domain in use, too), 3 a node
died, 130 interrupted.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import signal
import sys
import threading
import time
import traceback
from datetime import datetime
from pathlib import Path

import rclpy
from ament_index_python.packages import get_package_share_directory
from geometry_msgs.msg import PoseStamped, Twist
from landing_bag.evaluation import odometry_row
from landing_bag.series import Command, Event, Fix, PhaseChange, typed
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import Log
from landing_common.signals import stop_on_signals
from rclpy.parameter import Parameter
from rclpy.signals import SignalHandlerOptions
from rclpy.time import Time
from std_msgs.msg import Empty, String
from std_srvs.srv import Trigger

from . import domains, replay
from .plots import write_plots
from .processes import ProcessGroup, executable, free_ports, graph_environment, join_graph


# Left out of --record: the per-camera copies of ardrone/image_raw (the same frames again), the debug image, and the
# simulator's /clock (a player of the bag publishes its own).
RECORD_EXCLUDE = ('^/ardrone/(front|bottom)/', '^/aruco_pose/debug_image$', '^/clock$')
# What land sets on the command line over the parameters file, and why: nothing else (a test holds it), so the file
# is what the nodes run with.
OVERRIDES = {
    'ardrone_driver': {'drone_ip': 'the drone asked for, or the simulated one on 127.0.0.1',
                       **{port: "the simulated drone's free ports"
                          for port in ('at_port', 'navdata_port', 'video_port', 'navdata_local_port')},
                       'commander_only': 'only the controller started here flies the drone'},
    'aruco_pose': {'pad_file': "the scenario's pad"},
    'landing_ekf': {}, 'landing_controller': {},
}


def _share(package: str, *parts: str) -> Path:
    return Path(get_package_share_directory(package), *parts)


def parse_args(argv):
    """The orchestrator's command line, checked (a bad combination is a usage error)."""
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--scenario', default=None,
                        help='simulator scenario YAML (default: config/sim/indoor.yaml, the paper\'s start indoors)')
    parser.add_argument('--drone-ip', default=None, help='fly a real AR.Drone at this address instead')
    parser.add_argument('--params-file', default=None, help='node parameters (default: config/landing.yaml)')
    parser.add_argument('--timeout', type=float, default=150.0,
                        help='give up after this many seconds (the search alone may take 90)')
    parser.add_argument('--runs-dir', default='runs')
    parser.add_argument('--domain-id', type=int, default=_environment_domain(),
                        help='ROS domain of the graph (default: $ROS_DOMAIN_ID, else a free one); refused when it '
                             'already has a landing graph')
    parser.add_argument('--no-plots', action='store_true')
    parser.add_argument('--quiet', action='store_true', help='no progress lines')
    parser.add_argument('--record', action='store_true', help='record every topic to a bag in the run folder')
    parser.add_argument('--storage', choices=('mcap', 'sqlite3'), default='mcap', help='bag storage (default mcap)')
    parser.add_argument('--replay', type=Path, default=None, metavar='BAG',
                        help='play BAG into aruco_pose and landing_ekf (use_sim_time) and evaluate their estimates')
    parser.add_argument('--offline', action='store_true',
                        help='with --replay: run the bag through aruco_pose\'s and landing_ekf\'s cores in this '
                             'process, in the bag\'s order (no DDS, no wall clock: the same estimates every time)')
    parser.add_argument('--pad-file', default=None, help='the pad of a replayed bag (default: the paper\'s)')
    parser.add_argument('--rate', type=float, default=1.0, help='replay speed factor')
    parser.add_argument('--start', type=float, default=0.0, help='seconds into the bag to replay from')
    parser.add_argument('--topics', nargs='+', default=None, help='topics to replay (default: the sensor inputs)')
    parser.add_argument('--real-time-factor', type=float, default=None, metavar='R',
                        help='run the simulation on its own clock at R times real time (0.05-20; below 1 on a busy '
                             'machine): the simulator publishes /clock and every node follows it (use_sim_time)')
    parser.add_argument('--lockstep', action='store_true',
                        help='fly the simulated landing in this process on a simulated clock, through every node\'s '
                             'core (no DDS, no sockets, no wall clock: the same landing every time, as fast as the '
                             'CPU goes)')
    args = parser.parse_args(argv)
    if args.lockstep and (args.drone_ip or args.replay or args.record):
        parser.error('--lockstep flies the simulator in this process: no --drone-ip, --replay or --record')
    if args.real_time_factor is not None and (args.drone_ip or args.replay or args.lockstep
                                              or not 0.05 <= args.real_time_factor <= 20.0):
        parser.error('--real-time-factor: 0.05-20, for a simulated run through the graph (not with --drone-ip, '
                     '--replay or --lockstep)')
    if args.domain_id is not None and not 0 <= args.domain_id <= domains.MAX_DOMAIN:
        parser.error(f'--domain-id {args.domain_id}: a ROS domain id is 0-{domains.MAX_DOMAIN} '
                     '(Fast DDS has no ports above)')
    if args.rate <= 0 or args.start < 0:
        parser.error('--rate must be > 0 and --start >= 0')
    if args.replay and args.drone_ip:
        parser.error('--replay and --drone-ip exclude each other')
    if args.offline and (not args.replay or args.topics):
        parser.error('--offline needs --replay BAG and replays the sensor inputs (no --topics)')
    return args


EVENT_PREFIXES = ('phase ', 'dropout')  # the controller's log lines a report keeps (landing_controller.node)


class Monitor:
    """This process's node: records phases, estimates, vision, truth and commands; calls landing/start."""

    def __init__(self, real_time_factor: float | None = None):
        # On the simulator's clock when it has one: the report's times are then simulated seconds.
        self.rate = real_time_factor or 1.0
        overrides = [Parameter('use_sim_time', Parameter.Type.BOOL, real_time_factor is not None)]
        self.node = rclpy.create_node('landing_orchestrator', parameter_overrides=overrides)
        self._sim_time = real_time_factor is not None
        self.series = {'phase': [], 'odom': [], 'vision': [], 'truth': [], 'cmd': [], 'land': [], 'events': []}
        self.state = None
        n = self.node
        # Messages without a header are put at the time their publisher sent them (DDS's source timestamp), not
        # at their arrival: this process may fall a second behind on a busy machine, and a late land command once
        # read as ground contact before it.
        n.create_subscription(String, 'landing/phase', lambda m, info: self._phase(m.data, self._sent_at(info)), 10)
        n.create_subscription(String, 'ardrone/state', lambda m: setattr(self, 'state', m.data), 10)
        n.create_subscription(Log, '/rosout', self._log, 100)
        n.create_subscription(Odometry, 'landing/odom', lambda m: self._odometry('odom', m), 10)
        n.create_subscription(Odometry, 'sim/ground_truth', lambda m: self._odometry('truth', m), 10)
        n.create_subscription(PoseStamped, 'aruco_pose/pose', self._vision, 10)
        n.create_subscription(Empty, 'ardrone/land', lambda _, info: self.series['land'].append(self._sent_at(info)),
                              10)
        n.create_subscription(Twist, 'cmd_vel', lambda m, info: self.series['cmd'].append(
            Command(self._sent_at(info), m.linear.x, m.linear.y, m.linear.z, m.angular.z)), 10)
        self.start_client = n.create_client(Trigger, 'landing/start')
        self.land_pub = n.create_publisher(Empty, 'ardrone/land', 10)
        self.t0 = None if self._sim_time else time.monotonic()

    def now(self) -> float:
        """Seconds since this monitor started: of the run's clock (from its first /clock on), else monotonic."""
        if not self._sim_time:
            return time.monotonic() - self.t0
        t = self.node.get_clock().now().nanoseconds * 1e-9
        if self.t0 is None and t > 0.0:
            self.t0 = t
        return 0.0 if self.t0 is None else t - self.t0

    def _phase(self, phase: str, t: float) -> None:
        if not self.series['phase'] or self.series['phase'][-1].phase != phase:
            self.series['phase'].append(PhaseChange(t, phase))

    def _log(self, msg: Log) -> None:
        """The controller's phase changes and dropouts, with their reasons, from its log."""
        if msg.name == 'landing_controller' and msg.msg.startswith(EVENT_PREFIXES):
            t = self.now() - (self.node.get_clock().now() - Time.from_msg(msg.stamp)).nanoseconds * 1e-9
            self.series['events'].append(Event(t, msg.msg))

    def _vision(self, msg: PoseStamped) -> None:
        """Recorded at the image's capture time, not its (75-200 ms later) arrival."""
        t = self._at_stamp(msg.header)
        if t is not None:
            p = msg.pose.position
            self.series['vision'].append(Fix(t, p.x, p.y, p.z))

    def _odometry(self, key: str, msg: Odometry) -> None:
        """Position, then yaw, body velocity (x, y) and the position sigma (x), for the report; at the message's
        stamp (as evaluate has it), not its arrival, which a busy machine delays."""
        t = self._at_stamp(msg.header)
        if t is not None:
            self.series[key].append(odometry_row(t, msg))

    def _at_stamp(self, header) -> float | None:
        """A message's stamp on this monitor's time axis (now, less how old the message is); None before this
        monitor has heard the run's clock."""
        now = self.now()
        if self._sim_time and self.t0 is None:
            return None
        return now - (self.node.get_clock().now() - Time.from_msg(header.stamp)).nanoseconds * 1e-9

    def _sent_at(self, info: dict) -> float:
        """When a message was published (its DDS source timestamp, this machine's clock), on this monitor's axis."""
        return self.now() - (time.time_ns() - info['source_timestamp']) * 1e-9 * self.rate

    def wait_for_truth(self, after: float, seconds: float = 3.0) -> None:
        """Spin until the simulator's truth is in up to `after` (so the landing error is where the drone was then,
        not where a late message last put it), at most `seconds`; at once without a simulator."""
        end = time.monotonic() + seconds
        while self.series['truth'] and self.series['truth'][-1].t < after and time.monotonic() < end:
            self.spin(0.05)

    @property
    def phase(self):
        """The controller's phase last heard, or None."""
        return self.series['phase'][-1].phase if self.series['phase'] else None

    def spin(self, seconds: float) -> None:
        """Handle messages for seconds."""
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            rclpy.spin_once(self.node, timeout_sec=max(0.0, end - time.monotonic()))


def main(argv=None, stop: threading.Event | None = None) -> int:
    """land: Ctrl-C or SIGTERM (stop, taken by the entry point before the imports) end any mode with 130."""
    stop = stop or stop_on_signals()
    args = parse_args(argv)
    mode = 'offline' if args.offline else 'replay' if args.replay else 'lockstep' if args.lockstep else 'land'
    run_dir = Path(args.runs_dir) / datetime.now().strftime(f'{mode}-%Y%m%d-%H%M%S-%f')
    real = args.drone_ip is not None
    if args.replay:
        return _replay(args, run_dir, stop)
    if args.lockstep:
        return _lockstep(args, run_dir, stop)
    try:
        params = args.params_file or str(_share('landing_bringup', 'config', 'landing.yaml'))
        argv_of = _commands(args, params, real)
    except (FileNotFoundError, ValueError) as exc:
        print(f'land: {exc}', file=sys.stderr)
        return 2
    claim = _claim_domain(args)
    if claim is None:
        return 2
    if stop.is_set():
        return _interrupted_early()
    env = graph_environment(claim.domain_id, localhost=not real)
    join_graph(env)
    children = ProcessGroup(run_dir)
    if args.record:
        children.start('record', [executable('landing_bag', 'record'), str(run_dir / 'bag'), '--storage',
                                  args.storage, '--exclude', *RECORD_EXCLUDE, *_sim_time(args, [])], env)
    for label, command in argv_of.items():
        children.start(label, command, env)
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    monitor = Monitor(args.real_time_factor)
    try:
        code, outcome = _fly(args, monitor, children, stop, real)
    finally:
        if real and monitor.phase not in ('landed', None) and (stop.is_set() or monitor.phase != 'landed'):
            for _ in range(5):  # a real drone in the air: ask it to land before anything stops
                monitor.land_pub.publish(Empty())
                monitor.spin(0.1)
        children.stop()
    summary = _report(monitor.series, outcome, code, args, run_dir)
    _print_outcome(outcome, summary, run_dir)
    rclpy.try_shutdown()
    return code


def _interrupted_early() -> int:
    print('\ninterrupted', flush=True)
    return 130


def _print_outcome(outcome: str, summary: dict, run_dir: Path) -> None:
    error = summary['landing_error_m']
    print(f"\n{outcome}" + ('' if error is None else f": {100 * error:.1f} cm from the pad centre in "
                                                      f"{summary['time_s']} s") + f"\nrun folder: {run_dir}")


def _lockstep(args, run_dir: Path, stop: threading.Event) -> int:
    from .lockstep import Lockstep
    scenario = args.scenario or str(_share('ardrone_sim', 'sim', 'indoor.yaml'))
    params = args.params_file or str(_share('landing_bringup', 'config', 'landing.yaml'))
    try:
        run = Lockstep(scenario, params)
    except (ValueError, OSError) as exc:  # a bad scenario or parameter (ScenarioError, ParameterError), a file
        print(f'land: {exc}', file=sys.stderr)
        return 2
    started = time.perf_counter()
    progress = None if args.quiet else lambda t, phase, where: print(f'{t:5.1f} s {phase:10}{where}', flush=True)
    try:
        # One process computing: a signal interrupts the computation, at a step of the cores, not a callback.
        _interrupt_on_signals(stop)
        result = run.run(args.timeout, progress)
    except KeyboardInterrupt:
        result = run.result('interrupted', 130)
    except Exception as exc:  # noqa: BLE001 - a fault of one of the cores: the run folder says what happened
        traceback.print_exc()
        result = run.result(f'a core failed at {run.t:.2f} s: {type(exc).__name__}: {exc}', 3)
    wall = time.perf_counter() - started
    summary = _report(result.series, result.outcome, result.code, args, run_dir,
                      {'counters': result.counters, 'simulated_s': round(run.t, 3), 'wall_s': round(wall, 3)})
    _print_outcome(result.outcome, summary, run_dir)
    print(f'{run.t:.1f} s of simulated time in {wall:.1f} s ({run.t / wall:.1f}x real time)')
    return result.code


def _interrupt_on_signals(stop: threading.Event) -> None:
    """From now on SIGINT and SIGTERM raise KeyboardInterrupt; at once if one came already."""
    signal.signal(signal.SIGINT, signal.default_int_handler)
    signal.signal(signal.SIGTERM, signal.default_int_handler)
    if stop.is_set():
        raise KeyboardInterrupt


def _replay(args, run_dir: Path, stop: threading.Event) -> int:
    try:
        params = args.params_file or str(_share('landing_bringup', 'config', 'landing.yaml'))
        pad = args.pad_file or str(_share('ardrone_sim', 'pads', 'paper_130mm.yaml'))
    except (FileNotFoundError, ValueError) as exc:
        print(f'land: {exc}', file=sys.stderr)
        return 2
    if args.offline:
        try:
            _interrupt_on_signals(stop)
            return replay.run_offline(args, params, pad, run_dir)
        except KeyboardInterrupt:
            return _interrupted_early()
    claim = _claim_domain(args)
    if claim is None:
        return 2
    if stop.is_set():
        return _interrupted_early()
    return replay.run(args, params, pad, run_dir, graph_environment(claim.domain_id), stop)


def _environment_domain() -> int | None:
    value = os.environ.get('ROS_DOMAIN_ID', '').strip()
    return int(value) if value.isdigit() else None


def _claim_domain(args) -> domains.Claim | None:
    """This run's domain (held until the process exits), printed so that another shell can join; None (and why,
    on stderr) when the one asked for is taken."""
    try:
        claim = domains.claim(args.domain_id)
    except domains.DomainInUse as exc:
        print(f'land: {exc}', file=sys.stderr)
        return None
    args.domain_id = claim.domain_id
    print(f'land: ROS domain {claim.domain_id} (to watch from another shell: export ROS_DOMAIN_ID={claim.domain_id})',
          flush=True)
    return claim


def _sim_time(args, ros: list[str]) -> list[str]:
    """The ROS arguments ros, and use_sim_time when the simulator owns the clock."""
    if args.real_time_factor is None:
        return ros
    return (ros or ['--ros-args']) + ['-p', 'use_sim_time:=true']


def _commands(args, params: str, real: bool) -> dict[str, list[str]]:
    ros = _sim_time(args, ['--ros-args', '--params-file', params])
    commands = {}
    if real:
        driver = ['-p', f'drone_ip:={args.drone_ip}']
        pad = None
    else:
        from ardrone_sim.build import scenario_pad
        from ardrone_sim.scenario import load_scenario
        scenario_path = args.scenario or str(_share('ardrone_sim', 'sim', 'indoor.yaml'))
        scenario = load_scenario(scenario_path)
        at, nav, video, local = free_ports(4)
        commands['sim'] = [executable('ardrone_sim', 'ardrone_sim_node'), '--ros-args', '-p',
                           f'scenario:={scenario_path}', '-p', f'at_port:={at}', '-p', f'navdata_port:={nav}',
                           '-p', f'video_port:={video}']
        if args.real_time_factor is not None:
            commands['sim'] += ['-p', 'publish_clock:=true', '-p', f'real_time_factor:={args.real_time_factor}']
        driver = ['-p', 'drone_ip:=127.0.0.1', '-p', f'at_port:={at}', '-p', f'navdata_port:={nav}',
                  '-p', f'video_port:={video}', '-p', f'navdata_local_port:={local}']
        pad = scenario_pad(scenario)
    # One commander: the driver obeys the controller started here, and no stray cmd_vel on the domain.
    commands['driver'] = [executable('ardrone_driver', 'ardrone_driver'), *ros, *driver, '-p', 'commander_only:=true']
    commands['aruco_pose'] = [executable('aruco_pose', 'aruco_pose_node'), *ros] + (
        ['-p', f'pad_file:={pad}'] if pad else [])
    commands['landing_ekf'] = [executable('landing_ekf', 'landing_ekf_node'), *ros]
    commands['landing_controller'] = [executable('landing_controller', 'landing_controller_node'), *ros]
    return commands


def _fly(args, monitor: Monitor, children: ProcessGroup, interrupted: threading.Event,
         real: bool) -> tuple[int, str]:
    deadline = time.monotonic() + 40.0
    while not (monitor.start_client.service_is_ready() and monitor.state not in (None, 'disconnected', 'bootstrap')):
        if children.dead():
            return 3, _died(children)
        if interrupted.is_set():
            return 130, 'interrupted'
        if time.monotonic() > deadline:
            return 2, f'the graph did not come up in 40 s (drone state: {monitor.state})'
        monitor.spin(0.1)
    monitor.spin(1.0)  # the filter and the controller see their first messages
    future = monitor.start_client.call_async(Trigger.Request())
    while not future.done():
        monitor.spin(0.05)
    if not future.result().success:
        return 1, f'landing/start refused: {future.result().message}'
    started = monitor.now()
    last_print = 0.0
    while True:
        monitor.spin(0.05)
        if children.dead():
            return 3, _died(children)
        if interrupted.is_set():
            return 130, 'interrupted'
        if monitor.phase == 'landed':
            monitor.wait_for_truth(after=monitor.series['phase'][-1][0])
            return 0, 'landed'
        if monitor.phase == 'aborted':
            return 1, 'aborted'
        if monitor.now() - started > args.timeout:
            return 1, f'timed out after {args.timeout:.0f} s'
        if not args.quiet and monitor.now() - last_print > 0.5:
            last_print = monitor.now()
            print(_progress(monitor, started), flush=True)


def _progress(monitor: Monitor, started: float) -> str:
    source = monitor.series['truth'] or monitor.series['odom']
    where = ''
    if source:
        at = source[-1]
        where = f' {math.hypot(at.x, at.y):5.2f} m from the pad at {at.z:4.2f} m'
    return f'{monitor.now() - started:5.1f} s {monitor.phase or "-":10}{where}'


def _died(children: ProcessGroup) -> str:
    lines = [f'{label} exited with code {code}: {children.log_tail(label, 3)}' for label, code in
             children.dead().items()]
    return 'a node died: ' + '; '.join(lines)


UNSAFE_RADIUS = 0.25  # m: touching down farther than this from the pad centre misses a pad of the paper's size
GROUND = 0.06         # m: base_link this low is the skids on the ground


def unsafe_events(s: dict, landing_error: float | None, geofence: float = 5.0) -> list[str]:
    """What the ground truth shows went dangerously: ground contact before the land command, touching down off the
    pad, leaving the geofence, an emergency."""
    s = typed(s)
    truth = s['truth']
    events = []
    if not truth:
        return events
    # The first land command; a series without them (an older report, a bag) counts from the touchdown phase.
    ended = next((c.t for c in s['phase'] if c.phase in ('landed', 'aborted')), math.inf)
    land_at = min([ended, *s['land']]) if s.get('land') else next(
        (c.t for c in s['phase'] if c.phase in ('touchdown', 'landed', 'aborted')), math.inf)
    airborne = next((r.t for r in truth if r.z > 0.2), None)
    if airborne is not None and any(airborne < r.t < land_at and r.z < GROUND for r in truth):
        events.append('touched the ground before the land command')
    if landing_error is not None and landing_error > UNSAFE_RADIUS:
        events.append(f'touched down {landing_error:.2f} m from the pad centre')
    farthest = max(math.hypot(r.x, r.y) for r in truth)
    if farthest > geofence:
        events.append(f'flew {farthest:.1f} m from the pad')
    if any(r.emergency for r in truth):
        events.append('the drone went into emergency')
    return events


def _report(s: dict, outcome: str, code: int, args, run_dir: Path, extra: dict | None = None) -> dict:
    """report.json (the summary, the series, the arguments, and extra) and the plots; returns the summary."""
    phases = s['phase']
    start = next((t for t, p in phases if p not in ('idle',)), None)
    end = next((t for t, p in phases if p == 'landed'), None)
    error = touchdown = None
    if code == 0 and s['truth'] and end is not None:  # where the drone was when the controller declared it landed
        at = min(s['truth'], key=lambda r: abs(r.t - end))
        error, touchdown = math.hypot(at.x, at.y), [round(at.x, 4), round(at.y, 4)]
    summary = {'outcome': outcome, 'exit_code': code,
               'landing_error_m': None if error is None else round(error, 4), 'touchdown_m': touchdown,
               'unsafe': unsafe_events(s, error),
               'time_s': None if start is None or end is None else round(end - start, 2),
               'phases': [(round(t, 2), p) for t, p in phases],
               'events': [(round(t, 2), e) for t, e in s.get('events', [])]}
    run_dir.mkdir(parents=True, exist_ok=True)
    report = {'summary': summary, 'series': s, 'arguments': vars(args), **(extra or {})}
    (run_dir / 'report.json').write_text(json.dumps(report, default=str))
    if not args.no_plots:
        write_plots(s, run_dir)
    return summary


if __name__ == '__main__':
    sys.exit(main())
