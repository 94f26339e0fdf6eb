"""The emulated drone's video: each frame period a shot of the frame source (the camera video:video_channel picks,
the drone's state, markers hidden while occluded), a latency that wanders within its range, frames lost, then
libx264 through PyAV at the drone's bitrate into PaVE frames stamped with the capture time. A mixin of
DroneEmulator (its frame_source, config, settings, motion model and lock); or a recorded PaVE stream replayed."""
from __future__ import annotations

import socket
from dataclasses import dataclass

import av
import numpy as np
from ardrone_driver.video import pack_frame


@dataclass(frozen=True)
class Shot:
    """A frame as captured: when, on which camera, the drone's state then, whether the markers are in view, and the
    drone's settings then (the scene reads the video codec from them)."""
    captured: float
    channel: int
    state: object
    markers: bool
    settings: dict


class VideoSource:
    """The drone's frames, shot and developed."""

    def capture(self, period: float) -> tuple[float, list[bytes]]:
        """One frame period: (the latency this frame will have, its PaVE frames: none when it is lost or not
        rendered), captured now on the camera video:video_channel picks, stamped with clock()."""
        latency, shot = self.shoot(period)
        return latency, [] if shot is None else self.develop(shot)

    def shoot(self, period: float) -> tuple[float, Shot | None]:
        """The capture half of capture(): the latency, and what the frame is to show (None: lost)."""
        latency = self.latency.step(period)
        if not self.link_up():
            self.stats['video_frames_lost_link'] += 1
            return latency, None
        if self.config.frame_loss > 0.0 and self._video_rng.random() < self.config.frame_loss:
            self.stats['video_frames_lost'] += 1
            return latency, None
        held = self.config.disturbances.video_held_until(self.flight_time())
        if held is not None:  # a stall: delivered at its end, all together
            self.stats['video_frames_stalled'] += 1
            latency = max(latency, held - self.flight_time())
        channel = int(self.settings.get('video:video_channel', '0'))
        if self.config.dead_camera and channel == ('front', 'bottom').index(self.config.dead_camera):
            self.stats['video_frames_dead_camera'] += 1
            return latency, None
        state = self.state_in_pad()  # what the camera sees: the pad where it is now
        distance = float(np.hypot(*state.position[:2]))
        markers = not self.config.disturbances.occluded(channel, self.flight_time(), distance)
        return latency, Shot(self.clock(), channel, state, markers, dict(self.settings))

    def develop(self, shot: Shot) -> list[bytes]:
        """The rendering half: the shot's image, H.264-encoded, as PaVE frames. Shots must be developed in the order
        they were taken (the encoder and the scene's noise run on), on any one thread."""
        self.shot_settings = shot.settings
        try:
            image = self.frame_source(shot.channel, shot.state, shot.markers)
        except Exception as exc:  # noqa: BLE001 - a pluggable source: one bad frame must not end the stream
            self.stats['video_frame_errors'] += 1
            self.last_frame_error = f'{type(exc).__name__}: {exc}'
            return []
        if image is None:
            return []
        height, width = image.shape[:2]
        if self._encoder_of is None or self._encoder_of[:2] != (shot.channel, width):
            self._encoder_of = (shot.channel, width, self._encoder(width, height))
        frames = []
        for packet in self._encoder_of[2].encode(av.VideoFrame.from_ndarray(image, format='rgb24')):
            self._frame_number += 1
            frames.append(pack_frame(bytes(packet), self._frame_number, int(shot.captured * 1000),
                                     packet.is_keyframe, width, height, stream_id=shot.channel))
        return frames

    def _replay_video(self, conn: socket.socket) -> None:
        period, k = 1.0 / self.config.video_fps, 0
        while not self._stop.is_set():
            try:
                conn.sendall(self.replay[k % len(self.replay)])
                self.stats['video_frames_sent'] += 1
            except OSError:
                return
            k += 1
            self._sleep(period)

    def _encoder(self, width: int, height: int):
        return h264_encoder(width, height, self.config.video_fps, self.config.video_bitrate)


def h264_encoder(width: int, height: int, fps: float, bitrate: int = 0):
    """libx264 as the emulated drone streams: no B-frames, an IDR every second, at bitrate kbit/s (0: libx264's
    default quality)."""
    codec = av.CodecContext.create('libx264', 'w')
    codec.width, codec.height, codec.pix_fmt = width, height, 'yuv420p'
    codec.framerate = int(round(fps))
    codec.options = {'preset': 'ultrafast', 'tune': 'zerolatency', 'g': str(int(fps)), 'bframes': '0'}
    if bitrate > 0:
        codec.bit_rate = 1000 * bitrate
    return codec
