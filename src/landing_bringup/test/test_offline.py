"""The offline replay's parameters: the nodes' own names, defaults and ranges, read from the same YAML."""
from pathlib import Path

import pytest
import yaml
from aruco_pose.stream import PARAMETERS, ParameterError
from landing_bringup.offline import node_parameters
from landing_ekf.inputs import parameter_specs


def _file(tmp_path, text):
    path = tmp_path / 'params.yaml'
    path.write_text(text)
    return path


def test_the_file_overrides_the_defaults_and_use_sim_time_is_ignored(tmp_path):
    path = _file(tmp_path, 'landing_ekf:\n  ros__parameters:\n    rate: 25.0\n    use_sim_time: true\n')
    values = node_parameters(path, 'landing_ekf', parameter_specs())
    history = next(spec.default for spec in parameter_specs() if spec.name == 'history')
    assert values['rate'] == 25.0 and values['history'] == history
    assert node_parameters(path, 'aruco_pose', PARAMETERS, pad_file='pad.yaml')['pad_file'] == 'pad.yaml'


@pytest.mark.parametrize('text, said', [
    ('aruco_pose:\n  ros__parameters:\n    trackin: false\n', 'parameter trackin: aruco_pose has no such parameter'),
    ('aruco_pose:\n  ros__parameters:\n    track_margin: 9.0\n', 'parameter track_margin: 9.0 is outside 0.05-5.0'),
    ('aruco_pose:\n  ros__parameters:\n    corner_refinement: magic\n', 'corner_refinement: .magic. is not one of'),
    ('aruco_pose:\n  ros__parameters:\n    tracking: 3\n', 'parameter tracking: 3 is not true or false'),
    ('aruco_pose: [1\n', 'parameters file'),
])
def test_an_unknown_or_out_of_range_parameter_is_refused_with_its_name(tmp_path, text, said):
    with pytest.raises(ParameterError, match=said):
        node_parameters(_file(tmp_path, text), 'aruco_pose', PARAMETERS)


def test_every_parameter_of_the_shipped_landing_yaml_is_known_to_its_node_and_in_range():
    """config/landing.yaml, read through each node's own specs (the driver's and the controller's too): a renamed or
    mistyped key, or a value out of its range, fails here rather than when a node starts in flight."""
    from ament_index_python.packages import get_package_share_directory
    from ardrone_driver.parameters import parameter_specs as driver_specs
    from landing_controller.parameters import parameter_specs as controller_specs
    path = Path(get_package_share_directory('landing_bringup'), 'config', 'landing.yaml')
    nodes = {'ardrone_driver': driver_specs(), 'aruco_pose': PARAMETERS, 'landing_ekf': parameter_specs(),
             'landing_controller': controller_specs()}
    data = yaml.safe_load(path.read_text())
    assert set(data) == set(nodes)
    for node, specs in nodes.items():
        values = node_parameters(path, node, specs)
        given = data[node]['ros__parameters']
        assert given and all(values[name] == value for name, value in given.items() if name != 'use_sim_time')
