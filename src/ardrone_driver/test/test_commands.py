"""The two user commands on the real captures."""
import json

import cv2

from ardrone_driver import navdata_dump, pave_dump


def test_navdata_dump_gives_a_line_per_packet_and_reasons(captures, capsys):
    code = navdata_dump.main([str(captures / 'navdata_full_landed.bin'), str(captures / 'bad_checksum_demo_a.bin')])
    good, bad = (json.loads(line) for line in capsys.readouterr().out.splitlines())
    assert code == 1
    assert good['sequence'] == 300711 and good['ctrl_state'] == 'landed'
    assert good['options']['demo']['vbat_flying_percentage'] == 50
    assert good['options']['time']['ms'] == 362979.125 and '27' in good['options']
    assert 'checksum mismatch' in bad['rejected']


def test_navdata_dump_splits_back_to_back_datagrams(captures, tmp_path, capsys):
    stream = tmp_path / 'stream.bin'
    stream.write_bytes((captures / 'navdata_demo_inflight.bin').read_bytes() +
                       (captures / 'navdata_full_landed.bin').read_bytes())
    assert navdata_dump.main([str(stream)]) == 0
    assert [json.loads(line)['sequence'] for line in capsys.readouterr().out.splitlines()] == [6069, 300711]


def test_pave_dump_lists_frames_and_writes_images(captures, tmp_path, capsys):
    assert pave_dump.main([str(captures / 'pave64_20frames.bin'), '--out', str(tmp_path)]) == 0
    lines = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    assert len(lines) == 20 and lines[3]['type'] == 'IDR' and lines[0]['frame_number'] == 17368
    images = sorted(tmp_path.glob('frame_*.png'))
    assert len(images) == 17 and cv2.imread(str(images[0])).shape == (360, 640, 3)
