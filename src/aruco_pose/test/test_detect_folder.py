"""The folder command: one JSON line per image, with ids, corners and pose; clear errors for bad input."""
import json
import shutil

import cv2
import numpy as np
from ardrone_sim.render import PadRenderer
from render_helpers import camera, drone_frame

from aruco_pose.detect_folder import main
from aruco_pose.pad import load_pad


def test_rendered_folder_gives_poses_of_base_link(tmp_path, config_dir, capsys):
    cam = camera(config_dir, 'bottom')
    pad = load_pad(config_dir / 'pads' / 'paper_130mm.yaml')
    renderer = PadRenderer(cam, pad, supersample=3)
    truths = {}
    for k, position in enumerate([(0.01, 0.02, 0.7), (-0.05, 0.0, 1.1)]):
        image, T, _ = drone_frame(renderer, position, (0.0, 0.0, 0.4 * k), 'bottom')
        cv2.imwrite(str(tmp_path / f'frame{k}.png'), image)
        truths[f'frame{k}.png'] = T[:3, 3]
    (tmp_path / 'notes.txt').write_text('not an image')
    code = main([str(tmp_path), '--camera', str(config_dir / 'camera' / 'ardrone_bottom.yaml'),
                 '--pad', str(config_dir / 'pads' / 'paper_130mm.yaml'), '--mount', 'bottom'])
    lines = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    assert code == 0 and [r['image'] for r in lines] == ['frame0.png', 'frame1.png']
    for record in lines:
        assert record['ids'] == [42] and np.array(record['corners']).shape == (1, 4, 2)
        np.testing.assert_allclose(record['pose']['position'], truths[record['image']], atol=0.01)


def test_the_tutorial_photo_with_an_opencv_calibration(tmp_path, fixtures_dir, capsys):
    shutil.copy(fixtures_dir / 'aruco' / 'singlemarkersoriginal.jpg', tmp_path)
    pad = tmp_path / 'pad.yaml'
    pad.write_text('dictionary: DICT_6X6_250\n'
                   'markers: [{id: 40, size: 0.05}, {id: 98, size: 0.05, position: [0.1, 0]}]\n')
    code = main([str(tmp_path), '--camera', str(fixtures_dir / 'aruco' / 'tutorial_camera_params.yml'),
                 '--pad', str(pad)])
    record = json.loads(capsys.readouterr().out)
    assert code == 0 and sorted(record['ids']) == [40, 98] and record['pose'] is not None


def test_bad_inputs_exit_2_with_a_reason(tmp_path, config_dir, capsys):
    camera_file = str(config_dir / 'camera' / 'ardrone_bottom.yaml')
    assert main([str(tmp_path), '--camera', camera_file, '--pad', str(config_dir / 'pads' / 'paper_130mm.yaml')]) == 2
    assert 'no images' in capsys.readouterr().err
    bad_pad = tmp_path / 'bad.yaml'
    bad_pad.write_text('dictionary: DICT_NOPE\nmarkers: [{id: 1, size: 0.1}]\n')
    assert main([str(tmp_path), '--camera', camera_file, '--pad', str(bad_pad)]) == 2
    assert "unknown dictionary 'DICT_NOPE'" in capsys.readouterr().err
    (tmp_path / 'broken.png').write_bytes(b'not a png')
    assert main([str(tmp_path), '--camera', camera_file, '--pad', str(config_dir / 'pads' / 'paper_130mm.yaml')]) == 1
    assert json.loads(capsys.readouterr().out) == {'image': 'broken.png', 'error': 'cannot decode image'}


def test_every_bad_input_is_one_line_naming_the_file_and_the_fault(tmp_path, config_dir, capsys):
    import pytest
    camera_file, pad_file = str(config_dir / 'camera' / 'ardrone_bottom.yaml'), str(config_dir / 'pads' /
                                                                                    'paper_130mm.yaml')
    image = tmp_path / 'images'
    image.mkdir()
    cv2.imwrite(str(image / 'grey.png'), np.full((360, 640), 128, np.uint8))
    no_distortion = tmp_path / 'camera.yaml'
    no_distortion.write_text('image_width: 640\nimage_height: 360\ncamera_matrix: {data: [500, 0, 320, 0, 500, 180, '
                             '0, 0, 1]}\n')
    duplicate = tmp_path / 'pad.yaml'
    duplicate.write_text('dictionary: DICT_ARUCO_ORIGINAL\nmarkers: [{id: 3, size: 0.1}, {id: 3, size: 0.1, '
                         'position: [0.2, 0]}]\n')
    cases = [([str(tmp_path / 'missing'), '--camera', camera_file, '--pad', pad_file], 'missing: no such folder'),
             ([str(no_distortion), '--camera', camera_file, '--pad', pad_file], 'a file, not a folder of images'),
             ([str(image), '--camera', str(no_distortion), '--pad', pad_file],
              "camera.yaml: missing key 'distortion_coefficients'"),
             ([str(image), '--camera', camera_file, '--pad', str(duplicate)],
              'pad.yaml: markers[1].id: duplicate id 3')]
    for args, named in cases:
        assert main(args) == 2
        err = capsys.readouterr().err.strip()
        assert named in err and len(err.splitlines()) == 1 and 'Traceback' not in err
    with pytest.raises(SystemExit) as exit_info:
        main([str(image), '--camera', camera_file, '--pad', pad_file, '--refinement', 'foo'])
    assert exit_info.value.code == 2 and "invalid choice: 'foo'" in capsys.readouterr().err
    assert main([str(image), '--camera', camera_file, '--pad', pad_file]) == 0
    assert json.loads(capsys.readouterr().out)['no_pose'] == 'no marker of the pad in view'


def test_a_calibration_of_another_size_is_scaled_or_refused_naming_both_sizes(tmp_path, config_dir, capsys):
    cam = camera(config_dir, 'bottom')
    pad = load_pad(config_dir / 'pads' / 'paper_130mm.yaml')
    image, T, _ = drone_frame(PadRenderer(cam.scaled(2.0), pad, supersample=2), (0.01, 0.02, 0.7), (0, 0, 0.3),
                              'bottom')
    cv2.imwrite(str(tmp_path / 'hd.png'), image)  # 1280x720, the 640x360 calibration's aspect ratio
    cv2.imwrite(str(tmp_path / 'square.png'), np.full((480, 480), 128, np.uint8))
    code = main([str(tmp_path), '--camera', str(config_dir / 'camera' / 'ardrone_bottom.yaml'),
                 '--pad', str(config_dir / 'pads' / 'paper_130mm.yaml'), '--mount', 'bottom'])
    hd, square = (json.loads(line) for line in capsys.readouterr().out.splitlines())
    assert code == 1 and hd['calibration_scaled'] == 2.0
    np.testing.assert_allclose(hd['pose']['position'], T[:3, 3], atol=0.01)
    assert square['error'] == ("camera 'ardrone_bottom': calibration 640x360 does not fit an image of 480x480 "
                               "(another aspect ratio)")
