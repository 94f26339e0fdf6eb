"""AR.Drone 2.0 video (TCP 5555): PaVE framing of H.264 access units, and decoding them with PyAV.

PaveFramer takes bytes as TCP delivers them and gives whole frames; on a bad signature or an impossible size it scans
forward to the next "PaVE" (counted). VideoDecoder drops frames until the first IDR, then decodes each access unit to
an RGB numpy array cropped to the display size, keeping the drone's timestamp of the frame.
"""
from __future__ import annotations

import struct
from collections import deque
from dataclasses import dataclass

import av
import numpy as np

SIGNATURE = b'PaVE'
_HEADER = struct.Struct('<4sBBHIHHHHIIBBBBIIHBBBB2sI12s')
_FIELDS = ('signature version video_codec header_size payload_size encoded_width encoded_height display_width '
           'display_height frame_number timestamp total_chunks chunk_index frame_type control stream_position_low '
           'stream_position_high stream_id total_slices slice_index header1_size header2_size reserved2 '
           'advertised_size reserved3').split()
FRAME_TYPES = {0: 'unknown', 1: 'IDR', 2: 'I', 3: 'P', 4: 'headers'}
MAX_PAYLOAD = 4 << 20
CODEC_H264 = 4


@dataclass(frozen=True)
class PaveFrame:
    """One PaVE frame: its header fields and the H.264 access unit that follows the header."""

    header: dict
    payload: bytes

    @property
    def frame_type(self) -> str:
        """I, P or IDR (or unknown), from the PaVE header."""
        return FRAME_TYPES.get(self.header['frame_type'], 'unknown')

    @property
    def is_idr(self) -> bool:
        """Whether the frame starts a GOP (the decoder can begin here)."""
        return self.header['frame_type'] == 1


def parse_header(data: bytes, offset: int = 0) -> dict:
    """The 64 documented bytes of a PaVE header (newer firmware's header_size 68 adds undocumented bytes)."""
    values = _HEADER.unpack_from(data, offset)
    return {name: value for name, value in zip(_FIELDS, values) if not name.startswith('reserved')}


def pack_frame(payload: bytes, frame_number: int, timestamp_ms: int, idr: bool, width: int, height: int,
               encoded_height: int | None = None, stream_id: int = 0, codec: int = CODEC_H264) -> bytes:
    """A PaVE header (64 bytes) and the access unit after it: how the drone frames each H.264 frame."""
    header = _HEADER.pack(SIGNATURE, 2, codec, _HEADER.size, len(payload), width, encoded_height or height, width,
                          height, frame_number & 0xFFFFFFFF, timestamp_ms & 0xFFFFFFFF, 1, 0, 1 if idr else 3, 0, 0,
                          0, stream_id, 1, 0, 0, 0, b'\0\0', len(payload), bytes(12))
    return header + payload


class PaveFramer:
    """Reassembles PaVE frames from a byte stream; counts the bytes skipped to resynchronise."""

    def __init__(self):
        self._buffer = bytearray()
        self.frames = 0
        self.skipped_bytes = 0
        self.resyncs = 0

    def feed(self, data: bytes) -> list[PaveFrame]:
        """Bytes from the TCP stream in; the whole PaVE frames they complete out."""
        self._buffer += data
        out = []
        while True:
            start = self._buffer.find(SIGNATURE)
            if start < 0:
                keep = 3  # a signature may be split across reads
                self._skip(max(0, len(self._buffer) - keep))
                return out
            if start:
                self._skip(start)
            if len(self._buffer) < _HEADER.size:
                return out
            header = parse_header(self._buffer)
            if not (_HEADER.size <= header['header_size'] <= 256 and 0 < header['payload_size'] <= MAX_PAYLOAD):
                self._skip(1)  # not a real header: look for the next signature
                continue
            end = header['header_size'] + header['payload_size']
            if len(self._buffer) < end:
                return out
            out.append(PaveFrame(header, bytes(self._buffer[header['header_size']:end])))
            del self._buffer[:end]
            self.frames += 1

    def _skip(self, count: int) -> None:
        if count:
            del self._buffer[:count]
            self.skipped_bytes += count
            self.resyncs += 1


@dataclass(frozen=True)
class DecodedFrame:
    """A decoded image (H, W, 3) uint8 RGB, with the PaVE frame number and the drone's timestamp (ms)."""

    image: np.ndarray
    frame_number: int
    timestamp_ms: int
    stream_id: int


class VideoDecoder:
    """H.264 access units -> RGB arrays through PyAV, from the first IDR on; counts what it drops and why."""

    def __init__(self):
        self._codec = av.CodecContext.create('h264', 'r')
        self._seen_idr = False
        self.decoded = 0
        self.dropped_before_idr = 0
        self.errors = 0
        self.last_error = ''

    def decode(self, frame: PaveFrame) -> list[DecodedFrame]:
        """One PaVE frame into the pictures it completes (none before the first IDR, or on an error)."""
        if frame.header['video_codec'] != CODEC_H264:
            self.errors += 1
            self.last_error = f"codec {frame.header['video_codec']} is not H.264 (4)"
            return []
        if not self._seen_idr:
            if not frame.is_idr:
                self.dropped_before_idr += 1
                return []
            self._seen_idr = True
        try:
            pictures = self._codec.decode(av.Packet(frame.payload))
        except av.error.FFmpegError as exc:
            self.errors += 1
            self.last_error = f'frame {frame.header["frame_number"]}: {exc}'
            return []
        h, w = frame.header['display_height'], frame.header['display_width']
        out = []
        for picture in pictures:
            image = picture.to_ndarray(format='rgb24')
            out.append(DecodedFrame(np.ascontiguousarray(image[:h or None, :w or None]), frame.header['frame_number'],
                                    frame.header['timestamp'], frame.header['stream_id']))
        self.decoded += len(out)
        return out


class CaptureClock:
    """Maps the drone's frame timestamps (ms, its own clock) to the host's clock (ns): the smallest delay seen over a
    window is taken as the video pipeline's minimum latency `min_latency`, so capture = drone time + offset."""

    def __init__(self, min_latency: float = 0.075, window: int = 300):
        self.min_latency_ns = int(min_latency * 1e9)
        self._offsets: deque[int] = deque(maxlen=window)

    def capture_ns(self, drone_ms: int, received_ns: int) -> int:
        """When a frame of drone clock drone_ms was captured, on the receiving clock (ns)."""
        self._offsets.append(received_ns - drone_ms * 1_000_000)
        return drone_ms * 1_000_000 + min(self._offsets) - self.min_latency_ns

    def reset(self) -> None:
        """Start over (the stream changed camera)."""
        self._offsets.clear()
