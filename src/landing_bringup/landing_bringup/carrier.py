"""A pad on a ground robot: the pad YAML's `carrier` block (its top speed, turn rate and acceleration) handed to
landing_ekf as its pad_max_* parameters, so the one file a user edits for such a pad sets both what aruco_pose looks
for and how the filter lets the pad move. A pad without a carrier stays still in the filter."""
from __future__ import annotations

from pathlib import Path

import yaml
from aruco_pose.pad import load_pad


def carrier_parameters(pad_file: str | Path | None) -> dict[str, float]:
    """landing_ekf's parameters for the pad of pad_file (empty: no file, or a pad that lies still); PadError names a
    bad field."""
    if not pad_file:
        return {}
    carrier = load_pad(pad_file).carrier
    return carrier.filter_parameters() if carrier else {}


def configured_pad(params_file: str | Path) -> str | None:
    """The pad file aruco_pose is given in a parameters file (None: its default, the paper's still pad)."""
    data = yaml.safe_load(Path(params_file).read_text()) or {}
    return ((data.get('aruco_pose') or {}).get('ros__parameters') or {}).get('pad_file')


def carrier_arguments(pad_file: str | Path | None) -> list[str]:
    """The same as `-p name:=value` arguments of landing_ekf's command line."""
    return [arg for name, value in carrier_parameters(pad_file).items() for arg in ('-p', f'{name}:={value}')]
