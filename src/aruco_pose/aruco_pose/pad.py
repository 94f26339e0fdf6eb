"""Landing pads: one or more ArUco markers lying flat on the pad, read from YAML and checked field by field; and, for a
pad carried by a ground robot, how fast the robot may drive and turn (`carrier`: landing_ekf's pad_max_speed,
pad_max_turn_rate and pad_max_accel) and how far it drives (widening landing_controller's geofence); no carrier, a
pad that stays where it is."""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
import yaml


class PadError(ValueError):
    """A pad description that cannot be used; the message names the field."""


@dataclass(frozen=True)
class PadMarker:
    """One marker: its id, outer black-border edge length (m), centre in landing_pad (m) and yaw about pad z (rad)."""

    id: int
    size: float
    position: tuple[float, float]
    yaw: float

    def corners(self) -> np.ndarray:
        """Corners in landing_pad, in OpenCV's order (top-left, top-right, bottom-right, bottom-left), shape (4, 3)."""
        h = self.size / 2.0
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        local = np.array([[-h, h], [h, h], [h, -h], [-h, -h]])
        xy = local @ np.array([[c, s], [-s, c]]) + np.asarray(self.position)
        return np.column_stack([xy, np.zeros(4)])


@dataclass(frozen=True)
class Carrier:
    """The ground robot a pad rides on: its top speed (m/s), turn rate (rad/s) and acceleration (m/s^2), and how far
    it may drive from where it is when the landing begins (m): the drone that follows it goes as far."""

    max_speed: float
    max_turn_rate: float = 0.0
    max_accel: float = 0.5
    range: float = 0.0
    odom_topic: str = ''  # its own odometry (nav_msgs/Odometry), fused as the pad's motion ('': vision alone)

    def filter_parameters(self) -> dict[str, float | str]:
        """landing_ekf's parameters for a pad on this carrier."""
        return {'pad_max_speed': self.max_speed, 'pad_max_turn_rate': self.max_turn_rate,
                'pad_max_accel': self.max_accel, **({'carrier_odom': self.odom_topic} if self.odom_topic else {})}


@dataclass(frozen=True)
class Pad:
    """A landing pad: the dictionary its markers come from, the markers themselves, and what carries it (None: it
    lies still)."""

    dictionary: str
    markers: tuple[PadMarker, ...]
    carrier: Carrier | None = None

    def marker(self, marker_id: int) -> PadMarker | None:
        """The pad's marker of this id, or None."""
        return next((m for m in self.markers if m.id == marker_id), None)


def dictionary_by_name(name: str) -> cv2.aruco.Dictionary:
    """The predefined cv2.aruco dictionary called name (e.g. DICT_ARUCO_ORIGINAL, DICT_APRILTAG_36h11)."""
    value = getattr(cv2.aruco, name, None) if isinstance(name, str) and name.startswith('DICT_') else None
    if not isinstance(value, int):
        known = ', '.join(sorted(n for n in dir(cv2.aruco) if n.startswith('DICT_')))
        raise PadError(f'dictionary: unknown dictionary {name!r} (known: {known})')
    return cv2.aruco.getPredefinedDictionary(value)


def _number(value, field: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise PadError(f'{field}: expected a finite number, got {value!r}')
    return float(value)


def _marker(entry, index: int, capacity: int) -> PadMarker:
    field = f'markers[{index}]'
    if not isinstance(entry, dict):
        raise PadError(f'{field}: expected a mapping with id, size, position, yaw')
    unknown = set(entry) - {'id', 'size', 'position', 'yaw'}
    if unknown:
        raise PadError(f'{field}: unknown key(s) {sorted(unknown)}')
    for key in ('id', 'size'):
        if key not in entry:
            raise PadError(f'{field}.{key}: missing')
    marker_id = entry['id']
    if isinstance(marker_id, bool) or not isinstance(marker_id, int) or not 0 <= marker_id < capacity:
        raise PadError(f'{field}.id: expected an integer in [0, {capacity - 1}] for this dictionary, got {marker_id!r}')
    size = _number(entry['size'], f'{field}.size')
    if size <= 0.0:
        raise PadError(f'{field}.size: must be > 0 m, got {size}')
    position = entry.get('position', [0.0, 0.0])
    if not isinstance(position, (list, tuple)) or len(position) != 2:
        raise PadError(f'{field}.position: expected [x, y] in m, got {position!r}')
    xy = (_number(position[0], f'{field}.position[0]'), _number(position[1], f'{field}.position[1]'))
    return PadMarker(marker_id, size, xy, _number(entry.get('yaw', 0.0), f'{field}.yaw'))


def pad_from_dict(data) -> Pad:
    """A Pad from its parsed YAML; raises PadError naming the first bad field."""
    if not isinstance(data, dict):
        raise PadError('pad: expected a mapping with dictionary and markers')
    unknown = set(data) - {'dictionary', 'markers', 'carrier'}
    if unknown:
        raise PadError(f'pad: unknown key(s) {sorted(unknown)}')
    name = data.get('dictionary', 'DICT_ARUCO_ORIGINAL')
    capacity = dictionary_by_name(name).bytesList.shape[0]
    entries = data.get('markers')
    if not isinstance(entries, list) or not entries:
        raise PadError('markers: expected a non-empty list')
    markers = tuple(_marker(entry, i, capacity) for i, entry in enumerate(entries))
    seen = set()
    for i, m in enumerate(markers):
        if m.id in seen:
            raise PadError(f'markers[{i}].id: duplicate id {m.id}')
        seen.add(m.id)
    return Pad(name, markers, _carrier(data['carrier']) if 'carrier' in data else None)


def _carrier(entry) -> Carrier:
    limits = {'max_speed': (0.0, 5.0), 'max_turn_rate': (0.0, 5.0), 'max_accel': (0.0, 10.0), 'range': (0.0, 100.0)}
    if not isinstance(entry, dict) or 'max_speed' not in entry:
        raise PadError('carrier: expected a mapping with max_speed (m/s), and max_turn_rate (rad/s) and max_accel '
                       '(m/s^2) if it turns or speeds up, range (m) if it drives away')
    unknown = set(entry) - set(limits) - {'odom_topic'}
    if unknown:
        raise PadError(f'carrier: unknown key(s) {sorted(unknown)}')
    values = {}
    for key, value in entry.items():
        if key == 'odom_topic':
            if not isinstance(value, str) or not value.strip():
                raise PadError(f'carrier.odom_topic: expected a topic name (nav_msgs/Odometry), got {value!r}')
            values[key] = value.strip()
            continue
        number = _number(value, f'carrier.{key}')
        low, high = limits[key]
        if not low <= number <= high:
            raise PadError(f'carrier.{key}: expected {low}-{high}, got {number}')
        values[key] = number
    return Carrier(**values)


def load_pad(path: str | Path) -> Pad:
    """Read and check a pad YAML file; errors name the file and the field."""
    try:
        data = yaml.safe_load(Path(path).read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise PadError(f'{path}: cannot read pad file: {exc}') from exc
    try:
        return pad_from_dict(data)
    except PadError as exc:
        raise PadError(f'{path}: {exc}') from exc
