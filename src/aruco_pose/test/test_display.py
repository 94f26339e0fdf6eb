"""What aruco_pose shows: the camera mountings as transforms, the pad as markers; checked against the geometry."""
import math

import numpy as np
from builtin_interfaces.msg import Time
from scipy.spatial.transform import Rotation
from visualization_msgs.msg import Marker

from aruco_pose.display import mount_transforms, pad_markers
from aruco_pose.frames import transform
from aruco_pose.pad import Pad, PadMarker, load_pad


def test_each_mounting_becomes_the_transform_of_its_optical_frame_in_base_link():
    mounts = {'front': transform((0.21, 0.0, 0.0), (-math.pi / 2, 0.0, -math.pi / 2)),
              'tilted': transform((0.0, -0.02, 0.05), (3.0, 0.2, -1.2))}
    stamp = Time(sec=7, nanosec=5)
    transforms = mount_transforms(mounts, 'base_link', stamp)
    assert [t.child_frame_id for t in transforms] == ['front', 'tilted']
    for t in transforms:
        assert t.header.frame_id == 'base_link' and (t.header.stamp.sec, t.header.stamp.nanosec) == (7, 5)
        T = np.eye(4)
        r, p = t.transform.rotation, t.transform.translation
        T[:3, :3] = Rotation.from_quat([r.x, r.y, r.z, r.w]).as_matrix()
        T[:3, 3] = p.x, p.y, p.z
        np.testing.assert_allclose(T, mounts[t.child_frame_id], atol=1e-12)


def test_every_pad_marker_is_a_square_of_its_size_position_and_yaw_with_its_id(config_dir):
    pad = Pad('DICT_ARUCO_ORIGINAL', (PadMarker(3, 0.1, (0.2, -0.1), 0.0), PadMarker(8, 0.05, (-0.3, 0.0), 0.7)))
    markers = pad_markers(pad, 'landing_pad', Time()).markers
    squares = [m for m in markers if m.type == Marker.CUBE]
    labels = [m for m in markers if m.type == Marker.TEXT_VIEW_FACING]
    assert len({(m.ns, m.id) for m in markers}) == len(markers) == 4  # RViz replaces markers of the same ns and id
    for square, label, marker in zip(squares, labels, pad.markers):
        assert square.header.frame_id == label.header.frame_id == 'landing_pad' and label.text == str(marker.id)
        assert (square.scale.x, square.scale.y) == (marker.size, marker.size) and square.scale.z < 0.01
        o = square.pose.orientation
        R = Rotation.from_quat([o.x, o.y, o.z, o.w]).as_matrix()
        # The square's corners where the pad's geometry has the marker's corners (its top face at z = 0).
        h = marker.size / 2
        centre = np.array([square.pose.position.x, square.pose.position.y, square.pose.position.z])
        corners = np.array([centre + R @ [x, y, square.scale.z / 2] for x, y in ((-h, h), (h, h), (h, -h), (-h, -h))])
        np.testing.assert_allclose(corners, marker.corners(), atol=1e-12)
    assert len(pad_markers(load_pad(config_dir / 'pads' / 'multisize_apriltag.yaml'), 'p', Time()).markers) == 4
