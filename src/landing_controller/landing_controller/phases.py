"""The landing as a state machine. Each phase has an entry condition, an exit condition and a timeout:

  idle --start--> takeoff (if landed) --flying--> search --pad estimated--> approach --close, or the pad leaves the
  front view--> align --centred and still--> descend --below the cut-off height--> touchdown --landed--> landed

- search: the marker was never seen: at three heights in turn (low, where the front camera sees the nearest pads;
  middle, where it sees the far ones; high, where the bottom camera's footprint is widest), a full turn with the
  front camera and a look down with the bottom one, until the filter has a pad.
- approach: front camera; fly to a point above the pad at the approach height, facing it.
- align: bottom camera; fly over the pad and hold there, yaw along the pad's axes if asked (once the bottom camera
  sees the pad, not on dead reckoning); when the estimate says the bottom camera should see the pad (within
  `bottom_view` x height of it) but its covariance keeps growing (it does not), or after `blind_time` without
  seeing it, relocate (a retry): climb to the search height over where the pad should be, where the footprint is
  larger, then fly squares growing around it.
- descend: only inside the acceptance radius, only slowly, and only while the estimate is sure; the descent rate is
  scaled by the error; outside the retreat radius it climbs back to align (a retry).
- touchdown: below the cut-off height, the land command (the ground effect makes the last centimetres uncontrollable).
- aborted: from anywhere, by request or by failure (timeout, too many retries, drone in emergency or disconnected,
  battery low); the failsafe lands in place or hovers.

Loss handling: no estimate for `estimate_timeout` -> hover; marker lost (covariance above `lost_sigma`) during align
or descend -> hold `lost_hold` s, then relocate or align again, up to `max_retries` times in all.
Nothing here imports rclpy; node.py feeds it landing/odom, ardrone/state and the battery, and sends what it decides.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .guidance import HOVER, Command, DroneLimits, Pid, PidGains, RateLimiter, to_command


@dataclass
class Estimate:
    """What landing/odom says: position and velocity in landing_pad, yaw, horizontal position sigma, stamp."""

    t: float
    position: np.ndarray
    velocity: np.ndarray
    yaw: float
    sigma: float


@dataclass
class ControllerConfig:
    approach_altitude: float = 0.75      # m
    search_altitude: float = 1.5         # m
    switch_distance: float = 0.9         # m: horizontal distance at which the bottom camera takes over
    acceptance_radius: float = 0.08      # m: descend only inside
    retreat_radius: float = 0.25         # m: climb back to align outside
    still_speed: float = 0.12            # m/s: descend only slower than this
    still_time: float = 0.4              # s
    descent_rate: float = 0.5            # m/s at zero error
    cutoff_height: float = 0.22          # m: land command below
    approach_speed: float = 0.9          # m/s, largest horizontal speed asked for
    kp: float = 1.4
    ki: float = 0.15
    kd: float = 1.7
    integral_limit: float = 0.4          # m/s^2 of the integral's contribution
    integral_zone: float = 0.3           # m: the integral trims the hover near its target, not the transit to it
    max_accel: float = 1.5               # m/s^2
    kp_z: float = 1.2
    kp_yaw: float = 1.5
    align_yaw: bool = True
    search_yaw_rate: float = 0.6         # rad/s
    search_bottom_time: float = 2.0      # s of looking down with the bottom camera after each turn
    search_climb_time: float = 2.5       # s to reach the next search height
    search_low_altitude: float = 0.45    # m: the first search height (the front camera sees pads from 1.3 m)
    search_mid_altitude: float = 1.0     # m: the second (it sees pads 2.8-4.5 m away, under 21.5 deg and tall enough)
    sigma_known: float = 0.15            # m: the pad is known when the position sigma is below this
    descend_sigma_max: float = 0.04      # m: never descend on a vaguer estimate
    lost_sigma: float = 0.08             # m: the marker counts as lost above this
    lost_hold: float = 1.0               # s
    unseen_sigma: float = 0.03           # m: above this the filter has had no fix for a while (a fix gives <0.01)
    bottom_view: float = 0.15            # m of footprint radius per m of height where the bottom camera sees a pad
    blind_time: float = 2.5              # s: align flies to the pad on dead reckoning this long at most
    relocate_step: float = 0.25          # m: how much each relocation square grows
    relocate_leg_time: float = 2.5       # s per corner of the relocation squares
    max_retries: int = 3
    estimate_timeout: float = 0.3        # s
    takeoff_timeout: float = 10.0
    search_timeout: float = 60.0
    approach_timeout: float = 30.0
    align_timeout: float = 20.0
    relocate_timeout: float = 30.0       # two squares and most of a third
    descend_timeout: float = 20.0
    touchdown_timeout: float = 6.0
    battery_min: float = 0.15            # fraction: below, land now
    geofence: float = 5.0                # m: farther than this from the pad (by the estimate) -> abort
    failsafe: str = 'land'               # land (in place) or hover
    command_rate_limit: float = 4.0      # command fraction per second
    limits: DroneLimits = field(default_factory=DroneLimits)


@dataclass
class Decision:
    """What to do now: the command, one-shot actions (takeoff, land, camera_front, camera_bottom), the phase."""

    command: Command
    actions: list[str]
    phase: str
    reason: str = ''


class LandingController:
    """Call start() (or abort()), then step() at the control rate with the latest observations."""

    def __init__(self, config: ControllerConfig = ControllerConfig()):
        self.c = c = config
        gains = PidGains(c.kp, c.ki, c.kd, c.integral_limit, c.max_accel)
        self.pid = [Pid(gains), Pid(gains)]
        self.limiter = RateLimiter(c.command_rate_limit)
        self.phase = 'idle'
        self.since = 0.0
        self.retries = 0
        self.history: list[tuple[float, str, str]] = []
        self.reason = ''
        self._actions: list[str] = []
        self._start_requested = False
        self._abort_reason: str | None = None
        self._still_since: float | None = None
        self._lost_since: float | None = None
        self._unseen_since: float | None = None
        self._last_t: float | None = None
        self._dt = 0.0
        self._camera = 'front'
        self._altitude: float | None = None

    # Requests -----------------------------------------------------------------------------------------------------

    def start(self) -> bool:
        if self.phase not in ('idle', 'landed', 'aborted'):
            return False
        self._start_requested = True
        return True

    def abort(self, reason: str = 'abort requested') -> None:
        self._abort_reason = reason

    # The loop -----------------------------------------------------------------------------------------------------

    def step(self, t: float, estimate: Estimate | None, drone_state: str | None,
             battery: float | None = None, altitude: float | None = None) -> Decision:
        """One control tick; altitude is the sonar's (m), used only while searching (no estimate yet)."""
        self._altitude = altitude
        dt = 0.0 if self._last_t is None else max(0.0, t - self._last_t)
        self._last_t = t
        self._dt = dt
        self._actions = []
        fresh = estimate if estimate is not None and t - estimate.t <= self.c.estimate_timeout else None
        failure = self._failure(drone_state, battery)
        if fresh is not None and np.linalg.norm(fresh.position[:2]) > self.c.geofence and self.phase in (
                'approach', 'align', 'relocate', 'descend'):
            failure = f'{np.linalg.norm(fresh.position[:2]):.1f} m from the pad: outside the geofence'
        if failure and self.phase not in ('idle', 'landed', 'aborted'):
            self._enter('aborted', t, failure)
        elif self._abort_reason and self.phase not in ('idle', 'landed', 'aborted'):
            self._enter('aborted', t, self._abort_reason)
        self._abort_reason = None
        if self._start_requested:
            self._start_requested = False
            self.retries = 0
            self._enter('takeoff' if drone_state in (None, 'landed') else 'search', t, 'start requested')
        command = getattr(self, '_' + self.phase)(t, fresh, drone_state)
        if command is not HOVER and fresh is None and self.phase in ('approach', 'align', 'relocate', 'descend'):
            command = HOVER  # never fly on an estimate that is stale
        return Decision(self.limiter.step(command, dt), self._actions, self.phase, self.reason)

    def _failure(self, drone_state: str | None, battery: float | None) -> str | None:
        if drone_state in ('emergency', 'disconnected'):
            return f'drone {drone_state}'
        if battery is not None and battery < self.c.battery_min:
            return f'battery low ({100 * battery:.0f} %)'
        return None

    def _enter(self, phase: str, t: float, reason: str) -> None:
        if phase == 'aborted':
            self._actions.append('land' if self.c.failsafe == 'land' else 'hover')
        if phase == 'takeoff':
            self._actions.append('takeoff')
        if phase == 'search' or (phase == 'approach' and self._camera != 'front'):  # search: whatever the stream shows
            self._actions.append('camera_front')
            self._camera = 'front'
        if phase == 'align' and self._camera != 'bottom':
            self._actions.append('camera_bottom')
            self._camera = 'bottom'
        if phase == 'touchdown':
            self._actions.append('land')
        self.history.append((t, phase, reason))
        self.phase, self.since, self.reason = phase, t, reason
        self._still_since = self._lost_since = self._unseen_since = None
        for pid in self.pid:
            pid.reset()

    def _timed_out(self, t: float, limit: float) -> bool:
        if t - self.since > limit:
            self.retries += 1 if self.phase in ('align', 'relocate', 'descend') else 0
            self._enter('aborted', t, f'{self.phase} timed out after {limit:.0f} s')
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
            self._enter('search', t, 'airborne')
        elif self._timed_out(t, self.c.takeoff_timeout):
            pass
        return HOVER

    def _search(self, t, est, drone_state):
        if est is not None and est.sigma < self.c.sigma_known:
            self._enter('approach' if self._camera == 'front' else 'align', t, f'pad seen ({self._camera} camera)')
            return HOVER
        if self._timed_out(t, self.c.search_timeout):
            return HOVER
        # At each search height in turn (low, middle, high; by the sonar): a full turn with the front camera, then a
        # look straight down with the bottom camera. The front camera looks at most 21.5 deg down: low, it sees the
        # nearest pads; higher, far pads look less foreshortened; high, the bottom camera's footprint is widest.
        turn = 2 * math.pi / self.c.search_yaw_rate
        stage = turn + self.c.search_bottom_time + self.c.search_climb_time
        k, into = divmod(t - self.since, stage)
        height = (self.c.search_low_altitude, self.c.search_mid_altitude, self.c.search_altitude)[int(k) % 3]
        climb = 0.0
        if self._altitude is not None:
            climb = float(np.clip(self.c.kp_z * (height - self._altitude), -self.c.limits.control_vz_max,
                                  self.c.limits.control_vz_max))
        if into < self.c.search_climb_time:
            camera, yaw_rate = self._camera, 0.0
        elif into < self.c.search_climb_time + turn:
            camera, yaw_rate = 'front', self.c.search_yaw_rate
        else:
            camera, yaw_rate = 'bottom', 0.0
        if camera != self._camera:
            self._camera = camera
            self._actions.append('camera_' + camera)
        return Command(0.0, 0.0, float(np.clip(climb / self.c.limits.control_vz_max, -1, 1)),
                       float(np.clip(yaw_rate / self.c.limits.control_yaw, -1, 1)))

    def _approach(self, t, est, drone_state):
        if self._timed_out(t, self.c.approach_timeout) or est is None:
            return HOVER
        offset = -est.position[:2]
        distance = float(np.linalg.norm(offset))
        if distance < self.c.switch_distance or (est.sigma > self.c.lost_sigma and distance < 2.0):
            self._enter('align', t, 'close to the pad' if distance < self.c.switch_distance else
                        'the pad left the front view')
            return HOVER
        facing = math.atan2(offset[1], offset[0])
        return self._fly(est, np.array([0.0, 0.0, self.c.approach_altitude]), facing)

    def _align(self, t, est, drone_state):
        if self._timed_out(t, self.c.align_timeout) or est is None:
            return HOVER
        if self._unseen(t, est):  # the estimate is wrong: the pad should be in view
            return self._retry(t, 'the bottom camera does not see the pad where it should be', then='relocate')
        if self._lost(t, est) and t - self._lost_since >= self.c.blind_time:
            return self._retry(t, 'the bottom camera does not see the pad', then='relocate')
        error = float(np.linalg.norm(est.position[:2]))
        still = error < self.c.acceptance_radius and np.linalg.norm(est.velocity[:2]) < self.c.still_speed
        self._still_since = (self._still_since or t) if still else None
        if still and est.sigma < self.c.descend_sigma_max and t - self._still_since >= self.c.still_time:
            self._enter('descend', t, 'centred and still')
            return HOVER
        # Keep the heading while flying blind: turning then adds to the dead-reckoning error (a run turned 0.6 rad
        # over the blind stretch and arrived 25 cm off, its flow bias estimate spoilt by the correcting fix).
        yaw = self._pad_yaw(est) if est.sigma <= self.c.lost_sigma else None
        return self._fly(est, np.array([0.0, 0.0, self.c.approach_altitude]), yaw)

    def _relocate(self, t, est, drone_state):
        if est is not None and est.sigma < self.c.lost_sigma * 0.75:
            self._enter('align', t, 'pad found again')
            return HOVER
        if self._timed_out(t, self.c.relocate_timeout) or est is None:
            return HOVER
        # Climb over where the pad should be (the footprint grows with height), then the corners of squares growing
        # by relocate_step: a square's side stays within the bottom footprint at the search height, so nothing is
        # skipped.
        leg = int((t - self.since) / self.c.relocate_leg_time)
        ring = 0 if leg == 0 else 1 + (leg - 1) // 4
        corner = [(0, 0), (1, 1), (-1, 1), (-1, -1), (1, -1)][0 if leg == 0 else 1 + (leg - 1) % 4]
        size = self.c.relocate_step * ring
        target = np.array([size * corner[0], size * corner[1], self.c.search_altitude])
        return self._fly(est, target, self._pad_yaw(est))

    def _descend(self, t, est, drone_state):
        if self._timed_out(t, self.c.descend_timeout) or est is None:
            return HOVER
        if self._lost(t, est):
            return self._retry(t, 'marker lost during the descent')
        error = float(np.linalg.norm(est.position[:2]))
        if error > self.c.retreat_radius:
            return self._retry(t, f'{100 * error:.0f} cm off the pad')
        if est.position[2] < self.c.cutoff_height:
            self._enter('touchdown', t, f'below {self.c.cutoff_height:.2f} m')
            return HOVER
        scale = float(np.clip(1.0 - error / (1.5 * self.c.acceptance_radius), 0.0, 1.0))
        if est.sigma > self.c.descend_sigma_max:
            scale = 0.0  # pause: not sure enough where the pad is
        climb = -self.c.descent_rate * scale
        return self._fly(est, np.array([0.0, 0.0, est.position[2]]), self._pad_yaw(est), climb_rate=climb)

    def _touchdown(self, t, est, drone_state):
        if drone_state == 'landed':
            self._enter('landed', t, 'the drone reports landed')
        elif t - self.since > self.c.touchdown_timeout:
            self._actions.append('land')  # ask again
            self.since = t
        return HOVER

    # Helpers ------------------------------------------------------------------------------------------------------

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

    def _retry(self, t: float, why: str, then: str = 'align') -> Command:
        """Another try (align again, or relocate) while retries last; abort when they are used up."""
        self.retries += 1
        if self.retries > self.c.max_retries:
            self._enter('aborted', t, f'{why}; {self.c.max_retries} retries used')
        else:
            self._enter(then, t, f'{why}: retry {self.retries} of {self.c.max_retries}')
        return HOVER

    def _pad_yaw(self, est: Estimate) -> float | None:
        if not self.c.align_yaw:
            return None
        return round(est.yaw / (math.pi / 2)) * (math.pi / 2)  # the nearest of the pad's axes

    def _fly(self, est: Estimate, target: np.ndarray, yaw: float | None, climb_rate: float | None = None) -> Command:
        """PID towards target (landing_pad), facing yaw (None: keep), at climb_rate (None: hold target height)."""
        c = self.c
        error = target[:2] - est.position[:2]
        norm = float(np.linalg.norm(error))
        limit = c.approach_speed * c.kd / c.kp  # the error that asks for approach_speed at equilibrium
        if norm > limit:
            error = error * (limit / norm)
        near = norm < c.integral_zone
        accel = np.array([self.pid[i].step(error[i], est.velocity[i], self._dt, integrate=near) for i in (0, 1)])
        if climb_rate is None:
            climb_rate = float(np.clip(c.kp_z * (target[2] - est.position[2]), -c.limits.control_vz_max,
                                       c.limits.control_vz_max))
        yaw_rate = 0.0 if yaw is None else c.kp_yaw * math.remainder(yaw - est.yaw, 2 * math.pi)
        return to_command(accel, est.velocity, est.yaw, climb_rate, yaw_rate, c.limits)
