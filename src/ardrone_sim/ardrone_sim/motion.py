"""AR.Drone 2.0 flight under its own inner controller, as the protocol reference describes it (tum_ardrone's model):
first-order tilt towards the commanded fraction of euler_angle_max, horizontal speed dv/dt = c1 (c2 sin(tilt) - v)
(v relative to the air, so a gust pushes the drone until its controller leans against it),
vertical speed and yaw rate following their commands, and hover (PCMD flag 0) braking on the drone's own velocity
estimate: its optical flow, whose error (`flow_error`) makes a hovering or landing drone drift. Gusts enter as an
acceleration (`disturbance`). Near the floor the ground effect slows the descent (the protocol reference: below about
0.2 m the drone is hard to control; the paper cut the motors there).
Drone conventions throughout (negative pitch = nose down = forward, negative roll = left); the state is kept in a
world frame with z up (x forward and y left of the drone's starting heading).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

G = 9.80665
GROUND_EFFECT_TAU = 0.3  # s: how quickly the ground effect's extra thrust brakes a descent
BASE_LINK_HEIGHT = 0.05  # m: base_link (the cameras, the sonar) above the skids; the model's height is the skids'


@dataclass
class Limits:
    """The drone's configured limits (its euler_angle_max, control_vz_max, control_yaw, altitude_max and
    altitude_min: flying, the firmware holds the skids no lower than that; only its landing manoeuvre goes below)."""
    euler_angle_max: float = 0.21      # rad
    control_vz_max: float = 0.7        # m/s
    control_yaw: float = 1.75          # rad/s
    altitude_max: float = 3.0          # m
    altitude_min: float = 0.05         # m (control:altitude_min, 50 mm, the SDK's default)


@dataclass
class Dynamics:
    """The motion model's time constants and speed coefficients (sin(tilt) to speed)."""
    tilt_tau: float = 0.12
    c1: float = 0.58
    vz_tau: float = 0.8
    yaw_tau: float = 0.1
    hover_gain: float = 0.35           # rad of tilt per m/s of speed when braking in hover
    takeoff_height: float = 0.8
    takeoff_speed: float = 0.7
    landing_speed: float = 0.5
    ground_effect_height: float = 0.0  # m above the floor where the ground effect starts (0: none)
    ground_effect_slowdown: float = 0.6  # how hard the extra thrust brakes a descent at the floor (see _ground_effect)


@dataclass
class DroneState:
    """Position, velocity and attitude of the simulated drone, in the pad's frame."""
    position: np.ndarray = field(default_factory=lambda: np.zeros(3))
    velocity: np.ndarray = field(default_factory=lambda: np.zeros(3))   # world frame
    acceleration: np.ndarray = field(default_factory=lambda: np.zeros(3))  # world frame, of the last step
    phi: float = 0.0      # roll, rad (drone sign)
    theta: float = 0.0    # pitch, rad (drone sign)
    psi: float = 0.0      # yaw, rad (drone sign: positive turns right)
    yaw_rate: float = 0.0
    phi_rate: float = 0.0    # rad/s, of the last step
    theta_rate: float = 0.0  # rad/s, of the last step
    mode: str = 'landed'  # landed, taking_off, flying, hovering, landing, emergency


class MotionModel:
    """Steps the drone's state; commands are PCMD fractions and the REF take-off/emergency bits."""

    def __init__(self, limits: Limits = Limits(), dynamics: Dynamics = Dynamics(), start=(0.0, 0.0, 0.0),
                 yaw: float = 0.0):
        self.limits, self.dyn = limits, dynamics
        self.state = DroneState(position=np.array(start, float), psi=-yaw)
        self.wind = np.zeros(2)  # m/s, the air's velocity in the world frame: drag pulls the drone towards it
        self.disturbance = np.zeros(2)  # m/s^2, gust acceleration in the world frame
        self.flow_error = np.zeros(2)  # m/s, error of the drone's own velocity estimate, body forward and left
        if start[2] > 0.0:
            self.state.mode = 'hovering'

    @property
    def c2(self) -> float:
        """The speed model's c2 (acceleration = c1 (c2 sin(tilt) - speed)): G / c1."""
        return G / self.dyn.c1

    def step(self, dt: float, takeoff: bool, pcmd: tuple | None) -> None:
        """Advance by dt under REF's take-off bit and the latest PCMD (flag, roll, pitch, gaz, yaw) or None (hover)."""
        s = self.state
        if s.mode == 'emergency':
            self._fall(dt)
            return
        if s.mode == 'landed':
            if takeoff:
                s.mode = 'taking_off'
            else:
                return
        if not takeoff and s.mode not in ('landing', 'landed'):
            s.mode = 'landing'
        velocity_before = s.velocity.copy()
        hover = pcmd is None or pcmd[0] == 0 or s.mode in ('taking_off', 'landing')
        roll_cmd, pitch_cmd, gaz_cmd, yaw_cmd = (0.0, 0.0, 0.0, 0.0) if hover else pcmd[1:5]
        c, sn = math.cos(-s.psi), math.sin(-s.psi)           # body-yaw -> world (yaw in ROS sign)
        v_forward = c * s.velocity[0] + sn * s.velocity[1]
        v_left = -sn * s.velocity[0] + c * s.velocity[1]
        if hover:  # brake on the drone's own velocity estimate
            seen_forward, seen_left = v_forward + self.flow_error[0], v_left + self.flow_error[1]
            theta_target = float(np.clip(self.dyn.hover_gain * seen_forward, -1, 1)) * self.limits.euler_angle_max
            phi_target = float(np.clip(self.dyn.hover_gain * seen_left, -1, 1)) * self.limits.euler_angle_max
        else:
            theta_target = float(np.clip(pitch_cmd, -1, 1)) * self.limits.euler_angle_max
            phi_target = float(np.clip(roll_cmd, -1, 1)) * self.limits.euler_angle_max
        a = dt / self.dyn.tilt_tau
        theta_before, phi_before = s.theta, s.phi
        s.theta += min(a, 1.0) * (theta_target - s.theta)
        s.phi += min(a, 1.0) * (phi_target - s.phi)
        s.theta_rate, s.phi_rate = (s.theta - theta_before) / dt, (s.phi - phi_before) / dt
        air_forward = v_forward - (c * self.wind[0] + sn * self.wind[1])
        air_left = v_left - (-sn * self.wind[0] + c * self.wind[1])
        acc_forward = self.dyn.c1 * (self.c2 * math.sin(-s.theta) - air_forward)
        acc_left = self.dyn.c1 * (self.c2 * math.sin(-s.phi) - air_left)
        s.velocity[0] += dt * (c * acc_forward - sn * acc_left + self.disturbance[0])
        s.velocity[1] += dt * (sn * acc_forward + c * acc_left + self.disturbance[1])
        vz_target = self._vertical_target(gaz_cmd)
        s.velocity[2] += min(dt / self.dyn.vz_tau, 1.0) * (vz_target - s.velocity[2])
        if s.velocity[2] < 0.0:  # the ground effect's cushion: the extra thrust brakes a descent near the floor
            s.velocity[2] *= max(0.0, 1.0 - dt * (1.0 - self._ground_effect()) / GROUND_EFFECT_TAU)
        s.yaw_rate += min(dt / self.dyn.yaw_tau, 1.0) * (float(np.clip(yaw_cmd, -1, 1)) * self.limits.control_yaw
                                                         - s.yaw_rate)
        s.psi = (s.psi + dt * s.yaw_rate + math.pi) % (2 * math.pi) - math.pi
        s.acceleration = (s.velocity - velocity_before) / dt
        s.position += dt * s.velocity
        if s.position[2] >= self.limits.altitude_max:
            s.position[2] = self.limits.altitude_max
            s.velocity[2] = min(s.velocity[2], 0.0)
        was_above = s.position[2] - dt * s.velocity[2] >= self.limits.altitude_min - 1e-9
        if s.mode in ('flying', 'hovering') and was_above and s.position[2] < self.limits.altitude_min:
            s.position[2] = self.limits.altitude_min  # commanded down to the floor: it holds altitude_min
            s.velocity[2] = 0.0
        if s.mode == 'taking_off' and s.position[2] >= self.dyn.takeoff_height:
            s.mode = 'hovering'
        elif s.mode in ('flying', 'hovering'):
            s.mode = 'hovering' if hover else 'flying'
        if s.position[2] <= 0.0 and s.mode == 'landing':
            self._touch_down()
        elif s.position[2] <= 0.0 and s.mode in ('flying', 'hovering'):
            # Commanded down to the floor: it sits there, flying, until told to land or to climb (no take-off of
            # its own, as a landed drone that still has REF's take-off bit would do).
            s.position[2] = 0.0
            s.velocity[:] = 0.0

    def _vertical_target(self, gaz: float) -> float:
        mode = self.state.mode
        if mode == 'taking_off':
            return self.dyn.takeoff_speed
        if mode == 'landing':
            return -self.dyn.landing_speed
        return float(np.clip(gaz, -1, 1)) * self.limits.control_vz_max

    def _ground_effect(self) -> float:
        """1 above ground_effect_height, falling linearly to 1 - ground_effect_slowdown at the floor: how much of the
        descent the extra thrust leaves (it brakes the actual descent rate, commanded or the landing manoeuvre's)."""
        h = self.dyn.ground_effect_height
        if h <= 0.0 or self.state.position[2] >= h:
            return 1.0
        return 1.0 - self.dyn.ground_effect_slowdown * (1.0 - max(self.state.position[2], 0.0) / h)

    def _touch_down(self) -> None:
        s = self.state
        s.position[2] = 0.0
        s.velocity[:] = 0.0
        s.acceleration[:] = 0.0
        s.phi = s.theta = s.yaw_rate = 0.0
        s.mode = 'landed'

    def _fall(self, dt: float) -> None:
        s = self.state
        if s.position[2] > 0.0:
            s.velocity[2] -= G * dt
            s.position += dt * s.velocity
        if s.position[2] <= 0.0:
            s.position[2] = 0.0
            s.velocity[:] = 0.0

    def emergency(self) -> None:
        """Cut the motors: the drone falls and stays down."""
        self.state.mode = 'emergency'

    def reset_emergency(self) -> None:
        """Clear the emergency once the drone is on the ground."""
        if self.state.mode == 'emergency' and self.state.position[2] <= 0.0:
            self.state.mode = 'landed'

    def specific_force(self) -> np.ndarray:
        """What the accelerometer reads, in the drone's body axes (x forward, y right, z down), m/s^2."""
        s = self.state
        from scipy.spatial.transform import Rotation
        R = Rotation.from_euler('xyz', (s.phi, -s.theta, -s.psi)).as_matrix()  # REP-103 body -> world
        f = R.T @ (s.acceleration + (0.0, 0.0, G))
        return np.array([f[0], -f[1], -f[2]])

    def body_velocity(self) -> np.ndarray:
        """Velocity in the drone's yaw frame, in the drone's convention (vx forward, vy right, vz down), as navdata
        sends it."""
        s = self.state
        c, sn = math.cos(-s.psi), math.sin(-s.psi)
        forward = c * s.velocity[0] + sn * s.velocity[1]
        left = -sn * s.velocity[0] + c * s.velocity[1]
        return np.array([forward, -left, -s.velocity[2]])
