"""The controller's parameters without ROS: each ControllerConfig field (and the drone's limits, and the rate) with
its default, description and range, and the config they make. The node declares them; the lockstep run reads the
same names from the YAML."""
from __future__ import annotations

import dataclasses

from .guidance import DroneLimits
from .phases import ControllerConfig

RANGES = {  # parameter: (low, high); every float and int field of ControllerConfig has one
    'approach_altitude': (0.3, 3.0), 'search_altitude': (0.3, 5.0), 'switch_distance': (0.1, 5.0),
    'acceptance_radius': (0.01, 1.0), 'retreat_radius': (0.02, 2.0), 'still_speed': (0.01, 1.0),
    'still_time': (0.0, 10.0), 'descent_rate': (0.05, 1.5), 'cutoff_height': (0.05, 1.0),
    'approach_speed': (0.1, 3.0), 'kp': (0.0, 20.0), 'ki': (0.0, 10.0), 'kd': (0.0, 20.0),
    'integral_limit': (0.0, 5.0), 'integral_zone': (0.0, 10.0), 'max_accel': (0.1, 10.0), 'kp_z': (0.0, 10.0),
    'kp_yaw': (0.0, 10.0),
    'search_yaw_rate': (0.05, 3.0), 'search_climb_time': (0.0, 30.0), 'search_look_time': (0.0, 30.0),
    'search_wide_altitude': (0.3, 3.0), 'search_wide_yaw_rate': (0.05, 3.0), 'search_brake': (0.0, 10.0),
    'search_hold_kp': (0.0, 10.0), 'search_hold_reach': (0.05, 10.0),
    'touchdown_radius': (0.005, 0.5), 'touchdown_speed': (0.005, 1.0), 'touchdown_lead': (0.0, 2.0),
    'touchdown_sigma': (0.001, 1.0), 'centre_timeout': (0.5, 60.0), 'final_descent_rate': (0.05, 1.5),
    'vz_response': (0.05, 5.0), 'response_lag': (0.0, 1.0), 'land_height': (0.0, 1.0), 'land_lead': (0.0, 1.0),
    'switch_speed': (0.05, 3.0), 'slow_distance': (0.0, 5.0), 'front_view_down': (0.05, 1.0),
    'front_view_side': (0.05, 1.2), 'dropout_time': (0.0, 30.0),
    'view_ahead': (-0.5, 0.5), 'transit_kp': (0.0, 20.0), 'transit_ki': (0.0, 10.0), 'transit_kd': (0.0, 20.0),
    'search_kp_z': (0.05, 5.0), 'search_step_time': (0.05, 10.0), 'search_pause_time': (0.0, 10.0),
    'search_low_altitude': (0.25, 3.0), 'search_mid_altitude': (0.25, 3.0), 'search_far_altitude': (0.25, 3.0),
    'sigma_known': (0.01, 5.0),
    'descend_sigma_max': (0.005, 1.0), 'lost_sigma': (0.01, 5.0), 'lost_hold': (0.0, 30.0),
    'unseen_sigma': (0.005, 1.0), 'bottom_view': (0.01, 2.0), 'blind_time': (0.1, 30.0), 'relocate_step': (0.05, 2.0),
    'relocate_leg_time': (0.5, 30.0), 'relocate_look_time': (0.0, 60.0),
    'max_retries': (0, 20), 'estimate_timeout': (0.05, 5.0), 'takeoff_timeout': (1.0, 120.0),
    'search_timeout': (1.0, 600.0), 'approach_timeout': (1.0, 600.0), 'align_timeout': (1.0, 600.0),
    'relocate_timeout': (1.0, 600.0), 'descend_timeout': (1.0, 600.0), 'touchdown_timeout': (0.5, 60.0),
    'battery_min': (0.0, 0.9), 'command_rate_limit': (0.1, 100.0), 'geofence': (0.5, 100.0),
}
LIMIT_RANGES = {'euler_angle_max': (0.05, 0.52), 'control_vz_max': (0.2, 2.0), 'control_yaw': (0.7, 6.11),
                'c1': (0.1, 5.0)}
RATE = (25.0, (1.0, 200.0))  # Hz of the control loop


def parameter_specs() -> dict[str, tuple]:
    """name: (default, description, (low, high) or None), in declaration order."""
    defaults = ControllerConfig()
    specs = {f.name: getattr(defaults, f.name) for f in dataclasses.fields(defaults) if f.name != 'limits'}
    out = {name: (default, f'landing controller: {name.replace("_", " ")}', RANGES.get(name))
           for name, default in specs.items()}
    out.update({f.name: (getattr(defaults.limits, f.name), f'landing controller: {f.name.replace("_", " ")}',
                         LIMIT_RANGES[f.name]) for f in dataclasses.fields(defaults.limits)})
    out['rate'] = (RATE[0], 'landing controller: rate', RATE[1])
    return out


def controller_config(values: dict) -> ControllerConfig:
    """The config of the values parameter_specs names (rate aside); ValueError naming a parameter that does not fit."""
    if values['failsafe'] not in ('land', 'hover'):
        raise ValueError(f"parameter failsafe: {values['failsafe']!r} is not land or hover")
    if values['retreat_radius'] <= values['acceptance_radius']:
        raise ValueError('parameter retreat_radius: must exceed acceptance_radius')
    limit_names = {f.name for f in dataclasses.fields(DroneLimits)}
    limits = DroneLimits(**{k: v for k, v in values.items() if k in limit_names})
    return ControllerConfig(**{k: v for k, v in values.items() if k not in limit_names and k != 'rate'},
                            limits=limits)
