"""Navdata in the drone's conventions -> ROS quantities (REP-103 body frame, SI units), and cmd_vel -> PCMD.

As the ROS 1 driver ardrone_autonomy did: roll = phi, pitch = -theta, yaw = -psi; velocity (vx, -vy, -vz);
acceleration (ax, -ay, -az) with +g on z at rest; gyro (gx, -gy, -gz). cmd_vel carries fractions of the drone's
limits: roll = -linear.y, pitch = -linear.x, gaz = linear.z, yaw = -angular.z, all zero = hover.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from .navdata import Navdata

G = 9.80665


@dataclass(frozen=True)
class Attitude:
    """Roll, pitch and yaw in rad, REP-103 signs."""
    roll: float
    pitch: float
    yaw: float

    def quaternion(self) -> tuple[float, float, float, float]:
        """(x, y, z, w) of R = Rz(yaw) Ry(pitch) Rx(roll)."""
        cr, sr = math.cos(self.roll / 2), math.sin(self.roll / 2)
        cp, sp = math.cos(self.pitch / 2), math.sin(self.pitch / 2)
        cy, sy = math.cos(self.yaw / 2), math.sin(self.yaw / 2)
        return (sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
                cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy)


def attitude(p: Navdata) -> Attitude | None:
    """The drone's attitude from a packet's demo option in REP-103 signs, or None without it."""
    demo = p.options.get('demo')
    if demo is None:
        return None
    return Attitude(math.radians(demo['phi'] / 1000.0), math.radians(-demo['theta'] / 1000.0),
                    math.radians(-demo['psi'] / 1000.0))


def angular_velocity(p: Navdata) -> tuple[float, float, float] | None:
    """The gyros in rad/s, REP-103 body axes, or None without phys_measures."""
    phys = p.options.get('phys_measures')
    if phys is None:
        return None
    gx, gy, gz = phys['phys_gyros']
    return math.radians(gx), math.radians(-gy), math.radians(-gz)


def linear_acceleration(p: Navdata) -> tuple[float, float, float] | None:
    """The accelerometers in m/s^2, REP-103 body axes, or None without phys_measures."""
    phys = p.options.get('phys_measures')
    if phys is None:
        return None
    ax, ay, az = phys['phys_accs']
    return ax * G / 1000.0, -ay * G / 1000.0, -az * G / 1000.0


def velocity(p: Navdata) -> tuple[float, float, float] | None:
    """Body-frame velocity from the drone's optical flow, m/s."""
    demo = p.options.get('demo')
    if demo is None:
        return None
    return demo['vx'] / 1000.0, -demo['vy'] / 1000.0, -demo['vz'] / 1000.0


def sonar_range(p: Navdata) -> float | None:
    """The raw ultrasonic altitude, m (ALTITUDE option); None when the drone does not send it (demo mode)."""
    altitude = p.options.get('altitude')
    return None if altitude is None else altitude['altitude_raw'] / 1000.0


def battery(p: Navdata) -> tuple[float | None, float | None]:
    """(fraction 0..1, volts) where known."""
    demo, raw = p.options.get('demo'), p.options.get('raw_measures')
    percent = None if demo is None else demo['vbat_flying_percentage'] / 100.0
    volts = None if raw is None else raw['vbat_raw'] / 1000.0
    return percent, volts


def state_name(p: Navdata) -> str:
    """landed, flying, hovering, taking_off, landing, emergency, ... (emergency wins over the control state)."""
    if p.bit('emergency'):
        return 'emergency'
    return p.ctrl_state or ('bootstrap' if p.bit('navdata_bootstrap') else 'unknown')


@dataclass(frozen=True)
class Pcmd:
    """One progressive command: fractions of the drone's limits, in its own signs."""
    roll: float
    pitch: float
    gaz: float
    yaw: float
    hover: bool


HOVER = Pcmd(0.0, 0.0, 0.0, 0.0, True)


def pcmd_from_twist(linear_x: float, linear_y: float, linear_z: float, angular_x: float, angular_y: float,
                    angular_z: float) -> Pcmd:
    """ardrone_autonomy's mapping, clamped to [-1, 1]; all six zero = hover. Raises ValueError on NaN or inf."""
    values = (linear_x, linear_y, linear_z, angular_x, angular_y, angular_z)
    if not all(math.isfinite(v) for v in values):
        raise ValueError(f'cmd_vel has a NaN or inf component: {values}')
    if all(v == 0.0 for v in values):
        return HOVER
    clamp = lambda v: max(-1.0, min(1.0, v))  # noqa: E731
    return Pcmd(clamp(-linear_y), clamp(-linear_x), clamp(linear_z), clamp(-angular_z), False)
