"""The orchestrator: starts the landing graph as separate processes (the simulated drone when no --drone-ip is given,
the driver, aruco_pose, landing_ekf, landing_controller) with config/landing.yaml, a ROS domain of its own (a free
one, or the one asked for if no other landing graph uses it: domains.py), discovery kept to this machine (to the
subnet with a real drone) and config/fastdds.xml; waits until each is up; starts the landing; shows the phase and
the distance to the pad; stops everything at the end, on Ctrl-C, or when a node dies. Every run writes a folder:
report.json, plots and the logs, and with --record a rosbag2 bag of every topic. --replay BAG plays a recorded bag
into aruco_pose and landing_ekf instead, and --replay BAG --offline runs it through their cores in this process
(replay.py). --lockstep flies the simulated landing in this process on a simulated clock, through every node's core
(lockstep.py): the same landing on every run, under any load, faster than real time.

Whatever ends a flight (an abort, a time-out, a node that died, Ctrl-C), land does not exit while the drone may be
in the air: it asks the controller to abort and the driver to land, again and again, until the driver's navdata says
landed, for --land-wait seconds at most (a link that is down comes back; the driver sends the land command with every
AT tick), printing what it is doing; if it never hears that, it says so plainly and exits 4. A second Ctrl-C exits at
once (with that warning, if the drone was not seen landed).

Before a real take-off (--drone-ip; --preflight on the simulated drone) it checks the drone (preflight.py): the
battery, landed and level, flat trim, navdata at full rate, the link's loss and round trip, each camera streaming at
its calibration's size; a failed check refuses the take-off, unless --skip-check names it. --preflight-only (the
`preflight` command) starts only the driver (and the simulated drone) and runs the checks.

Exit codes: 0 landed (or replayed, or every preflight check passed), 1 aborted or timed out (and landed in place), 2
could not start (the domain in use, too), 3 a node died, 4 the drone may still be flying (its landing was never
confirmed), 5 the preflight refused the take-off, 130 interrupted.
"""
from __future__ import annotations

import argparse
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
from landing_common.signals import stop_on_signals
from rclpy.signals import SignalHandlerOptions
from std_msgs.msg import Empty
from std_srvs.srv import Trigger

from . import domains, replay
from .carrier import carrier_arguments, configured_pad, geofence_arguments
from .monitor import Monitor
from .preflight import CHECKS, Limits, evaluate, verdict
from .preflight_run import Preflight
from .run_report import report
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
    'landing_ekf': {name: "the pad's carrier (its YAML's carrier block)"
                    for name in ('pad_max_speed', 'pad_max_turn_rate', 'pad_max_accel')},
    'landing_controller': {'geofence': "the file's, widened by the pad's carrier's range"},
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
    parser.add_argument('--domain-id', type=int, default=None,
                        help='ROS domain of the graph (default: $ROS_DOMAIN_ID, else a free one); refused when it '
                             'already has a landing graph, unless it is only scripts/env.sh\'s default (42), which '
                             'gives way to a free one')
    parser.add_argument('--land-wait', type=float, default=60.0,
                        help='after an abort, a time-out or Ctrl-C: how long to keep asking the drone to land until '
                             'it says it has (default 60 s; the firmware hovers while the link is down)')
    parser.add_argument('--preflight', action='store_true',
                        help='check the drone before the take-off on the simulated drone too (always with --drone-ip)')
    parser.add_argument('--preflight-only', action='store_true',
                        help='start only the driver (and the simulated drone), run the preflight checks, stop')
    parser.add_argument('--skip-check', action='append', default=[], choices=[*CHECKS, 'all'], metavar='NAME',
                        help=f'a preflight check to skip (repeatable; all: every one): {", ".join(CHECKS)}')
    parser.add_argument('--min-battery', type=float, default=Limits.battery_min,
                        help=f'preflight: the least battery charge to take off with (default {Limits.battery_min})')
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
    args.domain_yields = args.domain_id is None and _default_domain(_environment_domain())
    if args.domain_id is None:
        args.domain_id = _environment_domain()
    if args.lockstep and (args.drone_ip or args.replay or args.record):
        parser.error('--lockstep flies the simulator in this process: no --drone-ip, --replay or --record')
    if args.real_time_factor is not None and (args.drone_ip or args.replay or args.lockstep
                                              or not 0.05 <= args.real_time_factor <= 20.0):
        parser.error('--real-time-factor: 0.05-20, for a simulated run through the graph (not with --drone-ip, '
                     '--replay or --lockstep)')
    if args.domain_id is not None and not 0 <= args.domain_id <= domains.MAX_DOMAIN:
        parser.error(f'--domain-id {args.domain_id}: a ROS domain id is 0-{domains.MAX_DOMAIN} '
                     '(Fast DDS has no ports above)')
    if (args.preflight or args.preflight_only) and (args.replay or args.lockstep):
        parser.error('--preflight checks a drone through its driver: not with --replay or --lockstep')
    if not 0.0 <= args.min_battery <= 1.0:
        parser.error('--min-battery is a fraction, 0-1')
    if args.land_wait < 0:
        parser.error('--land-wait must be >= 0')
    if args.rate <= 0 or args.start < 0:
        parser.error('--rate must be > 0 and --start >= 0')
    if args.replay and args.drone_ip:
        parser.error('--replay and --drone-ip exclude each other')
    if args.offline and (not args.replay or args.topics):
        parser.error('--offline needs --replay BAG and replays the sensor inputs (no --topics)')
    return args


def main(argv=None, stop: threading.Event | None = None) -> int:
    """land: Ctrl-C or SIGTERM (stop, taken by the entry point before the imports) end any mode with 130."""
    stop = stop or stop_on_signals()
    args = parse_args(argv)
    mode = ('offline' if args.offline else 'replay' if args.replay else 'lockstep' if args.lockstep
            else 'preflight' if args.preflight_only else 'land')
    run_dir = Path(args.runs_dir) / datetime.now().strftime(f'{mode}-%Y%m%d-%H%M%S-%f')
    real = args.drone_ip is not None
    if args.replay:
        return _replay(args, run_dir, stop)
    if args.lockstep:
        return _lockstep(args, run_dir, stop)
    try:
        params = args.params_file or str(_share('landing_bringup', 'config', 'landing.yaml'))
        argv_of = _commands(args, params, real)
        if args.preflight_only:
            argv_of = {label: command for label, command in argv_of.items() if label in ('sim', 'driver')}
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
    if args.preflight_only:
        try:
            return _preflight_only(monitor, children, stop, args)
        finally:
            children.stop()
            rclpy.try_shutdown()
    try:
        code, outcome = _fly(args, monitor, children, stop, real)
        if code != 0:
            code, outcome = _bring_down(args, monitor, children, code, outcome)
    finally:
        children.stop()
    summary = report(monitor.series, outcome, code, args, run_dir, pad_file=_given_pad(argv_of, params))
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
    summary = report(result.series, result.outcome, result.code, args, run_dir,
                      {'counters': result.counters, 'simulated_s': round(run.t, 3), 'wall_s': round(wall, 3)},
                      pad_file=run.pad)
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


def _default_domain(domain_id: int | None) -> bool:
    """Whether domain_id is only scripts/env.sh's default (the shell had none), not a domain the user chose."""
    return domain_id is not None and os.environ.get('LANDING_DEFAULT_DOMAIN') == str(domain_id)


def _claim_domain(args) -> domains.Claim | None:
    """This run's domain (held until the process exits), printed so that another shell can join; None (and why,
    on stderr) when the one asked for is taken."""
    try:
        claim = domains.claim(args.domain_id, yielding=args.domain_yields)
    except domains.DomainInUse as exc:
        print(f'land: {exc}', file=sys.stderr)
        return None
    if claim.passed_over:
        print(f'land: ROS domain {args.domain_id}, the default, is in use ({claim.passed_over}): taking a free one',
              flush=True)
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
    commands['landing_ekf'] = [executable('landing_ekf', 'landing_ekf_node'), *ros,
                               *carrier_arguments(pad or configured_pad(params))]
    commands['landing_controller'] = [executable('landing_controller', 'landing_controller_node'), *ros,
                                      *geofence_arguments(pad or configured_pad(params), params)]
    return commands


def _given_pad(commands: dict[str, list[str]], params: str) -> str | None:
    """The pad file aruco_pose was given: on its command line, else in the parameters file (None: its default)."""
    given = [a.split(':=', 1)[1] for a in commands['aruco_pose'] if a.startswith('pad_file:=')]
    return given[-1] if given else configured_pad(params)


def _wait_for_graph(monitor: Monitor, children: ProcessGroup, interrupted: threading.Event,
                    controller: bool = True) -> tuple[int, str] | None:
    """Until the driver hears the drone (and the controller is up); (code, outcome) when that cannot be."""
    deadline = time.monotonic() + 40.0
    while not ((monitor.start_client.service_is_ready() or not controller)
               and monitor.state not in (None, 'disconnected', 'bootstrap')):
        if children.dead():
            return 3, _died(children)
        if interrupted.is_set():
            return 130, 'interrupted'
        if time.monotonic() > deadline:
            return 2, f'the graph did not come up in 40 s (drone state: {monitor.state})'
        monitor.spin(0.1)
    return None


def _preflight(args, monitor: Monitor) -> tuple[bool, list[str]]:
    """The preflight checks, printed one per line; whether the take-off may go ahead, and the checks failed."""
    print('preflight: checking the drone (about 10 s)', flush=True)
    observed = Preflight(monitor.node).run()
    checks = evaluate(observed, Limits(battery_min=args.min_battery))
    skipped = set(CHECKS) if 'all' in args.skip_check else set(args.skip_check)
    ok, lines = verdict(checks, skipped)
    print('\n'.join(lines), flush=True)
    return ok, [c.name for c in checks if not c.passed and c.name not in skipped]


def _preflight_only(monitor: Monitor, children: ProcessGroup, interrupted: threading.Event, args) -> int:
    """The preflight command: 0 when every check passed, 5 when one failed."""
    trouble = _wait_for_graph(monitor, children, interrupted, controller=False)
    if trouble is not None:
        print(f'preflight: {trouble[1]}', flush=True)
        return trouble[0]
    ok, failed = _preflight(args, monitor)
    print('preflight: ready to take off' if ok else f'preflight: not ready ({", ".join(failed)} failed)', flush=True)
    return 0 if ok else 5


def _fly(args, monitor: Monitor, children: ProcessGroup, interrupted: threading.Event,
         real: bool) -> tuple[int, str]:
    trouble = _wait_for_graph(monitor, children, interrupted)
    if trouble is not None:
        return trouble
    monitor.spin(1.0)  # the filter and the controller see their first messages
    if real or args.preflight:
        ok, failed = _preflight(args, monitor)
        if not ok:
            return 5, (f'the preflight refused the take-off ({", ".join(failed)} failed; --skip-check NAME to fly '
                       'anyway)')
    future = monitor.start_client.call_async(Trigger.Request())
    while not future.done():
        monitor.spin(0.05)
    if not future.result().success:
        return 1, f'landing/start refused: {future.result().message}'
    monitor.started = True
    started = monitor.now()
    last_print = 0.0
    while True:
        monitor.spin(0.05)
        if children.dead():
            return 3, _died(children)
        if interrupted.is_set():
            return 130, 'interrupted'
        if monitor.phase == 'landed':
            monitor.wait_for_truth(after=monitor.series['phase'][-1][0], seconds=10.0)
            return 0, 'landed'
        if monitor.phase == 'aborted':
            return 1, 'aborted'
        if monitor.now() - started > args.timeout:
            return 1, f'timed out after {args.timeout:.0f} s'
        if not args.quiet and monitor.now() - last_print > 0.5:
            last_print = monitor.now()
            print(_progress(monitor, started), flush=True)


def _bring_down(args, monitor: Monitor, children: ProcessGroup, code: int, outcome: str) -> tuple[int, str]:
    """After a flight that did not end landed: abort the landing and send the land command every half second
    until the driver says the drone has landed, at most --land-wait s; (code, outcome), code 4 when that was never
    heard. A second Ctrl-C or SIGTERM gives up at once."""
    if not _may_fly(monitor, children):
        return code, outcome
    again = threading.Event()
    for number in (signal.SIGINT, signal.SIGTERM):
        signal.signal(number, lambda *_: again.set())
    if monitor.abort_client.service_is_ready():
        monitor.abort_client.call_async(Trigger.Request())
    print(f'land: {outcome}; landing the drone where it is (Ctrl-C again to stop waiting)', flush=True)
    began = last_print = time.monotonic()
    while time.monotonic() - began <= args.land_wait:
        state = monitor.state_now()
        if state == 'landed' or not _may_fly(monitor, children):
            return code, outcome + ('' if code == 130 else ', then landed in place')
        if again.is_set():
            break
        if 'driver' in children.dead():
            print('land: the driver died: nothing can send the land command', flush=True)
            break
        monitor.land_pub.publish(Empty())
        if time.monotonic() - last_print >= 5.0:
            last_print = time.monotonic()
            print(f'land: {last_print - began:4.0f} s: the drone says {state or "nothing (no navdata)"}; '
                  'sending land', flush=True)
        monitor.spin(0.5)
    seen = monitor.state_now() or 'nothing'
    print(f'land: the drone was never seen landed (it says {seen}): THE DRONE MAY STILL BE FLYING', flush=True)
    return (130 if code == 130 else 4), f'{outcome}; the drone may still be flying'


def _may_fly(monitor: Monitor, children: ProcessGroup) -> bool:
    """Whether the drone may be in the air: a landing was started and the drone is not heard landed, unless it
    is the simulated one and that has exited."""
    if 'sim' in children.children and 'sim' in children.dead():
        return False
    return monitor.started and monitor.state_now() != 'landed'


def _progress(monitor: Monitor, started: float) -> str:
    source = monitor.series['truth'] or monitor.series['odom']
    where = ''
    if source:
        at = source[-1]
        where = f' {math.hypot(at.x, at.y):5.2f} m from the pad at {at.z:4.2f} m'
    if monitor.state == 'disconnected':
        where += '  (link lost: no navdata, the drone hovers by itself)'
    return f'{monitor.now() - started:5.1f} s {monitor.phase or "-":10}{where}'


def _died(children: ProcessGroup) -> str:
    lines = [f'{label} exited with code {code}: {children.log_tail(label, 3)}' for label, code in
             children.dead().items()]
    return 'a node died: ' + '; '.join(lines)


if __name__ == '__main__':
    sys.exit(main())
