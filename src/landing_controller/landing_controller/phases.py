"""The landing as a state machine. Each phase has an entry condition, an exit condition and a timeout:

  idle --start--> takeoff (if landed) --flying--> search --pad estimated--> approach --close, or the pad leaves the
  front view--> align --centred and still--> descend --centred and slow at the cut-off height--> touchdown --landed-->
  landed; relocate (from approach or align) --found again--> approach or align

- search: the marker was never seen. A look ahead with the front camera (`search_look_time`), then over where the
  drone is: a climb to `search_wide_altitude`, turning with the bottom camera, whose footprint then covers the
  floor within about a metre all round; then a full turn with the front camera at each of three heights (far,
  middle, low: each sees the marker in its own band of distances); until the filter has a pad. The drone holds
  where the search began all the while, on its flow velocity turned by the IMU's heading (dead reckoning: the
  wind cannot push it away, only the flow's bias can, a few centimetres a second).
- approach: front camera; fly to a point above the pad at the approach height, facing it, slowing down towards the
  switch distance so the bottom camera picks the pad up without overshooting it. A marker lost while the estimate
  still puts the pad inside the front camera's view (`front_view_down`, tilted by the commanded pitch, and
  `front_view_side`) is a dropout (blur, a person walking past): the approach goes on, facing the pad, for up to
  `dropout_time` until it comes back (then a retry: relocate); only a pad that has left the view by that geometry
  (below it, close ahead) hands over to the bottom camera at once. The tilt changes no faster than
  `front_tilt_rate` and the turn is capped at `front_yaw_rate` meanwhile: faster, the 12 ms exposure smears the
  far marker past reading (bench_blur).
- align: bottom camera; fly over the pad and hold there (coming down from a search height no faster than the pad
  stays in the footprint), yaw along the pad's axes if asked (once the bottom camera sees the pad, not on dead
  reckoning); when the estimate says the bottom camera should see the pad (within `bottom_view` x height of it) but
  its covariance keeps growing (it does not), or after `blind_time` without seeing it, relocate (a retry).
- relocate: find the pad around where the estimate puts it, with the camera that can see it from there: from 1.2 m
  or more away, first a look with the front camera at where the pad should be (`relocate_front_look_time`); then
  the wide look over it (the bottom camera from `search_wide_altitude`, turning in steps); then front-camera turns
  over it at the three search heights. A pad within 2.5 m of the estimate is in one of those views; found again
  (sigma under `found_sigma`), approach (front camera) or align (bottom).
- descend: only inside the acceptance radius, only slowly, and only while the estimate is sure; the descent rate is
  scaled by the error and eases to `final_descent_rate` at the cut-off height; outside the retreat radius it climbs
  back to align (a retry). The cut-off height is the touchdown gate: the lowest height where the bottom camera still
  has the whole 130 mm marker (about 0.33 m, held with the pad in the middle of the image, which looks a little
  ahead). The descent goes on through it only when the estimate led by its velocity over `touchdown_lead` is within
  `touchdown_radius` and the drone slower than `touchdown_speed`; otherwise it climbs back into view and re-centres;
  not within `centre_timeout` is a retry, and each such retry widens the radius by half (a gusty room).
- touchdown: down at `final_descent_rate` on the filter (the marker no longer fits the bottom view), holding where
  the landing will end (the estimate led by its velocity over `touchdown_lead`) over the pad, then at `land_height`
  (led by the descent rate over `land_lead`) the land command; the drone's own manoeuvre has centimetres left to
  fall (the ground effect makes them uncontrollable).
- aborted: from anywhere, by request or by failure (timeout, too many retries, drone in emergency, the link down
  longer than `link_loss_time`, battery low); the failsafe lands in place or hovers.

A link drop (no IMU for `link_quiet`, or ardrone/state `disconnected`: the driver hears no navdata) is ridden out:
the controller hovers and decides nothing new (so do the drone's firmware when commands stop reaching it and the
driver when they come back) for up to `link_loss_time`; when the link is back the landing resumes from where the
drone is, the phase's clock not counting the drop; a descent after a second or more, or a touchdown whose drone is
still flying, goes back to align first, to find the marker again from the approach height.

Loss handling: no estimate for `estimate_timeout` -> hover; marker lost (covariance above `lost_sigma`) during align
or descend -> hold `lost_hold` s, then relocate or align again; a dropout in the approach that outlasts
`dropout_time` -> relocate; up to `max_retries` retries in all.
Guidance flies on the estimate led by its age (the odometry is a few tens of milliseconds old when it arrives), and
its integral keeps working across align and descend, so a steady wind stays compensated down to the floor.
Nothing here imports rclpy; node.py feeds it landing/odom, ardrone/state, the battery, the sonar and the drone's flow
velocity, and sends what it decides.
"""
from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field
from enum import Enum

import numpy as np

from landing_common.parameters import param

from .guidance import HOVER, Command, DroneLimits, Pid, PidGains, RateLimiter, to_command


@dataclass
class Estimate:
    """What landing/odom says: position in landing_pad, velocity against the pad, yaw, horizontal position sigma,
    stamp; and what landing/pad adds (zero for a still pad): the velocity of the pad's surface under the drone and
    the pad's own acceleration (its turn bends its velocity), both in the pad's axes."""

    t: float
    position: np.ndarray
    velocity: np.ndarray
    yaw: float
    sigma: float
    pad_velocity: np.ndarray = field(default_factory=lambda: np.zeros(2))
    pad_accel: np.ndarray = field(default_factory=lambda: np.zeros(2))

    @property
    def ground_velocity(self) -> np.ndarray:
        """The drone's horizontal velocity over the floor, in the pad's axes: what its tilt acts on."""
        return self.velocity[:2] + self.pad_velocity


@dataclass
class ControllerConfig:
    """Every tunable of the landing, each a parameter of landing_controller (its unit, range and meaning here, in
    one place; docs/nodes.md's table is written from it). All of them apply in flight (`ros2 param set`)."""

    approach_altitude: float = param(0.75, 'height of the approach, flown to a point above the pad', unit='m',
                                     low=0.3, high=3.0, live=True)
    switch_distance: float = param(0.9, 'horizontal distance from the pad at which the bottom camera takes over',
                                   unit='m', low=0.1, high=5.0, live=True)
    acceptance_radius: float = param(0.08, 'the descent starts only this close to the pad', unit='m', low=0.01,
                                     high=1.0, live=True)
    retreat_radius: float = param(0.25, 'farther than this in the descent, back to align (above acceptance_radius)',
                                  unit='m', low=0.02, high=2.0, live=True)
    still_speed: float = param(0.12, 'the descent starts only slower than this', unit='m/s', low=0.01, high=1.0,
                               live=True)
    still_time: float = param(0.4, 'and only after this long inside acceptance_radius and still', unit='s', low=0.0,
                              high=10.0, live=True)
    descent_rate: float = param(0.5, 'descent rate over the pad at zero error', unit='m/s', low=0.05, high=1.5,
                                live=True)
    cutoff_height: float = param(0.34, 'the touchdown gate: the lowest height where the bottom camera still has the '
                                 'whole marker', unit='m', low=0.05, high=1.0, live=True)
    final_descent_rate: float = param(0.6, 'descent rate through the gate and down, holding the position on the '
                                      'filter', unit='m/s', low=0.05, high=1.5, live=True)
    vz_response: float = param(0.8, "time constant of the drone's climb rate (protocol reference: 0.7-1.25)",
                               unit='s', low=0.05, high=5.0, live=True)
    response_lag: float = param(0.12, "how long the drone's tilt takes to follow its command (protocol reference: "
                                '0.1-0.14)', unit='s', low=0.0, high=1.0, live=True)
    land_height: float = param(0.09, 'the land command goes below this height (the skids a few centimetres up)',
                               unit='m', low=0.0, high=1.0, live=True)
    land_lead: float = param(0.15, "the height is led by the descent over this: the command's way to the drone, and "
                             "the dead-reckoned height below the sonar's 0.2 m", unit='s', low=0.0, high=1.0,
                             live=True)
    touchdown_radius: float = param(0.02, "the gate passes only when the landing manoeuvre will end this close to "
                                    'the hold point', unit='m', low=0.005, high=0.5, live=True)
    touchdown_speed: float = param(0.03, 'and the drone is slower than this', unit='m/s', low=0.005, high=1.0,
                                   live=True)
    touchdown_lead: float = param(0.3, "the landing manoeuvre carries the velocity over the floor on about this long "
                                  '(the firmware brakes to a stop as it comes down)', unit='s', low=0.0, high=2.0,
                                  live=True)
    contact_time: float = param(0.35, 'from the land command to the skids on the pad: a moving pad drives on this '
                                'long, so the drone leads it by its velocity over that (less what the manoeuvre '
                                'carries on)', unit='s', low=0.0, high=2.0, live=True)
    touchdown_sigma: float = param(0.02, 'and the estimate had a fix just now (a fix gives under 0.015)', unit='m',
                                   low=0.001, high=1.0, live=True)
    centre_timeout: float = param(5.0, 'this long at the cut-off height without passing the gate is a retry',
                                  unit='s', low=0.5, high=60.0, live=True)
    approach_speed: float = param(0.9, 'largest horizontal speed asked for', unit='m/s', low=0.1, high=3.0,
                                  live=True)
    switch_speed: float = param(0.3, 'largest speed at the switch distance and in align (the blind stretch)',
                                unit='m/s', low=0.05, high=3.0, live=True)
    front_view_down: float = param(0.35, "below the front camera's axis where its view ends, the drone level (the "
                                   "calibration's 21.5 degrees less 1.5 for the marker's size); the pitch last "
                                   'asked for tilts it', unit='rad', low=0.05, high=1.0, live=True)
    front_view_side: float = param(0.45, "the front camera's view to each side (the calibration's 29 degrees, "
                                   'less 3)', unit='rad', low=0.05, high=1.2, live=True)
    dropout_time: float = param(3.0, 'a marker lost while the pad is inside the front view is waited for this long, '
                                'flying on', unit='s', low=0.0, high=30.0, live=True)
    front_tilt_rate: float = param(0.15, 'how fast the tilt may change while the front camera reads the marker (the '
                                   "approach, the relocation's front look): faster pitching smears the far marker "
                                   'over the 12 ms exposure (bench_blur)', unit='rad/s', low=0.01, high=5.0,
                                   live=True)
    front_yaw_rate: float = param(0.15, 'largest turn rate then (bench_blur)', unit='rad/s', low=0.01, high=5.0,
                                  live=True)
    slow_distance: float = param(1.0, 'the approach slows to switch_speed over this distance before the switch',
                                 unit='m', low=0.0, high=5.0, live=True)
    kp: float = param(12.0, 'proportional gain over the pad: a gust of 0.1 m/s^2 moves the drone under 1 cm',
                      unit='m/s^2 per m', low=0.0, high=20.0, live=True)
    ki: float = param(8.0, 'integral gain over the pad: a steady wind is trimmed out within a second or two',
                      unit='m/s^2 per m s', low=0.0, high=10.0, live=True)
    kd: float = param(5.0, 'derivative gain over the pad, on the measured velocity (damping about 0.7)',
                      unit='m/s^2 per m/s', low=0.0, high=20.0, live=True)
    integral_limit: float = param(0.8, "largest contribution of the integral", unit='m/s^2', low=0.0, high=5.0,
                                  live=True)
    transit_kp: float = param(1.4, 'proportional gain away from the pad (approach, relocation, the blind stretch)',
                              unit='m/s^2 per m', low=0.0, high=20.0, live=True)
    transit_ki: float = param(0.15, 'integral gain away from the pad', unit='m/s^2 per m s', low=0.0, high=10.0,
                              live=True)
    transit_kd: float = param(1.7, 'derivative gain away from the pad', unit='m/s^2 per m/s', low=0.0, high=20.0,
                              live=True)
    integral_zone: float = param(0.3, 'the integral works only this close to its target (it trims the hover, not '
                                 'the transit)', unit='m', low=0.0, high=10.0, live=True)
    max_accel: float = param(1.5, 'largest horizontal acceleration asked for', unit='m/s^2', low=0.1, high=10.0,
                             live=True)
    kp_z: float = param(1.2, 'height gain: climb rate per metre of height error', unit='1/s', low=0.0, high=10.0,
                        live=True)
    kp_yaw: float = param(1.5, "yaw gain: turn rate per radian of heading error", unit='1/s', low=0.0, high=10.0,
                          live=True)
    align_yaw: bool = param(True, "turn to the pad's axes over the pad", live=True)
    search_yaw_rate: float = param(1.0, 'turn rate of the front-camera search, in steps', unit='rad/s', low=0.05,
                                   high=3.0, live=True)
    search_step_time: float = param(0.6, "each search step's turn (34 degrees at 1 rad/s, well inside the 58 degree "
                                    'view)', unit='s', low=0.05, high=10.0, live=True)
    search_pause_time: float = param(0.5, 'looking still after each step (a turn smears the marker over the 12 ms '
                                     'exposure)', unit='s', low=0.0, high=10.0, live=True)
    search_look_time: float = param(1.0, 'looking ahead with the front camera before anything else', unit='s',
                                    low=0.0, high=30.0, live=True)
    search_wide_altitude: float = param(2.8, 'height of the bottom-camera look (its footprint about 1.2 m round)',
                                        unit='m', low=0.3, high=3.0, live=True)
    search_wide_yaw_rate: float = param(1.0, 'turn rate of the bottom-camera look, in the same steps', unit='rad/s',
                                        low=0.05, high=3.0, live=True)
    search_brake: float = param(1.5, 'braking on the flow velocity while searching', unit='1/s', low=0.0, high=10.0,
                                live=True)
    search_hold_kp: float = param(1.0, 'pull back to where the search began (damped by search_brake)',
                                  unit='1/s^2', low=0.0, high=10.0, live=True)
    search_hold_reach: float = param(1.0, 'the pull grows no further than this far off (no dash back)', unit='m',
                                     low=0.05, high=10.0, live=True)
    search_climb_time: float = param(2.5, 'time given to reach the next search height', unit='s', low=0.0,
                                     high=30.0, live=True)
    # The front camera reads the marker only about 10-15 degrees below the horizon (blur, gain, noise, 1.5 Mbit/s):
    # higher, the pad is under the view (it ends about 18 degrees down); lower, the marker is too foreshortened.
    search_far_altitude: float = param(0.75, 'front-camera search height for pads about 2.5-4 m away', unit='m',
                                       low=0.25, high=3.0, live=True)
    search_mid_altitude: float = param(0.5, 'front-camera search height for pads about 1.6-2.5 m away', unit='m',
                                       low=0.25, high=3.0, live=True)
    search_low_altitude: float = param(0.3, 'front-camera search height for pads about 1.2-1.8 m away (nearer ones: '
                                       'the bottom-camera look)', unit='m', low=0.25, high=3.0, live=True)
    search_kp_z: float = param(0.6, 'height gain while searching (no overshoot on the way down from high)',
                               unit='1/s', low=0.05, high=5.0, live=True)
    sigma_known: float = param(0.15, 'the pad counts as known below this position sigma', unit='m', low=0.01,
                               high=5.0, live=True)
    descend_sigma_max: float = param(0.04, 'never descend on a vaguer estimate', unit='m', low=0.005, high=1.0,
                                     live=True)
    lost_sigma: float = param(0.08, 'the marker counts as lost above this position sigma', unit='m', low=0.01,
                              high=5.0, live=True)
    lost_hold: float = param(1.0, 'a lost marker is held for this long before climbing and retrying', unit='s',
                             low=0.0, high=30.0, live=True)
    unseen_sigma: float = param(0.03, 'above this sigma the filter has had no fix for a while (a fix gives under '
                                '0.01)', unit='m', low=0.005, high=1.0, live=True)
    bottom_view: float = param(0.15, "footprint radius per metre of height where the bottom camera sees a pad",
                               unit='m/m', low=0.01, high=2.0, live=True)
    align_view_margin: float = param(0.7, 'align comes down from a search height no lower than where the pad lies '
                                     'within this share of the bottom footprint', low=0.1, high=1.0, live=True)
    view_ahead: float = param(0.055, "the bottom image's centre lies this far ahead of the camera per metre of "
                              'height', unit='m/m', low=-0.5, high=0.5, live=True)
    blind_time: float = param(4.0, 'align flies to the pad on dead reckoning this long at most (the switch distance '
                              'at switch_speed is 3 s)', unit='s', low=0.1, high=30.0, live=True)
    relocate_look_time: float = param(8.0, "the relocation's climb to search_wide_altitude, looking down and "
                                      "turning in steps", unit='s', low=0.0, high=60.0, live=True)
    relocate_front_look_time: float = param(4.0, "a relocation's first look, with the front camera at where the "
                                            'pad should be, when the drone is far enough from it for that camera '
                                            '(1.2 m or more)', unit='s', low=0.0, high=60.0, live=True)
    found_sigma: float = param(0.06, 'a relocation counts the pad found again below this sigma (under lost_sigma: a '
                               'fix, not the estimate passing by)', unit='m', low=0.005, high=1.0, live=True)
    max_retries: int = param(3, 'retries (climb back and start over) before aborting', low=0, high=20, live=True)
    estimate_timeout: float = param(0.3, 'an estimate older than this is stale: hover', unit='s', low=0.05,
                                    high=5.0, live=True)
    takeoff_timeout: float = param(10.0, 'longest take-off', unit='s', low=1.0, high=120.0, live=True)
    search_timeout: float = param(90.0, 'longest search (the look, the wide look and three turns take about 62 s)',
                                  unit='s', low=1.0, high=600.0, live=True)
    approach_timeout: float = param(30.0, 'longest approach', unit='s', low=1.0, high=600.0, live=True)
    align_timeout: float = param(20.0, 'longest align', unit='s', low=1.0, high=600.0, live=True)
    relocate_timeout: float = param(70.0, 'longest relocation (the front look, the wide look and the front turns '
                                    'at three heights take about 60 s)', unit='s', low=1.0, high=600.0, live=True)
    descend_timeout: float = param(20.0, 'longest descent', unit='s', low=1.0, high=600.0, live=True)
    touchdown_retreat: float = param(0.05, 'farther than this off the pad in the touchdown before the land command '
                                     '(a link drop left it hovering near the floor, drifting): back to align',
                                     unit='m', low=0.01, high=1.0, live=True)
    touchdown_timeout: float = param(6.0, 'longest touchdown: then the land command (again), wherever the height '
                                     'estimate says the drone is', unit='s', low=0.5, high=60.0, live=True)
    battery_min: float = param(0.15, 'below this battery fraction, land now', low=0.0, high=0.9, live=True)
    geofence: float = param(6.0, "farther than this from where the landing began (take-off, or the start request "
                            "in the air), dead-reckoned on the drone's own flow and heading whatever the pad's "
                            'estimate says: hover, then land there', unit='m', low=0.5, high=100.0, live=True)
    link_quiet: float = param(0.3, 'no IMU from the drone for this long: hover and decide nothing new until it '
                              'comes back (navdata comes at 50 Hz: 15 packets in a row lost)', unit='s', low=0.05,
                              high=5.0, live=True)
    link_loss_time: float = param(5.0, 'a link drop (no navdata) shorter than this is ridden out hovering, then the '
                                  'landing resumes; longer, abort (the failsafe). The firmware hovers 2 s after its '
                                  'last command; in 5 s a hovering drone drifts 15 cm on its flow bias (3 cm/s), '
                                  'still under the bottom view at the approach height', unit='s', low=0.0,
                                  high=60.0, live=True)
    failsafe: str = param('land', 'what an abort does: land in place, or hover', choices=('land', 'hover'),
                          live=True)
    command_rate_limit: float = param(4.0, 'how fast a command may change', unit='1/s', low=0.1, high=100.0,
                                      live=True)
    limits: DroneLimits = field(default_factory=DroneLimits)

    def check(self) -> None:
        """The cross-checks of the fields; ValueError naming the parameter."""
        if self.retreat_radius <= self.acceptance_radius:
            raise ValueError('parameter retreat_radius: must exceed acceptance_radius')
        if self.found_sigma >= self.lost_sigma:
            raise ValueError('parameter found_sigma: must be below lost_sigma')


class Phase(str, Enum):
    """The landing's phases: landing/phase publishes these strings."""

    IDLE = 'idle'
    TAKEOFF = 'takeoff'
    SEARCH = 'search'
    APPROACH = 'approach'
    ALIGN = 'align'
    RELOCATE = 'relocate'
    DESCEND = 'descend'
    TOUCHDOWN = 'touchdown'
    LANDED = 'landed'
    ABORTED = 'aborted'

    __str__ = str.__str__
    __format__ = str.__format__


class Action(str, Enum):
    """What a step asks the node to do once, beside its command."""

    TAKEOFF = 'takeoff'
    LAND = 'land'
    HOVER = 'hover'
    CAMERA_FRONT = 'camera_front'
    CAMERA_BOTTOM = 'camera_bottom'

    __str__ = str.__str__
    __format__ = str.__format__


FRONT_CAMERA_AHEAD = 0.21  # m: the front camera ahead of base_link (the mounting in config/landing.yaml)
BOTTOM_REACH = 0.45  # m per m of height: the farthest the bottom camera sees to a side (24 degrees, its calibration)
FRONT_NEAREST = 1.2  # m: the front camera reads the pad no nearer, from any search height (bench_search_view)
FRONT_READ_BELOW = 0.21  # rad below the horizon where it reads the marker best (10-15 degrees, bench_search_view)
TOUCHDOWN_BLIND = 2.0  # s without an estimate in the touchdown before it lands blind (a dropped link: caught in 1 s)
HOLDING = (Phase.ALIGN, Phase.DESCEND, Phase.TOUCHDOWN)  # phases over the pad: guidance keeps its integral between them
FLYING_ON_ESTIMATE = (Phase.APPROACH, Phase.ALIGN, Phase.RELOCATE, Phase.DESCEND)  # a stale estimate: hover


@dataclass
class Decision:
    """What to do now: the command, one-shot actions (takeoff, land, camera_front, camera_bottom), the phase, and
    what happened within it worth a log line (a dropout and its end)."""

    command: Command
    actions: list[Action]
    phase: Phase
    reason: str = ''
    events: list[str] = field(default_factory=list)


class LandingController:
    """Call start() (or abort()), then step() at the control rate with the latest observations."""

    def __init__(self, config: ControllerConfig = ControllerConfig()):
        self.pid = [Pid(PidGains(0, 0, 0, 0, 0)) for _ in range(2)]  # over the pad
        self.transit_pid = [Pid(PidGains(0, 0, 0, 0, 0)) for _ in range(2)]  # everywhere else
        self.limiter = RateLimiter(config.command_rate_limit)
        self.reconfigure(config)
        self.phase = Phase.IDLE
        self.since = 0.0
        self.retries = 0
        self.history: list[tuple[float, str, str]] = []
        self.reason = ''
        self._actions: list[str] = []
        self._events: list[str] = []
        self._start_requested = False
        self._abort_reason: str | None = None
        self._still_since: float | None = None
        self._lost_since: float | None = None
        self._unseen_since: float | None = None
        self._last_t: float | None = None
        self._dt = 0.0
        self._camera = 'front'
        self._altitude: float | None = None
        self._flow: np.ndarray | None = None
        self._heading: float | None = None
        self._search_offset = np.zeros(2)  # m, dead-reckoned from where the search began, in the IMU's yaw frame
        self._travelled = np.zeros(2)  # m, dead-reckoned from where the landing began (the geofence), the same way
        self._centring_since: float | None = None
        self._land_sent_at: float | None = None
        self._gate_failures = 0
        self._asked: deque[tuple[float, np.ndarray]] = deque()  # (t, horizontal acceleration asked for), pad frame
        self._sent = HOVER  # the command sent last (its pitch tilts the front view)
        self._relocate_from: np.ndarray | None = None  # where a relocation began, by the estimate (landing_pad)
        self._link_lost_since: float | None = None  # when the IMU went quiet or ardrone/state said disconnected
        self._stale_since: float | None = None  # when the touchdown's estimate went missing

    def reconfigure(self, config: ControllerConfig) -> None:
        """Fly on with another config (a parameter changed in flight): the gains take effect at the next step,
        with the integrals and the phase kept."""
        self.c = c = config
        stiff = PidGains(c.kp, c.ki, c.kd, c.integral_limit, c.max_accel)
        soft = PidGains(c.transit_kp, c.transit_ki, c.transit_kd, c.integral_limit, c.max_accel)
        for pids, gains in ((self.pid, stiff), (self.transit_pid, soft)):
            for pid in pids:
                if pid.g.ki > 0.0 and gains.ki > 0.0:
                    pid.integral *= pid.g.ki / gains.ki  # the integral's push stays what it was (no bump)
                pid.g = gains
        self.limiter.rate = c.command_rate_limit

    # Requests -----------------------------------------------------------------------------------------------------

    def start(self) -> bool:
        """Ask to begin a landing at the next step; False while one is under way."""
        if self.phase not in (Phase.IDLE, Phase.LANDED, Phase.ABORTED):
            return False
        self._start_requested = True
        self._gate_failures = 0
        self._travelled = np.zeros(2)
        return True

    def abort(self, reason: str = 'abort requested') -> None:
        """Abort at the next step, for reason."""
        self._abort_reason = reason

    # The loop -----------------------------------------------------------------------------------------------------

    def step(self, t: float, estimate: Estimate | None, drone_state: str | None,
             battery: float | None = None, altitude: float | None = None,
             flow_velocity: np.ndarray | None = None, heading: float | None = None,
             navdata_age: float | None = None) -> Decision:
        """One control tick; altitude is the sonar's (m), flow_velocity the drone's own (body forward and left,
        m/s) and heading the IMU's yaw (rad, its zero anywhere), all used only while searching (no estimate yet);
        navdata_age how long ago the drone's IMU last came (s, None: unknown): longer than link_quiet, the link may
        be going and nothing new is decided (hover), before the driver calls it lost a second on."""
        self._altitude = altitude
        self._flow = None if flow_velocity is None else np.asarray(flow_velocity, float)[:2]
        self._heading = heading
        dt = 0.0 if self._last_t is None else max(0.0, t - self._last_t)
        self._last_t = t
        self._dt = dt
        self._actions = []
        self._events = []
        fresh = None
        if estimate is not None and t - estimate.t <= self.c.estimate_timeout:
            fresh = self._lead(estimate, t)
        quiet = navdata_age is not None and navdata_age > self.c.link_quiet
        if self._link_down(t, drone_state, quiet):
            # Hover through it: nothing the drone senses reaches us, and nothing we decide may reach it (a land
            # command sent into a dying link would arrive when it comes back, wherever the drone has drifted).
            self._remember(t, np.zeros(2))
            self._sent = self.limiter.step(HOVER, dt)
            return Decision(self._sent, self._actions, self.phase, self.reason, self._events)
        failure = self._failure(drone_state, battery)
        self._dead_reckon()
        away = float(np.linalg.norm(self._travelled))
        if away > self.c.geofence and self.phase not in (Phase.IDLE, Phase.TAKEOFF, Phase.LANDED, Phase.ABORTED):
            failure = f'{away:.1f} m from where the landing began: outside the {self.c.geofence:.1f} m geofence'
        if failure and self.phase not in (Phase.IDLE, Phase.LANDED, Phase.ABORTED):
            self._enter(Phase.ABORTED, t, failure)
        elif self._abort_reason and self.phase not in (Phase.IDLE, Phase.LANDED, Phase.ABORTED):
            self._enter(Phase.ABORTED, t, self._abort_reason)
        self._abort_reason = None
        if self._start_requested:
            self._start_requested = False
            self.retries = 0
            self._enter(Phase.TAKEOFF if drone_state in (None, 'landed') else Phase.SEARCH, t, 'start requested')
        command = getattr(self, '_' + self.phase)(t, fresh, drone_state)
        if command is not HOVER and fresh is None and self.phase in FLYING_ON_ESTIMATE:
            command = HOVER  # never fly on an estimate that is stale
        if command is HOVER or self.phase == Phase.SEARCH:
            self._remember(t, np.zeros(2))  # hover brakes on the drone's own estimate: nothing to lead with
        self._sent = self.limiter.step(command, dt, self._tilt_rate())
        return Decision(self._sent, self._actions, self.phase, self.reason, self._events)

    def _tilt_rate(self) -> float | None:
        """How fast the tilt command may change now (fractions of euler_angle_max a second): slower while the
        front camera reads the marker, as far as the approach and the relocation's look (None: command_rate_limit
        alone)."""
        reading = self.phase == Phase.APPROACH or (
            self.phase == Phase.RELOCATE and self._relocate_from is not None and self._camera == 'front'
            and self._relocate_stage(self._last_t - self.since)[0] == 'look')
        return self.c.front_tilt_rate / self.c.limits.euler_angle_max if reading else None

    def _remember(self, t: float, accel: np.ndarray) -> None:
        if self._asked and self._asked[-1][0] >= t:
            self._asked.pop()
        self._asked.append((t, accel))
        while self._asked and self._asked[0][0] < t - 1.0:
            self._asked.popleft()

    def _lead(self, estimate: Estimate, t: float) -> Estimate:
        """The estimate carried forward from its stamp to t: on its velocity and on what guidance has asked for
        since (taking effect response_lag later), so old odometry does not turn into a lagging, ringing loop."""
        p, v = estimate.position.copy(), estimate.velocity.copy()
        s = estimate.t
        lag = self.c.response_lag
        starts = [(ta + lag, a) for ta, a in self._asked]
        while s < t:
            active = [a for ta, a in starts if ta <= s]
            a = active[-1] if active else np.zeros(2)
            following = [ta for ta, _ in starts if ta > s]
            e = min(t, following[0]) if following else t
            dt = e - s
            p[:2] += v[:2] * dt + 0.5 * a * dt * dt
            p[2] += v[2] * dt
            v[:2] += a * dt
            s = e
        return Estimate(t, p, v, estimate.yaw, estimate.sigma, estimate.pad_velocity, estimate.pad_accel)

    def _link_down(self, t: float, drone_state: str | None, quiet: bool = False) -> bool:
        """Whether the link is down (the driver says disconnected) or going (no IMU for link_quiet) and being
        ridden out now (hover); aborts once it has been down longer than link_loss_time, and resumes the landing
        when it comes back."""
        flying = self.phase not in (Phase.IDLE, Phase.LANDED, Phase.ABORTED)
        if drone_state == 'disconnected' or quiet:
            if self._link_lost_since is None:
                self._link_lost_since = t
                if flying:
                    self._events.append(f'link lost in the {self.phase} ({drone_state if not quiet else "no IMU"}): '
                                        f'hovering, waiting up to {self.c.link_loss_time:.0f} s for it')
            if flying and drone_state == 'disconnected' and t - self._link_lost_since > self.c.link_loss_time:
                self._enter(Phase.ABORTED, t, f'drone disconnected for more than {self.c.link_loss_time:.0f} s')
                return False
            return flying
        if self._link_lost_since is not None:
            gap, self._link_lost_since = t - self._link_lost_since, None
            if flying:
                self._resume(t, gap, drone_state)
        return False

    def _resume(self, t: float, gap: float, drone_state: str | None) -> None:
        """The link is back after gap s: the phase goes on with its clock set back by the gap, its loss timers
        started over. A touchdown the drone is not landing from by itself, or a descent after a second or more,
        first aligns again: it hovered blind, and near the floor drifts off the pad in a second or two (and the
        filter, without the IMU, lost where to); a land command that went into the dead link is taken back
        (take-off: fly on) before it arrives."""
        self._events.append(f'link back after {gap:.1f} s: resuming the {self.phase}')
        self.since += gap
        self._still_since = self._lost_since = self._unseen_since = self._centring_since = None
        hovering = drone_state in ('flying', 'hovering')
        if (self.phase == Phase.DESCEND and gap >= 1.0) or (self.phase == Phase.TOUCHDOWN and hovering):
            if self._land_sent_at is not None:
                self._actions.append(Action.TAKEOFF)
            self._enter(Phase.ALIGN, t, f'link back after {gap:.1f} s: align again before going down')

    def _failure(self, drone_state: str | None, battery: float | None) -> str | None:
        if drone_state == 'emergency':
            return f'drone {drone_state}'
        if battery is not None and battery < self.c.battery_min:
            return f'battery low ({100 * battery:.0f} %)'
        return None

    def _enter(self, phase: Phase, t: float, reason: str) -> None:
        if phase == Phase.ABORTED:
            self._actions.append(Action.LAND if self.c.failsafe == 'land' else Action.HOVER)
        if phase == Phase.TAKEOFF:
            self._actions.append(Action.TAKEOFF)
        if phase == Phase.SEARCH:
            self._search_offset = np.zeros(2)
        # The search starts on the front camera, whatever the stream shows.
        if phase == Phase.SEARCH or (phase == Phase.APPROACH and self._camera != 'front'):
            self._actions.append(Action.CAMERA_FRONT)
            self._camera = 'front'
        if phase == Phase.ALIGN and self._camera != 'bottom':
            self._actions.append(Action.CAMERA_BOTTOM)
            self._camera = 'bottom'
        self.history.append((t, phase, reason))
        keep_integral = self.phase in HOLDING and phase in HOLDING  # the same target: the wind has not changed
        self.phase, self.since, self.reason = phase, t, reason
        self._still_since = self._lost_since = self._unseen_since = self._centring_since = None
        self._land_sent_at: float | None = None
        self._relocate_from = None
        if not keep_integral:
            for pid in self.pid + self.transit_pid:
                pid.reset()

    def _timed_out(self, t: float, limit: float) -> bool:
        if t - self.since > limit:
            self.retries += 1 if self.phase in (Phase.ALIGN, Phase.RELOCATE, Phase.DESCEND) else 0
            self._enter(Phase.ABORTED, t, f'{self.phase} timed out after {limit:.0f} s')
            return True
        return False

    # Phases (each returns the command of this tick) ---------------------------------------------------------------

    def _idle(self, t, est, drone_state):
        return HOVER

    def _landed(self, t, est, drone_state):
        return HOVER

    def _aborted(self, t, est, drone_state):
        return HOVER

    def _takeoff(self, t, est, drone_state):
        if drone_state in ('flying', 'hovering'):
            self._enter(Phase.SEARCH, t, 'airborne')
        elif self._timed_out(t, self.c.takeoff_timeout):
            pass
        return HOVER

    def _search(self, t, est, drone_state):
        if est is not None and est.sigma < self.c.sigma_known:
            self._enter_seen(t, est, 'pad seen')
            return HOVER
        if self._timed_out(t, self.c.search_timeout):
            return HOVER
        camera, height, yaw_rate = self._search_stage(t - self.since)
        self._use_camera(camera)
        climb = 0.0
        if self._altitude is not None:  # gently: a climb rate that lags its command by a second overshoots
            climb = float(np.clip(self.c.search_kp_z * (height - self._altitude), -self.c.limits.control_vz_max,
                                  self.c.limits.control_vz_max))
        accel, velocity, yaw = self._search_hold()
        return to_command(accel, velocity, yaw, climb, yaw_rate, self.c.limits)

    def _enter_seen(self, t: float, est: Estimate, what: str) -> None:
        """The pad is seen: approach it if it lies beyond switch_distance and beyond anything the bottom camera
        reaches from this height (so the front camera saw it), else align over it. By where the pad is, not by
        the stream: a fix from the front camera's last frames can arrive after a search switched to the bottom
        camera (a busy machine once sent the paper's start into align 2.7 m out that way)."""
        distance = float(np.linalg.norm(est.position[:2]))
        ahead = distance >= self.c.switch_distance and distance > BOTTOM_REACH * max(est.position[2], 0.0)
        self._enter(Phase.APPROACH if ahead else Phase.ALIGN, t,
                    f"{what} ({'ahead' if ahead else 'below'}, {self._camera} camera)")

    def _use_camera(self, camera: str) -> None:
        """Switch the video to camera ('front' or 'bottom') unless it shows that one already."""
        if camera != self._camera:
            self._camera = camera
            self._actions.append(Action.CAMERA_FRONT if camera == 'front' else Action.CAMERA_BOTTOM)

    def _floor_velocity(self) -> np.ndarray | None:
        """The drone's own flow velocity turned into the IMU's yaw frame (None without both)."""
        if self._flow is None or self._heading is None:
            return None
        c, s = math.cos(self._heading), math.sin(self._heading)
        return np.array([c * self._flow[0] - s * self._flow[1], s * self._flow[0] + c * self._flow[1]])

    def _dead_reckon(self) -> None:
        """How far the drone has flown from where the landing began, on its own flow: the geofence does not trust
        the pad's estimate (a wrong fix, a pad that drives away)."""
        velocity = self._floor_velocity()
        if velocity is not None and self.phase not in (Phase.IDLE, Phase.LANDED):
            self._travelled = self._travelled + velocity * self._dt

    def _search_hold(self) -> tuple[np.ndarray, np.ndarray, float]:
        """(acceleration, velocity, heading) that hold the drone where the search began: a turning drone is not in
        hover mode, so nothing else holds it against the wind. Without a heading, a brake on the flow alone (in the
        body frame)."""
        if self._flow is None:
            return np.zeros(2), np.zeros(3), 0.0
        if self._heading is None:
            return -self.c.search_brake * self._flow, np.array([*self._flow, 0.0]), 0.0
        velocity = self._floor_velocity()
        self._search_offset = self._search_offset + velocity * self._dt
        offset = self._search_offset
        reach = float(np.linalg.norm(offset))
        if reach > self.c.search_hold_reach:
            offset = offset * (self.c.search_hold_reach / reach)
        accel = -self.c.search_hold_kp * offset - self.c.search_brake * velocity
        return accel, np.array([*velocity, 0.0]), self._heading

    def _search_stage(self, elapsed: float) -> tuple[str, float, float]:
        """(camera, height, yaw rate) of the search at `elapsed` s: a look ahead where the drone is, the wide look
        down, then front turns at the far, middle and low heights, over and over."""
        c = self.c
        if elapsed < c.search_look_time:
            return 'front', self._altitude or c.search_low_altitude, 0.0
        elapsed -= c.search_look_time
        wide = c.search_climb_time + self._turn_time(c.search_wide_yaw_rate)
        if elapsed < wide:
            return 'bottom', c.search_wide_altitude, self._stepped(elapsed - c.search_climb_time,
                                                                   c.search_wide_yaw_rate)
        stage = c.search_climb_time + self._turn_time(c.search_yaw_rate)
        k, into = divmod(elapsed - wide, stage)
        height = (c.search_far_altitude, c.search_mid_altitude, c.search_low_altitude)[int(k) % 3]
        return 'front', height, self._stepped(into - c.search_climb_time, c.search_yaw_rate)

    def _turn_time(self, rate: float) -> float:
        """Seconds of a full turn in steps at rate, with a pause after each."""
        steps = math.ceil(2 * math.pi / (rate * self.c.search_step_time))
        return steps * (self.c.search_step_time + self.c.search_pause_time)

    def _stepped(self, into: float, rate: float) -> float:
        """The yaw rate `into` s into a stepped turn: turning, then still, so the camera takes sharp frames."""
        if into < 0.0:
            return 0.0
        return rate if into % (self.c.search_step_time + self.c.search_pause_time) < self.c.search_step_time else 0.0

    def _approach(self, t, est, drone_state):
        if self._timed_out(t, self.c.approach_timeout) or est is None:
            return HOVER
        offset = -est.position[:2]
        distance = float(np.linalg.norm(offset))
        facing = math.atan2(offset[1], offset[0])
        if distance < self.c.switch_distance:
            self._enter(Phase.ALIGN, t, 'close to the pad')
            return HOVER
        if est.sigma > self.c.lost_sigma:
            if self._lost_since is None and self._in_front_view(est):
                self._events.append(f'dropout: the marker is lost {distance:.1f} m from the pad, which should be '
                                    'in the front view; the approach goes on facing it')
            self._lost_since = self._lost_since or t
            if not self._in_front_view(est):
                self._enter(Phase.ALIGN, t, 'the pad left the front view')
                return HOVER
            if t - self._lost_since > self.c.dropout_time:  # the estimate is wrong, or the view is blocked
                return self._retry(t, f'the marker did not come back in {self.c.dropout_time:.0f} s',
                                   then=Phase.RELOCATE)
            # A dropout: the approach goes on facing the pad on the dead-reckoned estimate (braking would pitch the
            # nose up and lift the view off the pad), and the marker comes back into a view that still holds it.
        elif self._lost_since is not None:
            self._events.append(f'dropout over: the marker is back after {t - self._lost_since:.1f} s')
            self._lost_since = None
        # Slow down towards the switch: at switch_distance no faster than switch_speed.
        slowing = float(np.clip((distance - self.c.switch_distance) / self.c.slow_distance, 0.0, 1.0))
        speed = self.c.switch_speed + slowing * (self.c.approach_speed - self.c.switch_speed)
        return self._fly(est, np.array([0.0, 0.0, self.c.approach_altitude]), facing, speed=speed,
                         max_turn=self.c.front_yaw_rate)

    def _align(self, t, est, drone_state):
        if self._timed_out(t, self.c.align_timeout) or est is None:
            return HOVER
        if self._unseen(t, est):  # the estimate is wrong: the pad should be in view
            return self._retry(t, 'the bottom camera does not see the pad where it should be', then=Phase.RELOCATE)
        if self._lost(t, est) and t - self._lost_since >= self.c.blind_time:
            return self._retry(t, 'the bottom camera does not see the pad', then=Phase.RELOCATE)
        error = float(np.linalg.norm(est.position[:2]))
        still = error < self.c.acceptance_radius and np.linalg.norm(est.velocity[:2]) < self.c.still_speed
        self._still_since = (self._still_since or t) if still else None
        if still and est.sigma < self.c.descend_sigma_max and t - self._still_since >= self.c.still_time:
            self._enter(Phase.DESCEND, t, 'centred and still')
            return HOVER
        # Keep the heading while flying blind: turning then adds to the dead-reckoning error (a run turned 0.6 rad
        # over the blind stretch and arrived 25 cm off, its flow bias estimate spoilt by the correcting fix).
        yaw = self._pad_yaw(est) if est.sigma <= self.c.lost_sigma else None
        # Coming down from a search height: no lower than where the pad stays well inside the footprint.
        keep = 0.0 if est.sigma > self.c.lost_sigma else error / (self.c.align_view_margin * self.c.bottom_view)
        height = max(self.c.approach_altitude, min(est.position[2], keep))
        # No faster than switch_speed: the footprint is about 20 cm across at the approach height, and a drone that
        # crossed it at 0.45 m/s overshot it by 14 cm and was blind again for a second.
        return self._fly(est, np.array([0.0, 0.0, height]), yaw, speed=self.c.switch_speed)

    def _relocate(self, t, est, drone_state):
        """Find the pad again around where the estimate puts it, with the camera that can see it from there."""
        if est is not None and est.sigma < self.c.found_sigma:
            self._enter_seen(t, est, 'pad found again')
            return HOVER
        if self._timed_out(t, self.c.relocate_timeout) or est is None:
            return HOVER
        if self._relocate_from is None:
            self._relocate_from = est.position[:2].copy()
        stage, camera, height, turning_from = self._relocate_stage(t - self.since)
        self._use_camera(camera)
        c = self.c
        if stage == 'look':  # where the drone is, facing where the pad should be
            target = np.array([*self._relocate_from, height])
            return self._fly(est, target, math.atan2(-est.position[1], -est.position[0]),
                             max_turn=c.front_yaw_rate)
        # Over where the pad should be, turning in steps: the wide look down (the bottom footprint, about a metre
        # round from up there, reaches 11 degrees behind the camera and 17 ahead), then the front turns (pads
        # 1.2-4 m away, each height its own band).
        rate = c.search_wide_yaw_rate if camera == 'bottom' else c.search_yaw_rate
        into = t - self.since - turning_from
        return self._fly(est, np.array([0.0, 0.0, height]), None, yaw_rate=self._stepped(into, rate))

    def _relocate_stage(self, elapsed: float) -> tuple[str, str, float, float]:
        """(stage, camera, height, when its stepped turn begins) of the relocation at `elapsed` s: a look with the
        front camera from where the drone is (when the pad should be 1.2 m or more away), the wide look over the
        estimate (given the flight there besides relocate_look_time, turning from its start: the footprint grows on
        the way up), then front turns over it at the far, middle and low search heights, over and over. A pad
        within 2.5 m of the estimate is under the wide look or in the band of one of the turns."""
        c = self.c
        look = self._front_look_height()
        wide = 0.0 if look is None else c.relocate_front_look_time
        turns = wide + float(np.linalg.norm(self._relocate_from)) / c.approach_speed + c.relocate_look_time
        if elapsed < wide:
            return 'look', 'front', look, 0.0
        if elapsed < turns:
            return 'wide', 'bottom', c.search_wide_altitude, wide
        turn = c.search_climb_time + self._turn_time(c.search_yaw_rate)
        k = int((elapsed - turns) // turn)
        height = (c.search_far_altitude, c.search_mid_altitude, c.search_low_altitude)[k % 3]
        return 'turn', 'front', height, turns + k * turn + c.search_climb_time

    def _front_look_height(self) -> float | None:
        """The search height from which the front camera best reads a pad as far off as the estimate put it when
        the relocation began (the marker reads about 12 degrees below the horizon, bench_search_view); None when
        it is nearer than 1.2 m, where the front camera does not read it from any of them."""
        ahead = float(np.linalg.norm(self._relocate_from)) - FRONT_CAMERA_AHEAD
        if ahead < FRONT_NEAREST - FRONT_CAMERA_AHEAD:
            return None
        heights = (self.c.search_far_altitude, self.c.search_mid_altitude, self.c.search_low_altitude)
        return min(heights, key=lambda h: abs(math.atan2(h, ahead) - FRONT_READ_BELOW))

    def _descend(self, t, est, drone_state):
        if self._timed_out(t, self.c.descend_timeout) or est is None:
            return HOVER
        if self._lost(t, est):
            return self._retry(t, 'marker lost during the descent')
        c = self.c
        error = float(np.linalg.norm(est.position[:2] + self._pad_lead(est)))  # off the point held (a moving pad's lead)
        if error > c.retreat_radius:
            return self._retry(t, f'{100 * error:.0f} cm off the pad')
        z = est.position[2]
        gate = self._gate(est)
        if z < c.cutoff_height and gate is None:
            self._enter(Phase.TOUCHDOWN, t, f'centred at {z:.2f} m ({100 * error:.1f} cm, '
                                        f'{100 * float(np.linalg.norm(est.velocity[:2])):.0f} cm/s)')
            return HOVER
        scale = float(np.clip(1.0 - error / (1.5 * c.acceptance_radius), 0.0, 1.0))
        if est.sigma > c.descend_sigma_max:
            scale = 0.0  # pause: not sure enough where the pad is
        # Slow to final_descent_rate at the cut-off height (the climb rate follows its command within about a
        # second). Near it, go on only through an open gate; else hold just above it and re-centre.
        rate = min(c.descent_rate, c.final_descent_rate + (z - c.cutoff_height) / c.vz_response) * scale
        if gate is not None and z < c.cutoff_height + c.final_descent_rate * c.vz_response:
            self._centring_since = self._centring_since or t
            if t - self._centring_since > c.centre_timeout:
                self._gate_failures += 1
                return self._retry(t, f'not centred at the cut-off height within {c.centre_timeout:.0f} s ({gate})')
            rate = -float(np.clip(c.kp_z * (c.cutoff_height + 0.02 - z), -c.descent_rate, c.descent_rate))
        # Over a moving pad, hold where the landing will end on it: ahead by how far it drives on to the contact.
        target = self._in_view(est, z)
        target[:2] -= self._pad_lead(est)
        return self._fly(est, target, self._pad_yaw(est), climb_rate=-rate)

    def _gate(self, est: Estimate) -> str | None:
        """Why the drone may not go down through the cut-off height yet (None: it may): where its landing will end
        (the estimate led by its velocity over touchdown_lead) is off the hold point, it moves, or the estimate
        has had no recent fix."""
        c = self.c
        ends_at = est.position[:2] - self._in_view(est, 0.0)[:2] + self._carried(est)
        speed = float(np.linalg.norm(est.velocity[:2]))
        radius = c.touchdown_radius * (1.0 + 0.5 * self._gate_failures)  # wider after each gate that timed out
        if float(np.linalg.norm(ends_at)) >= radius:
            return f'{100 * float(np.linalg.norm(ends_at)):.1f} cm off'
        if speed >= c.touchdown_speed:
            return f'{100 * speed:.0f} cm/s'
        if est.sigma > c.touchdown_sigma:
            return f'sigma {100 * est.sigma:.1f} cm'
        return None

    def _touchdown(self, t, est, drone_state):
        """Down from the cut-off height at final_descent_rate, holding the position on the filter, and the land
        command at land_height, where the drone's own landing manoeuvre has only centimetres to fall."""
        if drone_state == 'landed':
            self._enter(Phase.LANDED, t, 'the drone reports landed')
            return HOVER
        if est is None and self._land_sent_at is None:  # no estimate: hover (a dropped link is caught a second
            self._stale_since = self._stale_since or t  # later), and land if it stays gone (the filter is)
            if t - self._stale_since < TOUCHDOWN_BLIND:
                return HOVER
        self._stale_since = None
        off = 0.0 if est is None else float(np.linalg.norm(est.position[:2] + self._pad_lead(est)))
        if self._land_sent_at is None and off > self.c.touchdown_retreat:  # pushed off the pad on the way down
            return self._retry(t, f'{100 * off:.0f} cm off the pad in the touchdown')  # (a link drop): align again
        overdue = t - self.since > self.c.touchdown_timeout  # the floor stopped a descent the height missed
        if self._land_sent_at is None and (est is None or overdue or self._height_ahead(est) < self.c.land_height):
            self._actions.append(Action.LAND)
            self._land_sent_at = t
        if self._land_sent_at is None:  # the hold point's view offset shrinks to nothing on the way down
            c = self.c
            middle = 0.5 * (c.cutoff_height + c.land_height)  # then still over the centre for the last of it
            share = float(np.clip((est.position[2] - middle) / (c.cutoff_height - middle), 0.0, 1.0))
            target = self._in_view(est, 0.0) * share
            # Steer where the landing will end: the drone's own manoeuvre carries its velocity on, so the point
            # held over the pad is the estimate led by its velocity (4 cm/s at the land command carried 1.4 cm),
            # and ahead of a moving pad by how far it drives on until the skids touch it.
            target[:2] -= self._carried(est)
            return self._fly(est, target, self._pad_yaw(est), climb_rate=-c.final_descent_rate)
        if t - self._land_sent_at > self.c.touchdown_timeout:
            self._actions.append(Action.LAND)  # ask again
            self._land_sent_at = t
        return HOVER

    # Helpers ------------------------------------------------------------------------------------------------------

    def _carried(self, est: Estimate) -> np.ndarray:
        """Where the landing manoeuvre takes the drone against the pad, from where it is at the land command: it
        carries its velocity over the floor on for touchdown_lead, while the pad drives on for contact_time."""
        return self.c.touchdown_lead * est.velocity[:2] + self._pad_lead(est)

    def _pad_lead(self, est: Estimate) -> np.ndarray:
        """The part of _carried a moving pad gives, the drone keeping pace with it: the manoeuvre carries the pad's
        velocity on for touchdown_lead, while the pad drives on for contact_time (zero for a still pad)."""
        return (self.c.touchdown_lead - self.c.contact_time) * est.pad_velocity

    def _height_ahead(self, est: Estimate) -> float:
        """The height land_lead from now, on the descent rate: a land command sent at a height reached after it
        arrives would find the skids on the floor."""
        return float(est.position[2] + self.c.land_lead * min(est.velocity[2], 0.0))

    def _in_view(self, est: Estimate, height: float) -> np.ndarray:
        """Where to hold so that the pad sits in the middle of the bottom image (which looks a little ahead): low
        down, that keeps the whole marker in view a few centimetres longer."""
        ahead = self.c.view_ahead * max(est.position[2], 0.0)
        return np.array([-ahead * math.cos(est.yaw), -ahead * math.sin(est.yaw), height])

    def _in_front_view(self, est: Estimate) -> bool:
        """Whether, by the estimate, the pad lies inside the front camera's view: ahead of it, no farther below
        its axis than front_view_down (tilted by the pitch the last command asked for: nose down to speed up looks
        lower) and no farther to the side than front_view_side."""
        pitch = self._sent.forward * self.c.limits.euler_angle_max
        to_pad = -est.position
        ahead = math.cos(est.yaw) * to_pad[0] + math.sin(est.yaw) * to_pad[1] - FRONT_CAMERA_AHEAD
        side = -math.sin(est.yaw) * to_pad[0] + math.cos(est.yaw) * to_pad[1]
        if ahead <= 0.0:
            return False
        return (math.atan2(max(est.position[2], 0.0), ahead) < self.c.front_view_down + pitch
                and math.atan2(abs(side), ahead) < self.c.front_view_side)

    def _in_bottom_view(self, est: Estimate) -> bool:
        """Whether, by the estimate, the bottom camera has the whole pad in view."""
        return float(np.linalg.norm(est.position[:2])) < self.c.bottom_view * max(est.position[2], 0.0)

    def _lost(self, t: float, est: Estimate) -> bool:
        if est.sigma <= self.c.lost_sigma:
            self._lost_since = None
            return False
        self._lost_since = self._lost_since or t
        return t - self._lost_since >= self.c.lost_hold

    def _unseen(self, t: float, est: Estimate) -> bool:
        """Whether, for lost_hold, the estimate has put the pad in the bottom view and the filter had no fix (its
        sigma above unseen_sigma)."""
        if est.sigma <= self.c.unseen_sigma or not self._in_bottom_view(est):
            self._unseen_since = None
            return False
        self._unseen_since = self._unseen_since or t
        return t - self._unseen_since >= self.c.lost_hold

    def _retry(self, t: float, why: str, then: Phase = Phase.ALIGN) -> Command:
        """Another try (align again, or relocate) while retries last; abort when they are used up."""
        self.retries += 1
        if self.retries > self.c.max_retries:
            self._enter(Phase.ABORTED, t, f'{why}; {self.c.max_retries} retries used')
        else:
            self._enter(then, t, f'{why}: retry {self.retries} of {self.c.max_retries}')
        return HOVER

    def _pad_yaw(self, est: Estimate) -> float | None:
        if not self.c.align_yaw:
            return None
        return round(est.yaw / (math.pi / 2)) * (math.pi / 2)  # the nearest of the pad's axes

    def _fly(self, est: Estimate, target: np.ndarray, yaw: float | None, climb_rate: float | None = None,
             speed: float | None = None, yaw_rate: float | None = None, max_turn: float | None = None) -> Command:
        """PID towards target (landing_pad), facing yaw (None: keep) or turning at yaw_rate, at climb_rate (None:
        hold target height), no faster than speed (None: approach_speed), turning towards yaw no faster than
        max_turn (rad/s; None: as fast as kp_yaw asks)."""
        c = self.c
        error = target[:2] - est.position[:2]
        norm = float(np.linalg.norm(error))
        near = norm < c.integral_zone
        # Stiff over the pad, to hold it against the wind; soft in transit, so the drone does not pitch hard
        # enough to lose the marker from the front camera or to blur it.
        pids = self.pid if self.phase in HOLDING and near else self.transit_pid
        kp, kd = pids[0].g.kp, pids[0].g.kd
        limit = (c.approach_speed if speed is None else speed) * kd / max(kp, 1e-9)  # asks for that speed
        if norm > limit:
            error = error * (limit / norm)
        accel = np.array([pids[i].step(error[i], est.velocity[i], self._dt, integrate=near) for i in (0, 1)])
        self._remember(self._last_t or 0.0, accel)
        accel = accel + est.pad_accel  # a turning pad's velocity bends: the drone's with it
        if climb_rate is None:
            climb_rate = float(np.clip(c.kp_z * (target[2] - est.position[2]), -c.limits.control_vz_max,
                                       c.limits.control_vz_max))
        if yaw_rate is None:
            yaw_rate = 0.0 if yaw is None else c.kp_yaw * math.remainder(yaw - est.yaw, 2 * math.pi)
            if max_turn is not None:
                yaw_rate = float(np.clip(yaw_rate, -max_turn, max_turn))
        # The tilt acts on the velocity over the floor: a moving pad's is fed forward, held with no error left.
        return to_command(accel, est.ground_velocity, est.yaw, climb_rate, yaw_rate, c.limits)
