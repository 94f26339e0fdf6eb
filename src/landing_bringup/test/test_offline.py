"""The offline replay's parameters: the nodes' own names, defaults and ranges, read from the same YAML."""
import pytest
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
    assert values['rate'] == 25.0 and values['history'] == parameter_specs()['history'][0]
    assert node_parameters(path, 'aruco_pose', PARAMETERS, pad_file='pad.yaml')['pad_file'] == 'pad.yaml'


@pytest.mark.parametrize('text, said', [
    ('aruco_pose:\n  ros__parameters:\n    trackin: false\n', 'parameter trackin: aruco_pose has no such parameter'),
    ('aruco_pose:\n  ros__parameters:\n    track_margin: 9.0\n', 'parameter track_margin: 9.0 is outside 0.05..5.0'),
    ('aruco_pose: [1\n', 'parameters file'),
])
def test_an_unknown_or_out_of_range_parameter_is_refused_with_its_name(tmp_path, text, said):
    with pytest.raises(ParameterError, match=said):
        node_parameters(_file(tmp_path, text), 'aruco_pose', PARAMETERS)
