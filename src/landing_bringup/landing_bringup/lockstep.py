"""A simulated landing in lockstep, in one process, on a simulated clock: the emulated drone of a scenario
(ardrone_sim: motion model, room, sensor faults, cameras rendering the pad, libx264), the driver's own cores
(its AT command logic, navdata decoder, PaVE framer and H.264 decoder, its messages), aruco_pose's and
landing_ekf's cores (offline.Cores, as a replay runs them) and the landing controller's. Each step is taken in
simulated time order and waits for nothing: no sockets, no DDS, no wall clock. The same scenario, seed and
parameters give the same landing on every run and under any load, and it runs as fast as the CPU allows.

What it leaves out of the live graph, on purpose: the processing time of each node (an image is analysed and its
fix fused the moment it arrives, 75-200 ms after capture as the scenario's latency says) and the transport (DDS,
loopback UDP and TCP). The live graph (`land`) stays the check of those."""
from __future__ import annotations

import itertools
import math
import multiprocessing
from concurrent.futures import Future, ProcessPoolExecutor, ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np
from ament_index_python.packages import get_package_share_directory
from ardrone_driver import conversions
from ardrone_driver.at_commands import pack, session_ids
from ardrone_driver.camera_switch import CameraSwitch
from ardrone_driver.control import Controller
from ardrone_driver.drone import Drone
from ardrone_driver.messages import Variances, camera_info_for_image, sensor_messages
from ardrone_driver.navdata import NavdataError, Sequencer, decode
from ardrone_driver.parameters import initial_configs
from ardrone_driver.parameters import parameter_specs as driver_specs
from ardrone_driver.video import CaptureClock, PaveFramer, VideoDecoder
from ardrone_sim.build import carrier_message, emulator_from_scenario, pad_message, scenario_pad, truth_message
from ardrone_sim.emulator import DroneEmulator
from ardrone_sim.video_source import Shot
from ardrone_sim.scenario import load_scenario
from builtin_interfaces.msg import Time
from landing_bag.evaluation import odometry_row
from landing_bag.series import Command, Event, PhaseChange
from landing_controller.parameters import controller_config
from landing_controller.parameters import parameter_specs as controller_specs
from landing_controller.phases import Action, LandingController
from landing_controller.readings import (altitude_of, estimate_from_odometry, flow_of, heading_of, pad_motion_of,
                                         with_pad)
from landing_ekf.inputs import odometry_message
from landing_ekf.inputs import pad_message as pad_estimate_message
from sensor_msgs.msg import Image

from .carrier import geofence_parameters
from .offline import CAMERA_INFO, IMAGES, Cores, node_parameters

PHYSICS_RATE = 200.0   # Hz, the emulator's
LINK_TICK = 0.03       # s, the driver's AT command period
TRUTH_PERIOD = 0.02    # s, as the simulator node publishes sim/ground_truth
START_AFTER = 1.0      # s after the drone's state is known, as land waits for the filter's first messages
LAND_WAIT = 60.0       # s of land commands after an abort or a time-out, as land's --land-wait
LAND_REPEAT = 0.5      # s between them, as land sends them
PROGRESS_PERIOD = 0.5  # s


@dataclass
class Result:
    """How the landing went: land's outcome words and exit code, the series of its report (times in s of simulated
    time), and the counters of each part."""
    outcome: str
    code: int
    series: dict
    counters: dict = field(default_factory=dict)


def _stamp(t: float) -> Time:
    ns = int(round(t * 1e9))
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


class Lockstep:
    """One landing of a scenario with the nodes' parameters (a `ros__parameters` YAML), as land would fly it."""

    def __init__(self, scenario: str | Path, params_file: str | Path):
        pad = scenario_pad(load_scenario(scenario))
        self.pad = pad  # the pad file flown to (the report draws it)
        self.t = 0.0
        self.emulator = emulator_from_scenario(scenario)
        self.emulator.clock = lambda: self.t
        self.emulator.last_command_time = 0.0
        p = self.driver = node_parameters(params_file, 'ardrone_driver', driver_specs())
        ids = session_ids()
        controller = Controller(ids, p['command_timeout'], p['navdata_timeout'],
                                initial_configs=initial_configs(p, ids))
        self.drone = Drone(controller, CameraSwitch('front', p['switch_settle']))
        self.link = self.drone.controller  # its AT ticks and navdata, as DroneLink's threads drive them
        self.variances = Variances(p['orientation_variance'], p['angular_velocity_variance'],
                                   p['linear_acceleration_variance'])
        driver_share = Path(get_package_share_directory('ardrone_driver'))
        self.calibrations = {'front': p['front_calibration'] or str(driver_share / 'camera' / 'ardrone_front.yaml'),
                             'bottom': p['bottom_calibration'] or str(driver_share / 'camera' / 'ardrone_bottom.yaml')}
        self.navdata_sequence = Sequencer()
        self.framer, self.decoder = PaveFramer(), VideoDecoder()
        self.capture_clock = CaptureClock(p['video_min_latency'])
        self.cores = Cores(params_file, pad)
        c = node_parameters(params_file, 'landing_controller', controller_specs())
        c.update(geofence_parameters(pad, c['geofence']))
        self.controller = LandingController(controller_config(c))
        self.control_period = 1.0 / c['rate']
        self.ekf_period = 1.0 / self.cores.rate
        self.readings = {'estimate': None, 'state': None, 'battery': None, 'altitude': None, 'flow': None,
                         'heading': None, 'imu_at': None}
        self.series = {'phase': [], 'odom': [], 'vision': [], 'truth': [], 'pad': [], 'cmd': [], 'land': [],
                       'events': [], 'vision_delay': []}
        self.counters = {'navdata': 0, 'navdata_thinned': 0, 'navdata_rejected': 0, 'frames': 0,
                         'frames_dropped_switching': 0}
        self._video: list[tuple[float, Future]] = []  # (arrival time, its PaVE frames), in capture order
        self._last_sensors = -1e9
        self._infos: dict = {}
        self._carrier_rng, self._truths = np.random.default_rng([self.emulator.config.seed, 7]), 0

    def run(self, timeout: float = 150.0, progress: Callable[[float, str, str], None] | None = None) -> Result:
        """Fly until the controller says landed, or, after an abort or timeout s after landing/start, until the drone
        is brought down (the land command every LAND_REPEAT s, at most LAND_WAIT s, as land does); progress(seconds
        since the start, phase, where the drone is) twice a simulated second. The camera's frames are rendered and
        encoded on a second core while the drone flies on to their arrival (the same frames in the same order:
        only the wait is shared)."""
        with _Camera(self.emulator) as camera:
            return self._run(timeout, camera, progress or (lambda *_: None))

    def _run(self, timeout: float, camera: _Camera, progress: Callable[[float, str, str], None]) -> Result:
        dt = 1.0 / PHYSICS_RATE
        frame_period = 1.0 / self.emulator.config.video_fps
        next_link = next_frame = next_control = next_ekf = next_truth = next_land = 0.0
        started = next_progress = None
        ending: tuple[str, float] | None = None  # (outcome, since when) of a flight being brought down
        for k in itertools.count(1):
            self.emulator.physics_step(dt)
            self.t = k * dt
            self._navdata()
            while self._video and self._video[0][0] <= self.t:
                for frame in camera.developed(self._video.pop(0)[1]):
                    self._frame(frame)
            if self.t >= next_frame:
                next_frame += frame_period
                latency, shot = self.emulator.shoot(frame_period)
                if shot is not None:
                    self._video.append((self.t + latency, camera.submit(shot)))
            if self.t >= next_ekf:
                next_ekf += self.ekf_period
                self._odometry()
            if self.t >= next_link:
                next_link += LINK_TICK
                for datagram in pack(self.link.tick(self.t)):
                    self.emulator.datagram(datagram)
            if self.t >= next_truth:
                next_truth += TRUTH_PERIOD
                self.series['truth'].append(odometry_row(self.t, truth_message(self.emulator, _stamp(self.t))))
                if self.emulator.config.pad_motion.moving:
                    self.series['pad'].append(odometry_row(self.t, pad_message(self.emulator, _stamp(self.t))))
                    self._carrier()
            if started is not None and self.t >= next_progress:
                next_progress += PROGRESS_PERIOD
                at = self.series['truth'][-1]
                where = f' {math.hypot(at.x, at.y):5.2f} m from the pad at {at.z:4.2f} m'
                progress(self.t - started, self.controller.phase, where)
            if started is None and self.readings['state'] not in (None, 'disconnected', 'bootstrap', 'unknown'):
                started = next_progress = self.t + START_AFTER
            if started is not None and self.controller.phase == 'idle' and self.t >= started:
                if not self.controller.start():
                    return self.result(f'landing/start refused: {self.controller.phase}', 1)
            if self.t >= next_control:
                next_control += self.control_period
                self._control()
            phase = self.controller.phase
            if phase == 'landed':
                return self.result('landed', 0)
            if ending is None and phase == 'aborted':
                ending = ('aborted', self.t)
            if ending is None and started is not None and self.t - started > timeout:
                self.controller.abort(f'timed out after {timeout:.0f} s')
                ending = (f'timed out after {timeout:.0f} s', self.t)
            if ending is not None:  # as land brings the drone down: the land command until it says landed
                if self.readings['state'] == 'landed':
                    return self.result(f'{ending[0]}, then landed in place', 1)
                if self.t - ending[1] > LAND_WAIT:
                    return self.result(f'{ending[0]}; the drone may still be flying', 4)
                if self.t >= next_land:
                    next_land = self.t + LAND_REPEAT
                    self.drone.land()
                    self.series['land'].append(self.t)

    # The driver's side ---------------------------------------------------------------------------------------------

    def _navdata(self) -> None:
        """A navdata packet, when one is due (full navdata: every physics step; demo: 15 Hz), as the driver takes it."""
        if not self.emulator.full_navdata() and int(round(self.t * PHYSICS_RATE)) % 13:
            return
        data = self.emulator.navdata_packet()
        if data is None:
            return
        try:
            packet = decode(data)
        except NavdataError:
            self.counters['navdata_rejected'] += 1
            return
        if not self.navdata_sequence.accept(packet):
            return
        self.link.on_navdata(packet, self.t)
        self.counters['navdata'] += 1
        rate = self.driver['navdata_rate']
        if rate <= 0.0 or self.t - self._last_sensors >= 0.98 / rate:
            self._last_sensors = self.t
            imu, velocity, sonar = sensor_messages(packet, _stamp(self.t), self.driver['base_frame'],
                                                   self.variances)
            for topic, msg in (('/ardrone/imu', imu), ('/ardrone/velocity', velocity), ('/ardrone/sonar', sonar)):
                if msg is not None:
                    self._vision(self.cores.handle(topic, msg, self.t))
            self.readings['heading'] = None if imu is None else heading_of(imu)
            if imu is not None:
                self.readings['imu_at'] = self.t
            self.readings['flow'] = None if velocity is None else flow_of(velocity)
            if sonar is not None:
                self.readings['altitude'] = altitude_of(sonar)
        else:
            self.counters['navdata_thinned'] += 1
        self.readings['battery'] = conversions.battery(packet)[0] or self.readings['battery']
        self.readings['state'] = conversions.state_name(packet)

    def _frame(self, data: bytes) -> None:
        """A PaVE frame arriving now: framed, decoded, labelled with its camera, stamped as the driver stamps it."""
        for frame in self.framer.feed(data):
            for picture in self.decoder.decode(frame):
                camera, changed = self.drone.camera_of(picture.stream_id, self.t, self.t)
                if camera is None:
                    self.counters['frames_dropped_switching'] += 1
                    continue
                if changed:
                    self.capture_clock.reset()
                self.counters['frames'] += 1
                stamp = _stamp(self.capture_clock.capture_ns(picture.timestamp_ms, int(round(self.t * 1e9))) * 1e-9)
                h, w = picture.image.shape[:2]
                info = self._info(camera, w, h)
                info.header.stamp = stamp
                image = Image(height=h, width=w, encoding='rgb8', is_bigendian=0, step=w * 3,
                              data=picture.image.tobytes())
                image.header.stamp, image.header.frame_id = stamp, info.header.frame_id
                self._vision(self.cores.handle(CAMERA_INFO, info, self.t))
                self._vision(self.cores.handle(IMAGES, image, self.t))

    def _info(self, camera: str, width: int, height: int):
        key = (camera, width, height)
        if key not in self._infos:
            self._infos[key] = camera_info_for_image(self.calibrations[camera], self.driver[f'{camera}_camera_frame'],
                                                     width, height)
        return self._infos[key]

    # The estimator, the filter and the controller -----------------------------------------------------------------

    def _vision(self, fixes: list[tuple]) -> None:
        self.series['vision'].extend(fixes)

    def _carrier(self) -> None:
        """carrier/odom, as the simulator node publishes it (every other truth), to a filter told to take it."""
        self._truths += 1
        if self.cores.carrier_topic == '/carrier/odom' and self._truths % 2 == 0:
            msg = carrier_message(self.emulator, _stamp(self.t), self._carrier_rng)
            self._vision(self.cores.handle(self.cores.carrier_topic, msg, self.t))

    def _odometry(self) -> None:
        cores = self.cores
        odom = cores.inputs.odometry(self.t, cores.attitude_variance, cores.attitude_max_age)
        if odom is None:
            return
        msg = odometry_message(odom, cores.inputs.angular, _stamp(self.t), cores.pad_frame, 'base_link')
        pad = pad_estimate_message(cores.inputs.pad(self.t), msg.header.stamp, 'odom', cores.pad_frame)
        self.readings['estimate'] = with_pad(estimate_from_odometry(msg), pad_motion_of(pad), 0.0)
        self.series['odom'].append(odometry_row(self.t, msg))
        delay, delays = cores.inputs.filter.vision_delay, self.series['vision_delay']
        if delay is not None and (not delays or self.t - delays[-1][0] >= 1.0):  # as landing_ekf publishes it, 1 Hz
            delays.append((round(self.t, 3), delay))

    def _control(self) -> None:
        r = self.readings
        state = r['state'] if self.drone.connected else 'disconnected'  # as the driver's ardrone/state says
        age = None if r['imu_at'] is None else self.t - r['imu_at']
        decision = self.controller.step(self.t, r['estimate'], state, r['battery'], r['altitude'], r['flow'],
                                        r['heading'], age)
        for action in decision.actions:
            if action is Action.TAKEOFF:
                self.drone.takeoff()
            elif action is Action.LAND:
                self.drone.land()
                self.series['land'].append(self.t)
            elif action in (Action.CAMERA_FRONT, Action.CAMERA_BOTTOM):
                bottom = action is Action.CAMERA_BOTTOM
                self.drone.switch_camera('bottom' if bottom else 'front')
        c = decision.command
        self.drone.command(conversions.pcmd_from_twist(c.forward, c.left, c.up, 0.0, 0.0, c.turn_left), self.t)
        self.series['cmd'].append(Command(self.t, c.forward, c.left, c.up, c.turn_left))
        self.series['events'] += [Event(self.t, event) for event in decision.events]
        if not self.series['phase'] or self.series['phase'][-1].phase != decision.phase:
            before = self.series['phase'][-1].phase if self.series['phase'] else None
            self.series['phase'].append(PhaseChange(self.t, decision.phase))
            self.series['events'].append(Event(self.t, f'phase {before} -> {decision.phase}: {decision.reason}'))

    def result(self, outcome: str, code: int) -> Result:
        """The landing so far, ended with outcome (land's words) and exit code."""
        counters = {'driver': dict(self.counters, frames_decoded=self.decoder.decoded,
                                   decode_errors=self.decoder.errors),
                    'emulator': dict(self.emulator.stats), 'aruco_pose': dict(self.cores.stream.counters),
                    'landing_ekf': {**self.cores.inputs.filter.counters, **self.cores.inputs.counters}}
        return Result(outcome, code, self.series, counters)



class _Camera:
    """Develops the emulator's shots (render, encode) in the order they were taken, on a second core: in a forked
    process, or in a thread inside a daemonic process (a Dask worker may not fork), where the GIL shares less."""

    def __init__(self, emulator: DroneEmulator):
        self.emulator = emulator
        if multiprocessing.current_process().daemon:
            self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix='lockstep-camera')
            self._develop = _develop_with(emulator)
        else:
            self._pool = ProcessPoolExecutor(max_workers=1, mp_context=multiprocessing.get_context('fork'),
                                             initializer=_adopt, initargs=(emulator,))
            self._develop = _develop_adopted

    def submit(self, shot: Shot) -> Future:
        return self._pool.submit(self._develop, shot)

    def developed(self, future: Future) -> list[bytes]:
        """The shot's PaVE frames; the renderer's failures counted as the emulator counts them."""
        frames, errors, last_error = future.result()
        self.emulator.stats['video_frame_errors'] = errors
        self.emulator.last_frame_error = last_error
        return frames

    def __enter__(self) -> _Camera:
        return self

    def __exit__(self, *exc) -> None:
        self._pool.shutdown(cancel_futures=True)


def _develop_with(emulator: DroneEmulator) -> Callable[[Shot], tuple]:
    def develop(shot: Shot) -> tuple:
        frames = emulator.develop(shot)
        return frames, emulator.stats['video_frame_errors'], emulator.last_frame_error
    return develop


_ADOPTED: Callable[[Shot], tuple] | None = None  # the camera process's own copy of the emulator, developing


def _adopt(emulator: DroneEmulator) -> None:
    global _ADOPTED
    _ADOPTED = _develop_with(emulator)


def _develop_adopted(shot: Shot) -> tuple:
    return _ADOPTED(shot)
