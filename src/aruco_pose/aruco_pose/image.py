"""sensor_msgs/Image payloads to mono8 arrays, checked so a malformed image is rejected with a reason."""
from __future__ import annotations

import cv2
import numpy as np

CHANNELS = {'mono8': 1, 'rgb8': 3, 'bgr8': 3}


class ImageError(ValueError):
    """An image whose encoding, size, step or data length cannot be used."""


def to_gray(encoding: str, width: int, height: int, step: int, data: bytes | memoryview | np.ndarray) -> np.ndarray:
    """A mono8 view or conversion of an rgb8, bgr8 or mono8 image; raises ImageError saying what disagrees."""
    if encoding not in CHANNELS:
        raise ImageError(f'unsupported encoding {encoding!r} (supported: {", ".join(CHANNELS)})')
    channels = CHANNELS[encoding]
    if width <= 0 or height <= 0:
        raise ImageError(f'image size {width}x{height} is empty')
    if step < width * channels:
        raise ImageError(f'step {step} is less than width {width} x {channels} bytes')
    buffer = np.frombuffer(data, dtype=np.uint8) if not isinstance(data, np.ndarray) else data.view(np.uint8)
    if buffer.size != step * height:
        raise ImageError(f'data length {buffer.size} != step {step} x height {height}')
    rows = buffer.reshape(height, step)[:, :width * channels]
    if channels == 1:
        return rows
    pixels = rows.reshape(height, width, 3)
    return cv2.cvtColor(pixels, cv2.COLOR_RGB2GRAY if encoding == 'rgb8' else cv2.COLOR_BGR2GRAY)
