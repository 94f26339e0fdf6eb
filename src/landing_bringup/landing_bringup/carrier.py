"""A pad on a ground robot: the pad YAML's `carrier` block (its top speed, turn rate and acceleration) handed to
landing_ekf as its pad_max_* parameters, and its range added to landing_controller's geofence, so the one file a user
edits for such a pad sets what aruco_pose looks for, how the filter lets the pad move and how far the drone may
follow it. A pad without a carrier stays still in the filter."""
from __future__ import annotations

from pathlib import Path

import yaml
from aruco_pose.pad import load_pad
from landing_controller.config import ControllerConfig


def carrier_parameters(pad_file: str | Path | None) -> dict[str, float | str]:
    """landing_ekf's parameters for the pad of pad_file (empty: no file, or a pad that lies still); PadError names a
    bad field."""
    if not pad_file:
        return {}
    carrier = load_pad(pad_file).carrier
    return carrier.filter_parameters() if carrier else {}


def geofence_parameters(pad_file: str | Path | None, geofence: float) -> dict[str, float]:
    """landing_controller's geofence for the pad of pad_file: the configured one (from where the landing began)
    widened by how far the carrier may drive, since the drone goes where the pad goes (empty: nothing to widen)."""
    if not pad_file:
        return {}
    carrier = load_pad(pad_file).carrier
    return {'geofence': geofence + carrier.range} if carrier and carrier.range > 0 else {}


def configured_pad(params_file: str | Path) -> str | None:
    """The pad file aruco_pose is given in a parameters file (None: its default, the paper's still pad)."""
    data = yaml.safe_load(Path(params_file).read_text()) or {}
    return ((data.get('aruco_pose') or {}).get('ros__parameters') or {}).get('pad_file')


def configured_geofence(params_file: str | Path) -> float:
    """landing_controller's geofence in a parameters file (its default when the file has none)."""
    data = yaml.safe_load(Path(params_file).read_text()) or {}
    given = ((data.get('landing_controller') or {}).get('ros__parameters') or {}).get('geofence')
    return float(given) if given is not None else ControllerConfig().geofence


def carrier_arguments(pad_file: str | Path | None) -> list[str]:
    """The same as `-p name:=value` arguments of landing_ekf's command line."""
    return _arguments(carrier_parameters(pad_file))


def geofence_arguments(pad_file: str | Path | None, params_file: str | Path) -> list[str]:
    """geofence_parameters as `-p name:=value` arguments of landing_controller's command line."""
    return _arguments(geofence_parameters(pad_file, configured_geofence(params_file)))


def _arguments(parameters: dict[str, float | str]) -> list[str]:
    return [arg for name, value in parameters.items() for arg in ('-p', f'{name}:={value}')]
