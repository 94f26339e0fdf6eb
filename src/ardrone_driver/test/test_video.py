"""PaVE framing and H.264 decoding against the real captures; a corrupted stream resynchronises."""
import numpy as np
import pytest

from ardrone_driver.video import PaveFramer, VideoDecoder


def _frames(data: bytes, chunk: int):
    framer = PaveFramer()
    frames = []
    for i in range(0, len(data), chunk):
        frames += framer.feed(data[i:i + chunk])
    return framer, frames


@pytest.mark.parametrize('chunk', [1, 1000, 1 << 20])
def test_pave64_capture(captures, chunk):
    framer, frames = _frames((captures / 'pave64_20frames.bin').read_bytes(), chunk)
    assert len(frames) == 20 and framer.skipped_bytes == 0
    h = frames[0].header
    assert (h['version'], h['video_codec'], h['header_size'], h['payload_size']) == (2, 4, 64, 2632)
    assert (h['encoded_width'], h['encoded_height'], h['display_width'], h['display_height']) == (640, 368, 640, 360)
    assert (h['frame_number'], h['frame_type'], h['stream_id']) == (17368, 3, 5)
    types = [f.frame_type for f in frames]
    assert types[:4] == ['P', 'P', 'P', 'IDR'] and types[18] == 'IDR' and types.count('IDR') == 2


def test_pave64_decodes_17_frames_from_the_first_idr(captures):
    _, frames = _frames((captures / 'pave64_20frames.bin').read_bytes(), 4096)
    decoder = VideoDecoder()
    images = [d for f in frames for d in decoder.decode(f)]
    assert len(images) == 17 and decoder.dropped_before_idr == 3 and decoder.errors == 0
    assert all(d.image.shape == (360, 640, 3) and d.image.dtype == np.uint8 for d in images)
    assert images[0].frame_number == frames[3].header['frame_number']
    assert images[0].image.std() > 5  # a real picture, not a blank


def test_pave68_capture(captures):
    _, frames = _frames((captures / 'pave68_5frames.bin').read_bytes(), 777)
    h = frames[0].header
    assert len(frames) == 5 and (h['header_size'], h['payload_size'], h['frame_number']) == (68, 10180, 245401)
    assert (h['frame_type'], h['header1_size'], h['header2_size']) == (1, 14, 10)
    decoder = VideoDecoder()
    assert sum(len(decoder.decode(f)) for f in frames) == 5


def test_corrupted_stream_resyncs_on_the_next_signature(captures):
    data = bytearray((captures / 'pave64_20frames.bin').read_bytes())
    _, clean = _frames(bytes(data), 1 << 20)
    second = data.find(b'PaVE', 10)
    data[second:second + 4] = b'XaVE'                   # break frame 1's signature
    data[0:0] = b'garbage before the stream'           # and lead with junk
    framer, frames = _frames(bytes(data), 512)
    assert len(frames) == 19 and framer.resyncs >= 2
    assert [f.header['frame_number'] for f in frames] == [f.header['frame_number'] for f in clean if
                                                          f is not clean[1]]


def test_impossible_sizes_are_skipped(captures):
    data = bytearray((captures / 'pave64_20frames.bin').read_bytes())
    data[8:12] = (1 << 30).to_bytes(4, 'little')          # first frame claims a 1 GiB payload
    framer, frames = _frames(bytes(data), 2048)
    assert len(frames) == 19 and framer.resyncs >= 1
