"""Where calibration images come from: a folder of image files, or an image topic of a rosbag2 bag (sensor_msgs
Image or CompressedImage). Each yields (name, grey image or the reason it has none)."""
from __future__ import annotations

from pathlib import Path
from typing import Iterator

import cv2
import numpy as np

from ..detect_folder import IMAGE_SUFFIXES
from ..image import ImageError, to_gray

Frame = tuple[str, 'np.ndarray | str']


def folder_images(folder: str | Path) -> Iterator[Frame]:
    """The folder's image files in name order; ValueError for a missing folder or one without images."""
    path = Path(folder)
    if not path.is_dir():
        raise ValueError(f'{path}: no such folder' if not path.exists() else f'{path}: a file, not a folder')
    files = sorted(p for p in path.iterdir() if p.suffix.lower() in IMAGE_SUFFIXES)
    if not files:
        raise ValueError(f'{path}: no image files ({", ".join(sorted(IMAGE_SUFFIXES))})')
    for file in files:
        gray = cv2.imread(str(file), cv2.IMREAD_GRAYSCALE)
        yield file.name, gray if gray is not None else 'cannot be decoded as an image'


def bag_images(bag: str | Path, topic: str) -> Iterator[Frame]:
    """The images of one topic of a bag, named by their time from the bag's start; BagError (a ValueError) for a
    bag that cannot be read or without that topic."""
    from landing_bag.bagfile import Bag, BagError, decode
    with Bag(bag, [topic]) as reader:
        msgtype = next(iter(reader.topics.values()))
        if msgtype not in ('sensor_msgs/msg/Image', 'sensor_msgs/msg/CompressedImage'):
            raise BagError(f'{bag}: topic {topic} carries {msgtype}, not sensor_msgs/msg/Image or CompressedImage')
        for message in reader.messages():
            name = f'{message.topic} at {(message.timestamp - reader.start) * 1e-9:.3f} s'
            try:
                yield name, _gray(decode(message), msgtype)
            except (BagError, ImageError) as exc:
                yield name, str(exc)


def _gray(msg, msgtype: str) -> np.ndarray:
    if msgtype.endswith('CompressedImage'):
        gray = cv2.imdecode(np.frombuffer(bytes(msg.data), np.uint8), cv2.IMREAD_GRAYSCALE)
        if gray is None:
            raise ImageError(f'a {msg.format!r} CompressedImage that does not decode')
        return gray
    return to_gray(msg.encoding, msg.width, msg.height, msg.step, msg.data)
