import numpy as np
import pytest


from aruco_pose.pad import PadError, load_pad, pad_from_dict


def test_shipped_pads_load(config_dir):
    paper = load_pad(config_dir / 'pads' / 'paper_130mm.yaml')
    assert paper.dictionary == 'DICT_ARUCO_ORIGINAL'
    assert [(m.id, m.size) for m in paper.markers] == [(42, 0.13)]
    multi = load_pad(config_dir / 'pads' / 'multisize_apriltag.yaml')
    assert [m.id for m in multi.markers] == [0, 1]
    assert paper.carrier is None and multi.carrier is None  # they lie still
    robot = load_pad(config_dir / 'pads' / 'robot_130mm.yaml')
    assert robot.markers == paper.markers
    assert robot.carrier.filter_parameters() == {'pad_max_speed': 1.0, 'pad_max_turn_rate': 0.5,
                                                 'pad_max_accel': 0.5}


def test_corners_follow_opencv_order_and_yaw():
    pad = pad_from_dict({'markers': [{'id': 3, 'size': 0.2, 'position': [1.0, 2.0], 'yaw': np.pi / 2}]})
    corners = pad.markers[0].corners()
    # Yaw +90 deg turns the marker's top-left corner (-0.1, 0.1) to (-0.1, -0.1) about its centre.
    np.testing.assert_allclose(corners[0], [0.9, 1.9, 0.0], atol=1e-12)
    np.testing.assert_allclose(corners.mean(axis=0), [1.0, 2.0, 0.0], atol=1e-12)


@pytest.mark.parametrize('data, field', [
    ({'dictionary': 'DICT_NOPE', 'markers': [{'id': 1, 'size': 0.1}]}, 'dictionary'),
    ({'markers': [{'id': 1, 'size': 0.0}]}, 'markers[0].size'),
    ({'markers': [{'id': 1, 'size': -0.1}]}, 'markers[0].size'),
    ({'markers': [{'id': 1, 'size': 0.1}, {'id': 1, 'size': 0.05}]}, 'markers[1].id'),
    ({'dictionary': 'DICT_4X4_50', 'markers': [{'id': 50, 'size': 0.1}]}, 'markers[0].id'),
    ({'markers': [{'id': 1, 'size': 0.1, 'colour': 'red'}]}, 'markers[0]'),
    ({'markers': [{'id': 1, 'size': 0.1}], 'carrier': {'max_turn_rate': 0.5}}, 'carrier'),
    ({'markers': [{'id': 1, 'size': 0.1}], 'carrier': {'max_speed': 9.0}}, 'carrier.max_speed'),
    ({'markers': [{'id': 1, 'size': 0.1}], 'carrier': {'max_speed': 1.0, 'max_accel': 'fast'}}, 'carrier.max_accel'),
    ({'markers': [{'id': 1, 'size': 0.1}], 'carrier': {'max_speed': 1.0, 'wheels': 4}}, 'carrier'),
    ({'markers': [{'id': 1, 'size': 0.1, 'position': [0.0]}]}, 'markers[0].position'),
    ({'markers': [{'id': 1, 'size': float('nan')}]}, 'markers[0].size'),
    ({'markers': []}, 'markers'),
])
def test_bad_pads_name_the_field(data, field):
    with pytest.raises(PadError) as error:
        pad_from_dict(data)
    assert str(error.value).startswith(field + ':')


def test_unreadable_file_names_the_file(tmp_path):
    bad = tmp_path / 'pad.yaml'
    bad.write_text('markers: [{id: 1, size: 0.1}, {id: 1, size: 0.2}]')
    with pytest.raises(PadError, match=r'pad\.yaml: markers\[1\]\.id: duplicate id 1'):
        load_pad(bad)
    with pytest.raises(PadError, match='cannot read pad file'):
        load_pad(tmp_path / 'missing.yaml')
