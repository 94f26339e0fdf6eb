"""Which camera a decoded video frame shows, across a switch of `video:video_channel`.

The drone streams one camera at a time in one H.264 stream, so the decoder keeps going across a switch (waiting for
the next IDR would lose up to a second of pictures). What the frames lack is a camera id: after a switch is asked
for, frames are dropped until the drone has acknowledged it and the old camera's frames still in flight (the video's
latency, at most `settle` seconds) have arrived. A change of the PaVE stream_id ends the wait at once (the emulated
drone numbers its streams by channel).
"""
from __future__ import annotations


class CameraSwitch:
    """Labels frames 'front' or 'bottom', or None for the frames of a switch in progress (counted in dropped)."""

    def __init__(self, camera: str = 'front', settle: float = 0.25):
        self.camera = camera
        self.settle = settle
        self.dropped = 0
        self._pending: str | None = None
        self._stream_at_request: int | None = None
        self._acknowledged_at: float | None = None
        self._stream_id: int | None = None

    def request(self, camera: str) -> bool:
        """A switch to camera was asked for; False when the stream already shows it (or is switching to it)."""
        if camera == (self._pending or self.camera):
            return False
        self._pending, self._stream_at_request, self._acknowledged_at = camera, self._stream_id, None
        return True

    @property
    def pending(self) -> str | None:
        """The camera asked for and not yet shown, or None."""
        return self._pending

    def acknowledged(self, now: float) -> None:
        """The drone acknowledged the pending switch's config at time now (s, the clock of label's received)."""
        if self._pending is not None and self._acknowledged_at is None:
            self._acknowledged_at = now

    def label(self, stream_id: int, received: float) -> str | None:
        """The camera of a frame of PaVE stream_id that arrived at received (s), or None: drop it."""
        self._stream_id = stream_id
        if self._pending is None:
            return self.camera
        new_stream = self._stream_at_request is not None and stream_id != self._stream_at_request
        settled = self._acknowledged_at is not None and received - self._acknowledged_at >= self.settle
        if new_stream or settled:
            self.camera, self._pending = self._pending, None
            return self.camera
        self.dropped += 1
        return None
