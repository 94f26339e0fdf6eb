"""calibrate against ground truth: views of a chessboard and of a ChArUco board rendered through known lenses with
strong plumb_bob distortion (ardrone_sim.board_render), from a folder, a bag and a live topic; its report, its
warnings, and every kind of bad input it must refuse without writing a file."""
import json
import os
import subprocess
import sys

import cv2
import numpy as np
import pytest
from ardrone_sim.board_render import LENSES, Lens, printed_charuco, printed_chessboard, rendered_views
from rclpy.serialization import serialize_message
from sensor_msgs.msg import Image

from landing_bag.bagfile import BagWriter
from landing_common.testing import peer_node, spun_nodes

from aruco_pose.calib.board import DICTIONARIES, Board
from aruco_pose.calib.cli import main
from aruco_pose.calib.solve import mapping_difference
from aruco_pose.camera import CameraModel

BOARDS = {  # the board, its cameracalibrator options, and how near it is held
    'chessboard': (['--size', '9x6', '--square', '0.025'], (0.25, 0.55)),
    'charuco': (['--pattern', 'charuco', '--size', '7x5', '--square', '0.04', '--charuco_marker_size', '0.03',
                 '--aruco_dict', '5x5_100'], (0.3, 0.6)),
}


def _board(pattern: str) -> Board:
    if pattern == 'chessboard':
        return Board('chessboard', (9, 6), 0.025)
    return Board('charuco', (7, 5), 0.04, 0.03, '5x5_100')


def _printed(pattern: str):
    if pattern == 'chessboard':
        return printed_chessboard(9, 6, 0.025)
    return printed_charuco(cv2.aruco.CharucoBoard((7, 5), 0.04, 0.03,
                                                  cv2.aruco.getPredefinedDictionary(DICTIONARIES['5x5_100'])))


def render_views(lens: Lens, pattern: str, count: int, seed: int = 0, **pose_options) -> list[np.ndarray]:
    """count views of the board through lens, held as a person holds it, with a real sensor's blur and noise."""
    extent = (0.2, 0.125) if pattern == 'chessboard' else (0.28, 0.2)
    return rendered_views(lens, _printed(pattern), extent, count, seed,
                          **({'distance': BOARDS[pattern][1]} | pose_options))


def _write(folder, images, start: int = 0):
    folder.mkdir(exist_ok=True)
    for k, image in enumerate(images, start):
        cv2.imwrite(str(folder / f'view_{k:02d}.png'), image)
    return folder


@pytest.fixture(scope='module', params=[(lens, pattern) for lens in LENSES for pattern in BOARDS],
                ids=lambda p: '-'.join(p))
def rendered(request, tmp_path_factory):
    lens, pattern = request.param
    folder = _write(tmp_path_factory.mktemp(f'{lens}_{pattern}'), render_views(LENSES[lens], pattern, 30))
    return LENSES[lens], pattern, folder


def test_the_lens_is_found_within_its_truth(rendered, tmp_path, capsys):
    lens, pattern, folder = rendered
    out = tmp_path / 'camera.yaml'
    assert main(['--images', str(folder), *BOARDS[pattern][0], '--camera_name', 'test_cam', '-o', str(out)]) == 0
    camera = CameraModel.from_yaml(out)  # as aruco_pose and the driver read it
    assert (camera.name, camera.width, camera.height) == ('test_cam', lens.width, lens.height)
    for axis in (0, 1):
        assert abs(camera.K[axis, axis] / lens.K[axis, axis] - 1) < 0.003, camera.K
        assert abs(camera.K[axis, 2] - lens.K[axis, 2]) < 1.0, camera.K
    assert mapping_difference(camera.K, camera.D, lens.K, lens.D, (lens.width, lens.height)) < 1.0  # px, the worst ray
    report = json.loads((tmp_path / 'camera_report.json').read_text())
    assert report['views_found'] == 30 and report['views_used'] + len(report['views_refused']) == 30
    assert report['views_used'] >= 15 and report['rms_px'] < 0.3 and report['trusted'], report['warnings']
    assert all(r['why'].startswith('a near duplicate') for r in report['views_refused'])
    assert len(report['per_view_rms_px']) == report['views_used']
    assert 0 < report['parameters']['fx']['std'] < 0.003 * lens.K[0, 0]
    picture = cv2.imread(str(tmp_path / 'camera_corners.png'))
    assert picture.shape == (lens.height, lens.width, 3)
    assert 'RMS reprojection error' in capsys.readouterr().out


def test_each_refused_view_says_why(tmp_path):
    lens = LENSES['wide']
    views = render_views(lens, 'chessboard', 12, seed=3)
    blank = np.full((lens.height, lens.width), 120, np.uint8)
    blurred = cv2.GaussianBlur(views[0], (0, 0), 3.0)
    folder = _write(tmp_path / 'views', [*views, views[1], blank, blurred])
    (folder / 'notes.png').write_bytes(b'not an image')
    assert main(['--images', str(folder), *BOARDS['chessboard'][0], '-o', str(tmp_path / 'c.yaml')]) == 0
    report = json.loads((tmp_path / 'c_report.json').read_text())
    why = {r['view']: r['why'] for r in report['views_refused']}
    assert why['view_12.png'].startswith('a near duplicate') and why['view_13.png'] == 'no board'
    assert why['view_14.png'].startswith('blurred'), why
    assert why['notes.png'] == 'cannot be decoded as an image'
    assert report['views_found'] == 16 and report['views_used'] + len(why) == 16 and report['views_used'] >= 10
    assert any(w.startswith(f'only {report["views_used"]} views') for w in report['warnings'])
    assert not report['trusted']


def test_a_charuco_board_seen_in_part_counts_its_corners():
    lens = LENSES['wide']
    board = _board('charuco')
    view = render_views(lens, 'charuco', 1, seed=5)[0]
    found = board.find(view)
    assert found.complete and len(found.image_points) == board.corner_count == 24
    low, high = found.image_points[[0, 1, 6, 7]].min(axis=0), found.image_points[[0, 1, 6, 7]].max(axis=0)
    part = np.full_like(view, 120)  # only the board's first two squares by two
    x0, y0, x1, y1 = (int(v) for v in (*low, *high))
    part[y0 - 4:y1 + 4, x0 - 4:x1 + 4] = view[y0 - 4:y1 + 4, x0 - 4:x1 + 4]
    seen = board.find(part)
    assert isinstance(seen, str) and (seen == 'no board' or seen.startswith('too few corners')), seen
    half = view.copy()
    half[:, : int(found.image_points[:, 0].mean())] = 120
    some = board.find(half)
    assert not isinstance(some, str) and not some.complete and 8 <= len(some.image_points) < 24


def test_corners_only_in_the_middle_are_warned_of(tmp_path):
    lens = LENSES['wide']
    views = render_views(lens, 'chessboard', 24, seed=7, distance=(0.45, 0.9), centre=(0.4, 0.6), max_tilt=0.8)
    folder = _write(tmp_path / 'middle', views)
    assert main(['--images', str(folder), *BOARDS['chessboard'][0], '-o', str(tmp_path / 'm.yaml')]) == 0
    warnings = json.loads((tmp_path / 'm_report.json').read_text())['warnings']
    assert any(w.startswith('corners only in the middle: none within 15 % of the left, right, top, bottom edges')
               for w in warnings), warnings


def _refused(args, tmp_path, capsys, fragment: str) -> None:
    out = tmp_path / 'never.yaml'
    assert main([*args, '-o', str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith('calibrate: ') and fragment in err[0], err
    assert not list(tmp_path.glob('never*'))


def test_bad_input_is_one_line_exit_2_and_no_file(tmp_path, capsys):
    lens = LENSES['wide']
    views = _write(tmp_path / 'views', render_views(lens, 'chessboard', 9, seed=11))
    chess = BOARDS['chessboard'][0]
    _refused(['--images', str(tmp_path / 'missing'), *chess], tmp_path, capsys, 'no such folder')
    empty = tmp_path / 'empty'
    empty.mkdir()
    _refused(['--images', str(empty), *chess], tmp_path, capsys, 'no image files')
    blank = _write(tmp_path / 'blank', [np.full((480, 640), 120, np.uint8)] * 3)
    _refused(['--images', str(blank), *chess], tmp_path, capsys, 'no usable view of the 9x6 chessboard in 3 images')
    mixed = _write(tmp_path / 'mixed', [cv2.imread(str(views / 'view_00.png'), 0), np.zeros((240, 320), np.uint8)])
    _refused(['--images', str(mixed), *chess], tmp_path, capsys, '320x240, while the first image was 640x480')
    _refused(['--images', str(views), *BOARDS['charuco'][0][:-1], '7x7_9'], tmp_path, capsys,
             "--aruco_dict '7x7_9': unknown")
    _refused(['--images', str(views), '--size', '9-6', '--square', '0.025'], tmp_path, capsys, "--size '9-6'")
    _refused(['--images', str(views), *chess, '-k', '6'], tmp_path, capsys, '-k 6')
    few = _write(tmp_path / 'few', render_views(lens, 'chessboard', 5, seed=12))
    _refused(['--images', str(few), *chess], tmp_path, capsys, 'too few usable views: 5, at least 8')


def test_the_command_refuses_without_a_traceback(tmp_path):
    result = subprocess.run([sys.executable, '-m', 'aruco_pose.calib.cli', '--images', str(tmp_path / 'none'),
                             '--size', '9x6', '--square', '0.025', '-o', str(tmp_path / 'c.yaml')],
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 2 and 'Traceback' not in result.stderr
    assert result.stderr.strip().endswith('none: no such folder')


def _image_message(gray: np.ndarray, k: int) -> Image:
    msg = Image(height=gray.shape[0], width=gray.shape[1], encoding='mono8', step=gray.shape[1],
                data=gray.tobytes())
    msg.header.stamp.sec = 1_700_000_000 + k
    return msg


def test_views_from_a_bag_topic(tmp_path):
    lens = LENSES['front']
    bag = BagWriter(tmp_path / 'bag')
    for k, view in enumerate(render_views(lens, 'charuco', 24, seed=13)):
        for repeat in range(2):  # the board held still for two frames: the second is a near duplicate
            t = 1_700_000_000_000_000_000 + (2 * k + repeat) * 100_000_000
            bag.write('ardrone/front/image_raw', 'sensor_msgs/msg/Image', serialize_message(_image_message(view, k)),
                      t)
    bag.close()
    out = tmp_path / 'front.yaml'
    assert main(['--bag', str(tmp_path / 'bag'), '--topic', 'ardrone/front/image_raw', *BOARDS['charuco'][0],
                 '-o', str(out)]) == 0
    camera = CameraModel.from_yaml(out)
    assert abs(camera.K[0, 0] / lens.K[0, 0] - 1) < 0.003 and abs(camera.K[1, 2] - lens.K[1, 2]) < 1.0
    report = json.loads((tmp_path / 'front_report.json').read_text())
    assert report['views_found'] == 48 and report['views_used'] <= 24
    assert report['views_refused'][0]['view'].startswith('/ardrone/front/image_raw at 0.100 s')


def test_views_taken_live_from_an_image_topic(tmp_path, domain_id):
    """The installed command on a topic remapped onto `image`, fed by a publisher until it has its views."""
    lens = LENSES['wide']
    views = render_views(lens, 'chessboard', 12, seed=17)
    out = tmp_path / 'live.yaml'
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain_id))
    with spun_nodes(domain_id, peer_node) as (peer,):
        publisher = peer.create_publisher(Image, 'camera/image_raw', 10)
        process = subprocess.Popen([sys.executable, '-m', 'aruco_pose.calib.cli', *BOARDS['chessboard'][0],
                                    '--max-views', '10', '-o', str(out), '--ros-args', '-r',
                                    'image:=camera/image_raw'], env=env, stdout=subprocess.PIPE, text=True)
        try:
            k = 0
            while process.poll() is None and k < 3000:  # a frame every few ms until it has its ten views
                publisher.publish(_image_message(views[k % len(views)], k))
                k += 1
                try:
                    process.wait(timeout=0.05)
                except subprocess.TimeoutExpired:
                    pass
        finally:
            if process.poll() is None:
                process.kill()
            output = process.communicate(timeout=30)[0]
    assert process.returncode == 0, output
    assert '10 views taken' in output and 'wrote' in output
    assert abs(CameraModel.from_yaml(out).K[0, 0] / lens.K[0, 0] - 1) < 0.01


def test_live_with_a_camera_to_switch_but_no_driver_says_so(tmp_path, domain_id):
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain_id))
    result = subprocess.run([sys.executable, '-m', 'aruco_pose.calib.cli', *BOARDS['chessboard'][0],
                             '--camera', 'bottom', '-o', str(tmp_path / 'c.yaml')], env=env, capture_output=True,
                            text=True, timeout=60)
    assert result.returncode == 2 and 'no ardrone/camera service' in result.stderr, result.stderr
    assert not (tmp_path / 'c.yaml').exists()
