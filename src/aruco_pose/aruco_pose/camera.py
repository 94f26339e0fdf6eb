"""Pinhole camera with plumb_bob distortion, from camera_calibration_parsers YAML or a CameraInfo's fields."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml


@dataclass(frozen=True)
class CameraModel:
    """Intrinsics of one camera: image size, camera matrix K and plumb_bob coefficients D (k1, k2, p1, p2, k3)."""

    name: str
    width: int
    height: int
    K: np.ndarray
    D: np.ndarray

    @classmethod
    def from_yaml(cls, path: str | Path) -> CameraModel:
        """Read a camera_calibration_parsers file (the format of ardrone_autonomy's calibrations)."""
        data = yaml.safe_load(Path(path).read_text())
        if data.get('distortion_model', 'plumb_bob') != 'plumb_bob':
            raise ValueError(f"{path}: distortion_model {data['distortion_model']!r} is not plumb_bob")
        return cls.from_fields(str(data.get('camera_name', Path(path).stem)), int(data['image_width']),
                               int(data['image_height']), data['camera_matrix']['data'],
                               data['distortion_coefficients']['data'])

    @classmethod
    def from_fields(cls, name: str, width: int, height: int, k, d) -> CameraModel:
        """From CameraInfo-like fields: row-major k (9 values) and plumb_bob d (up to 5 values)."""
        D = np.asarray(d, dtype=float).reshape(-1)
        K = np.asarray(k, dtype=float).reshape(3, 3)
        if K[0, 0] <= 0.0 or K[1, 1] <= 0.0 or width <= 0 or height <= 0:
            raise ValueError(f'camera {name!r}: focal lengths and image size must be positive')
        return cls(name, int(width), int(height), K, np.pad(D, (0, max(0, 5 - D.size)))[:5])

    def for_image(self, width: int, height: int) -> CameraModel:
        """This calibration for an image of width x height: itself at its own size, scaled at the same aspect ratio
        (the AR.Drone's 720p stream of a 360p calibration), else ValueError naming both sizes."""
        if (width, height) == (self.width, self.height):
            return self
        factor = width / self.width
        if abs(height / self.height - factor) > 1e-3 * factor:
            raise ValueError(f'camera {self.name!r}: calibration {self.width}x{self.height} does not fit an image '
                             f'of {width}x{height} (another aspect ratio)')
        return self.scaled(factor)

    def scaled(self, factor: float) -> CameraModel:
        """The same lens at another resolution, e.g. factor 2 for the 720p stream of a 360p calibration."""
        K = self.K.copy()
        K[:2] *= factor
        # Pixel centres sit at integer coordinates, so the principal point scales about -0.5.
        K[0, 2] = (self.K[0, 2] + 0.5) * factor - 0.5
        K[1, 2] = (self.K[1, 2] + 0.5) * factor - 0.5
        return CameraModel(self.name, round(self.width * factor), round(self.height * factor), K, self.D.copy())
