"""calibrate: a camera's lens from views of a chessboard or a ChArUco board, with camera_calibration's
cameracalibrator's option names: from a folder of images (--images), a bag's image topic (--bag, --topic), or live
from the topic `image` (remap it: --ros-args -r image:=ardrone/front/image_raw; --camera switches the AR.Drone's
stream first). Writes --out (a camera_calibration_parsers YAML that aruco_pose and the driver read), and beside it
<out>_report.json and <out>_corners.png.

Bad input (a missing folder, images without the board, images of different sizes, an unknown dictionary, a malformed
--size, too few usable views) is one line on stderr and exit code 2, and no file is written.
"""
from __future__ import annotations

import argparse
import json
import sys
from collections import Counter
from pathlib import Path

import cv2
import numpy as np

from .board import DICTIONARIES, PATTERNS, Board, BoardError, parse_size
from .picture import draw
from .solve import PARAMETERS, Calibration, CalibrationError, Options, calibrate, camera_yaml, report
from .sources import bag_images, folder_images
from .views import ENOUGH_VIEWS, MAX_BLUR, Collection


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog='calibrate', description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    source = parser.add_mutually_exclusive_group()
    source.add_argument('--images', metavar='FOLDER', help='a folder of image files')
    source.add_argument('--bag', help='a rosbag2 bag (with --topic)')
    parser.add_argument('--topic', help="the bag's image topic (sensor_msgs Image or CompressedImage)")
    parser.add_argument('--pattern', choices=PATTERNS, default='chessboard')
    parser.add_argument('-s', '--size', required=True, help='chessboard: interior corners; charuco: squares (NxM)')
    parser.add_argument('-q', '--square', type=float, required=True, help='square edge (m)')
    parser.add_argument('--charuco_marker_size', type=float, default=0.0, help="a ChArUco marker's edge (m)")
    parser.add_argument('--aruco_dict', default='4x4_50', help=f'ChArUco dictionary: {", ".join(DICTIONARIES)}')
    parser.add_argument('--camera_name', default='camera', help='camera_name in the YAML')
    parser.add_argument('-k', '--k-coefficients', type=int, default=2, dest='k',
                        help='radial distortion coefficients to fit, 0-3 (plumb_bob)')
    parser.add_argument('--fix-principal-point', action='store_true', help='the principal point at the centre')
    parser.add_argument('--fix-aspect-ratio', action='store_true', help='fx = fy')
    parser.add_argument('--zero-tangent-dist', action='store_true', help='p1 = p2 = 0')
    parser.add_argument('--max-blur', type=float, default=MAX_BLUR, help="a view's widest edge rise (px)")
    parser.add_argument('--camera', choices=['front', 'bottom'], help="live: switch the AR.Drone's stream first")
    parser.add_argument('--max-views', type=int, default=ENOUGH_VIEWS,
                        help='live: stop after this many views (or once the coverage is full)')
    parser.add_argument('--timeout', type=float, help='live: stop after this long (s)')
    parser.add_argument('-o', '--out', required=True, help='the calibration YAML to write')
    return parser


def main(argv: list[str] | None = None) -> int:
    """The calibrate command: 0 written (even with warnings), 2 bad input or no calibration."""
    argv = list(sys.argv[1:] if argv is None else argv)
    ros_args = argv[argv.index('--ros-args'):] if '--ros-args' in argv else []
    args = _parser().parse_args(argv[:len(argv) - len(ros_args)])
    try:
        calibration, background, found, refused = _run(args, ros_args)
    except (BoardError, CalibrationError, ValueError) as exc:
        print(f'calibrate: {exc}', file=sys.stderr)
        return 2
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(camera_yaml(calibration, args.camera_name))
    data = report(calibration, found, refused)
    stem = out.with_suffix('')
    Path(f'{stem}_report.json').write_text(json.dumps(data, indent=1))
    cv2.imwrite(f'{stem}_corners.png', draw(calibration, background))
    _print(calibration, data, out, stem)
    return 0


def _run(args: argparse.Namespace, ros_args: list[str]) -> tuple[Calibration, np.ndarray | None, int,
                                                                  list[tuple[str, str]]]:
    """The views collected from the source chosen, and the calibration from them."""
    if not 0 <= args.k <= 3:
        raise ValueError(f'-k {args.k}: 0 to 3 radial coefficients (plumb_bob, what aruco_pose reads)')
    if args.bag and not args.topic:
        raise ValueError('--bag needs --topic (the image topic in it)')
    board = Board(args.pattern, parse_size(args.size), args.square, args.charuco_marker_size, args.aruco_dict)
    options = Options(args.k, args.fix_principal_point, args.fix_aspect_ratio, args.zero_tangent_dist)
    collection = Collection(board, args.max_blur)
    background, found = None, 0
    if args.images or args.bag:
        for name, gray in folder_images(args.images) if args.images else bag_images(args.bag, args.topic):
            found += 1
            if isinstance(gray, str):
                collection.refused.append((name, gray))
            elif collection.add(name, gray) is not None and background is None:
                background = gray
    else:
        from .live import collect
        background = collect(collection, ros_args, args.camera, args.max_views, args.timeout)
        found = len(collection.views) + len(collection.refused)
    if not collection.views:
        reasons = Counter(why for _, why in collection.refused).most_common(2)
        raise CalibrationError(f'no usable view of the {args.size} {args.pattern} in {found} images ('
                               + '; '.join(f'{n}: {why}' for why, n in reasons) + ')')
    return calibrate(collection.views, collection.size, options), background, found, collection.refused


def _print(c: Calibration, data: dict, out: Path, stem: Path) -> None:
    """The report as a person reads it."""
    refused = Counter(r['why'].split(' (')[0] for r in data['views_refused'])
    print(f'{data["views_found"]} images, {data["views_used"]} views used, {len(data["views_refused"])} refused'
          + (' (' + ', '.join(f'{n} {why}' for why, n in refused.most_common()) + ')' if refused else ''))
    print(f'RMS reprojection error {c.rms:.3f} px (worst view {max(e for _, e in c.per_view):.3f} px); corners '
          f'cover {100 * c.coverage:.0f} % of the image')
    for name in PARAMETERS:
        p = data['parameters'][name]
        print(f'  {name:>3} {p["value"]:12.5f} +- {p["std"]:.5f}')
    for warning in c.warnings:
        print(f'WARNING: {warning}')
    print(f'wrote {out}, {stem}_report.json, {stem}_corners.png')


if __name__ == '__main__':
    sys.exit(main())
