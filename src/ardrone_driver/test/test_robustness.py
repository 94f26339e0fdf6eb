"""100,000 mutated datagrams from the real captures: none raises anything but NavdataError, every rejection counted."""
import random

from ardrone_driver.navdata import NavdataError, decode
from ardrone_driver.video import PaveFramer

CAPTURES = ['navdata_full_landed.bin', 'navdata_full_original.bin', 'navdata_demo_inflight.bin',
            'navdata_bootstrap.bin', 'truncated_option.bin', 'bad_checksum_demo_a.bin']


def _mutations(seeds: list[bytes], count: int, rng: random.Random):
    for k in range(count):
        data = bytearray(rng.choice(seeds))
        kind = k % 6
        if kind == 0:      # bit flips
            for _ in range(rng.randint(1, 8)):
                i = rng.randrange(len(data))
                data[i] ^= 1 << rng.randrange(8)
        elif kind == 1:    # truncation
            data = data[:rng.randrange(len(data) + 1)]
        elif kind == 2:    # random bytes over a stretch
            i = rng.randrange(len(data))
            data[i:i + rng.randint(1, 64)] = rng.randbytes(rng.randint(1, 64))
        elif kind == 3:    # an option size of 0, 1..3, or past the end
            if len(data) > 20:
                data[18:20] = rng.choice([0, 1, 3, len(data), 0xFFFF]).to_bytes(2, 'little')
        elif kind == 4:    # all random
            data = bytearray(rng.randbytes(rng.randint(0, 2200)))
        else:              # extended past the end
            data += rng.randbytes(rng.randint(1, 300))
        yield bytes(data)


def test_hundred_thousand_mutated_navdata_datagrams(captures):
    seeds = [(captures / name).read_bytes() for name in CAPTURES]
    rng = random.Random(2017)
    accepted = rejected = 0
    reasons = set()
    for data in _mutations(seeds, 100_000, rng):
        try:
            decode(data)
            accepted += 1
        except NavdataError as exc:
            rejected += 1
            reasons.add(str(exc).split(':')[0].split(' at byte')[0])
    assert accepted + rejected == 100_000
    assert rejected > 90_000  # nearly every mutation breaks the checksum or the layout, and is counted as such
    assert {'checksum mismatch', 'no checksum option'} <= reasons


def test_random_and_mutated_video_bytes_never_escape(captures):
    clean = (captures / 'pave64_20frames.bin').read_bytes()
    rng = random.Random(5)
    framer = PaveFramer()
    for _ in range(200):
        data = bytearray(clean[rng.randrange(len(clean)):][:rng.randint(1, 20000)])
        for _ in range(rng.randint(0, 20)):
            if data:
                data[rng.randrange(len(data))] = rng.randrange(256)
        for frame in framer.feed(bytes(data)):
            assert frame.header['payload_size'] == len(frame.payload)
    assert framer.frames > 0 and framer.skipped_bytes > 0
