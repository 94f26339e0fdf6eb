"""The landing as a state machine. Each phase has an entry condition, an exit condition and a timeout:

  idle --start--> takeoff (if landed) --flying--> search --pad estimated--> approach --close, or the pad leaves the
  front view--> align --centred and still--> descend --centred and slow at the cut-off height--> touchdown --landed-->
  landed; relocate (from approach or align) --found again--> approach or align

- search: the marker was never seen. A look ahead with the front camera (`search_look_time`), then over where the
  drone is: a full turn with the front camera at the far and the middle heights (each sees the marker in its own
  band of distances: most pads nearby are 1.6-4 m off), a climb to `search_wide_altitude` turning with the bottom
  camera, whose footprint then covers the floor within about a metre all round, and a front turn at the low height;
  over and over until the filter has a pad. The turns go in steps, fast between looks and still for each look
  (`search_pause_time`). The drone holds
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
  longer than `link_loss_time`, battery low, farther than `geofence` from where the landing began by the drone's
  own dead reckoning); the failsafe lands in place or hovers.

A pad that moves (landing/pad's motion in the estimate; zero for a still pad): guidance works on the drone against
the pad (position, velocity), and its tilt on the velocity over the floor, so the pad's velocity is fed forward in
every phase and the approach flies the intercept; a turning pad's acceleration is added. The descent and the
touchdown hold ahead of the pad by how far it drives on from the land command to the contact, and the touchdown
gate takes the speed against the pad.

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
Nothing here imports rclpy; node.py feeds it landing/odom, landing/pad, ardrone/state, the battery, the sonar and the
drone's flow velocity, and sends what it decides. The phases are split by what they do: config.py (every tunable),
estimate.py (what it flies on), states.py (the phases, actions, decisions), search.py (search, relocate, dead
reckoning), descent.py (descend, its gate, touchdown); here the loop, the approach, align and the shared helpers.
"""
from __future__ import annotations

import math
from collections import deque

import numpy as np

from .config import ControllerConfig
from .descent import DescentPhases
from .estimate import Estimate
from .guidance import HOVER, Command, Pid, PidGains, RateLimiter, tilt_command, to_command
from .search import SearchPhases
from .states import BOTTOM_REACH, FLYING_ON_ESTIMATE, FRONT_CAMERA_AHEAD, HOLDING, Action, Decision, Phase

__all__ = ['Action', 'ControllerConfig', 'Decision', 'Estimate', 'LandingController', 'Phase']


class LandingController(SearchPhases, DescentPhases):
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
        self._search_altitude: float | None = None  # m, the sonar's height when the search began
        self._travelled = np.zeros(2)  # m, dead-reckoned from where the landing began (the geofence), the same way
        self._centring_since: float | None = None
        self._land_sent_at: float | None = None
        self._gate_failures = 0
        self._asked: deque[tuple[float, np.ndarray]] = deque()  # (t, horizontal acceleration asked for), pad frame
        self._sent = HOVER  # the command sent last (its pitch tilts the front view)
        self._relocate_from: np.ndarray | None = None  # where a relocation began, by the estimate (landing_pad)
        self._link_lost_since: float | None = None  # when the IMU went quiet or ardrone/state said disconnected
        self._stale_since: float | None = None  # when the touchdown's estimate went missing
        self._fast_since: float | None = None  # since when the pad has been too fast to land on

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
        self._fast_since = None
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
        failure = self._failure(drone_state, battery) or self._too_fast_for_long(t, fresh)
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

    def _too_fast(self, est: Estimate | None) -> str | None:
        """Why the pad is too fast to land on (None: it is not): keeping up with its speed and its acceleration
        (a turn's included) takes more than pad_follow_tilt of the tilt limit."""
        if est is None:
            return None
        speed, accel = float(np.linalg.norm(est.pad_velocity)), float(np.linalg.norm(est.pad_accel))
        demand = tilt_command(accel, speed, self.c.limits)
        if demand <= self.c.pad_follow_tilt:
            return None
        return (f'the pad drives at {speed:.1f} m/s, accelerating or turning at {accel:.1f} m/s^2: keeping up takes '
                f'{100 * demand:.0f} % of the tilt limit (pad_follow_tilt {100 * self.c.pad_follow_tilt:.0f} %)')

    def _too_fast_for_long(self, t: float, est: Estimate | None) -> str | None:
        """An abort's reason once the pad has stayed too fast to land on for fast_pad_timeout."""
        if self.phase not in FLYING_ON_ESTIMATE + (Phase.TOUCHDOWN,) or self._too_fast(est) is None:
            self._fast_since = None
            return None
        self._fast_since = self._fast_since or t
        if t - self._fast_since < self.c.fast_pad_timeout:
            return None
        return f'{self._too_fast(est)} for {self.c.fast_pad_timeout:.0f} s: too fast to land on'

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
            self._search_offset, self._search_altitude = np.zeros(2), self._altitude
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
        if still and est.sigma < self.c.descend_sigma_max and t - self._still_since >= self.c.still_time \
                and self._fast_since is None:  # a pad too fast to land on is followed, not descended on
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
