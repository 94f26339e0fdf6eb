"""A pad YAML's carrier block reaches the nodes land starts: the filter's pad_max_* and the controller's geofence,
widened by how far the robot may drive; a still pad changes neither."""
import re

import yaml

from landing_bringup.carrier import carrier_parameters, configured_geofence, geofence_parameters
from landing_bringup.land import _commands, _share, parse_args


def _pad(name: str) -> str:
    return str(_share('ardrone_sim', 'pads', name))


def test_a_pad_on_a_robot_sets_the_filters_limits_and_widens_the_geofence_by_its_range():
    robot = _pad('robot_130mm.yaml')
    assert carrier_parameters(robot) == {'pad_max_speed': 1.0, 'pad_max_turn_rate': 0.5, 'pad_max_accel': 0.5}
    assert geofence_parameters(robot, 6.0) == {'geofence': 9.0}
    assert carrier_parameters(_pad('paper_130mm.yaml')) == {} and geofence_parameters(_pad('paper_130mm.yaml'),
                                                                                     6.0) == {}
    assert carrier_parameters(None) == {} and geofence_parameters(None, 6.0) == {}


def test_land_hands_a_moving_scenarios_carrier_to_the_filter_and_the_controller(tmp_path):
    params = str(_share('landing_bringup', 'config', 'landing.yaml'))
    assert configured_geofence(params) == yaml.safe_load(open(params))['landing_controller']['ros__parameters'][
        'geofence']
    scenario = str(_share('ardrone_sim', 'sim', 'moving_line_0.5.yaml'))
    commands = _commands(parse_args(['--scenario', scenario]), params, False)

    def given(label: str) -> dict[str, str]:
        argv = commands[label]
        return dict(re.match(r'([^:]+):=(.*)', argv[k + 1]).groups() for k, a in enumerate(argv) if a == '-p')

    assert given('landing_ekf')['pad_max_speed'] == '1.0'
    assert float(given('landing_controller')['geofence']) == configured_geofence(params) + 3.0
