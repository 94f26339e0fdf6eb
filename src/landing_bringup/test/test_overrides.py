"""land runs the nodes with the parameters file: what it sets over it on their command lines is only OVERRIDES
(the simulated drone's ports, the one commander, the scenario's pad, sim time), never a tunable of the file."""
import re

import yaml

from landing_bringup.land import OVERRIDES, _commands, _share, parse_args


def _set_on_command_line(argv: list[str]) -> set[str]:
    return {re.match(r'([^:]+):=', argv[k + 1]).group(1) for k, a in enumerate(argv) if a == '-p'}


def test_land_sets_nothing_over_the_parameters_file_but_its_listed_overrides():
    params = str(_share('landing_bringup', 'config', 'landing.yaml'))
    given = yaml.safe_load(open(params))
    for argv, real in ((['--drone-ip', '192.168.1.1'], True), ([], False), (['--real-time-factor', '0.5'], False)):
        commands = _commands(parse_args(argv), params, real)
        nodes = {'driver': 'ardrone_driver', 'aruco_pose': 'aruco_pose', 'landing_ekf': 'landing_ekf',
                 'landing_controller': 'landing_controller'}
        for label, node in nodes.items():
            extra = _set_on_command_line(commands[label]) - {'use_sim_time'}
            assert extra <= set(OVERRIDES[node]), (node, extra - set(OVERRIDES[node]))
            tunables = set(given[node]['ros__parameters']) - set(OVERRIDES[node])
            assert not extra & tunables
