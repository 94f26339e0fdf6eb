"""Benchmark: calibrate against OpenCV's plain calibration, on views of a chessboard and of a ChArUco board rendered
through two known lenses with strong plumb_bob distortion (ardrone_sim.board_render), several sets of views each.

OpenCV's plain calibration is its tutorial's: every view its detector finds the board in (findChessboardCorners
and cornerSubPix in an 11 x 11 window; or CharucoDetector), into calibrateCamera with k3 fixed. Printed per lens,
board and method: views used, the focal lengths' error (%), the principal point's (px), the largest distance between
where the calibration and the truth put a ray over the central 95 % of the image (px), between calibrate's and
OpenCV's (px), the RMS reprojection error and the time; means over the sets, and the worst. JSON to --out.
"""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import cv2
import numpy as np
from ardrone_sim.board_render import LENSES, printed_charuco, printed_chessboard, rendered_views

from aruco_pose.calib.board import DICTIONARIES, Board
from aruco_pose.calib.solve import Options, calibrate, mapping_difference
from aruco_pose.calib.views import Collection

BOARDS = {  # the board calibrate is told of, its print, its corners' span (m), how near it is held (m)
    'chessboard 9x6': (lambda: Board('chessboard', (9, 6), 0.025), lambda: printed_chessboard(9, 6, 0.025),
                       (0.2, 0.125), (0.25, 0.55)),
    'charuco 7x5': (lambda: Board('charuco', (7, 5), 0.04, 0.03, '5x5_100'),
                    lambda: printed_charuco(cv2.aruco.CharucoBoard(
                        (7, 5), 0.04, 0.03, cv2.aruco.getPredefinedDictionary(DICTIONARIES['5x5_100']))),
                    (0.28, 0.2), (0.3, 0.6)),
}


def opencv_plain(board: Board, images: list[np.ndarray], size: tuple[int, int]) -> tuple[np.ndarray, np.ndarray,
                                                                                          float, int]:
    """OpenCV's tutorial calibration of the images: K, D, RMS and the views used."""
    objects, points = [], []
    criteria = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 30, 0.001)
    for gray in images:
        if board.pattern == 'chessboard':
            found, corners = cv2.findChessboardCorners(gray, board.size, flags=cv2.CALIB_CB_ADAPTIVE_THRESH
                                                       | cv2.CALIB_CB_NORMALIZE_IMAGE)
            if found:
                objects.append(board.object_points())
                points.append(cv2.cornerSubPix(gray, corners, (11, 11), (-1, -1), criteria))
            continue
        corners, ids, _, _ = board.charuco_detector().detectBoard(gray)
        if ids is not None and len(ids) >= 6:
            objects.append(board.object_points(ids.ravel()))
            points.append(corners)
    rms, K, D, _, _ = cv2.calibrateCamera(objects, points, size, None, None, flags=cv2.CALIB_FIX_K3)
    return K, D.ravel(), float(rms), len(objects)


def ours(board: Board, images: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray, float, int]:
    """calibrate's: K, D, RMS and the views used."""
    collection = Collection(board)
    for k, gray in enumerate(images):
        collection.add(str(k), gray)
    c = calibrate(collection.views, collection.size, Options())
    return c.K, c.D, c.rms, len(c.per_view)


def trial(lens_name: str, board_name: str, seed: int, views: int) -> dict:
    """One set of views through one lens, calibrated both ways."""
    lens = LENSES[lens_name]
    make_board, make_print, extent, distance = BOARDS[board_name]
    board, size = make_board(), (lens.width, lens.height)
    images = rendered_views(lens, make_print(), extent, views, seed, distance=distance)
    result = {}
    for method, run in (('calibrate', lambda: ours(board, images)),
                        ('OpenCV plain', lambda: opencv_plain(board, images, size))):
        start = time.perf_counter()
        K, D, rms, used = run()
        result[method] = {'seconds': time.perf_counter() - start, 'views_used': used, 'rms_px': rms,
                          'focal_error_pct': float(100 * max(abs(K[0, 0] / lens.K[0, 0] - 1),
                                                             abs(K[1, 1] / lens.K[1, 1] - 1))),
                          'principal_point_error_px': float(np.hypot(K[0, 2] - lens.K[0, 2], K[1, 2] - lens.K[1, 2])),
                          'ray_error_px': mapping_difference(K, D, lens.K, lens.D, size), 'K': K.tolist(),
                          'D': D.tolist()}
    a, b = result['calibrate'], result['OpenCV plain']
    a['from_opencv_px'] = mapping_difference(np.array(a['K']), np.array(a['D']), np.array(b['K']), np.array(b['D']),
                                             size)
    return result


COLUMNS = (('views_used', 'views', '{:.0f}'), ('focal_error_pct', 'focal %', '{:.3f}'),
           ('principal_point_error_px', 'pp px', '{:.2f}'), ('ray_error_px', 'rays px', '{:.2f}'),
           ('rms_px', 'RMS px', '{:.3f}'), ('seconds', 's', '{:.2f}'))


def table(summary: dict) -> str:
    """The printed table: per lens, board and method, the mean over the sets (the worst in brackets)."""
    lines = [f'{"lens":6} {"board":15} {"method":13} ' + ' '.join(f'{h:>15}' for _, h, _ in COLUMNS)
             + f' {"from OpenCV px":>15}']
    for key, methods in summary.items():
        lens, board = key.split(' / ')
        for method, rows in methods.items():
            cells = []
            for name, _, fmt in COLUMNS + (('from_opencv_px', '', '{:.2f}'),):
                values = [r[name] for r in rows if name in r]
                cells.append(f'{fmt.format(np.mean(values))} ({fmt.format(max(values))})' if values else '')
            lines.append(f'{lens:6} {board:15} {method:13} ' + ' '.join(f'{c:>15}' for c in cells))
    return '\n'.join(lines)


def main(argv: list[str] | None = None) -> int:
    """The bench_calibrate command."""
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--sets', type=int, default=3, help='sets of views per lens and board')
    parser.add_argument('--views', type=int, default=30, help='views per set')
    parser.add_argument('--out', default='runs/bench_calibrate.json')
    args = parser.parse_args(argv)
    summary: dict[str, dict[str, list]] = {}
    for lens in LENSES:
        for board in BOARDS:
            rows = [trial(lens, board, seed, args.views) for seed in range(args.sets)]
            summary[f'{lens} / {board}'] = {m: [r[m] for r in rows] for m in ('calibrate', 'OpenCV plain')}
    print(table(summary))
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps({'sets': args.sets, 'views': args.views, 'results': summary}, indent=1))
    print(f'wrote {out}')
    return 0
