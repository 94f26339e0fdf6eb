"""One source per parameter: a config dataclass's param() fields give the specs, the checks and the docs' table."""
from dataclasses import dataclass

import pytest

from landing_common.parameters import build, markdown_table, param, problems, specs_of, unknown


@dataclass
class Config:
    gain: float = param(1.2, 'gain of the height loop', unit='1/s', low=0.0, high=10.0, live=True)
    retries: int = param(3, 'retries before aborting', low=0, high=20, live=True)
    mode: str = param('land', 'what the failsafe does', choices=('land', 'hover'), live=True)
    mount: list = param([0.1, 0.0, 0.0], 'camera in base_link', unit='m')
    frame: str = param('base_link', 'body frame')
    not_a_parameter: int = 7

    def check(self) -> None:
        if self.retries > 10 and self.mode == 'hover':
            raise ValueError('parameter retries: at most 10 with mode hover')


def test_the_specs_are_the_param_fields_in_order_with_what_each_said():
    specs = specs_of(Config, frame='map')
    assert [s.name for s in specs] == ['gain', 'retries', 'mode', 'mount', 'frame']
    gain, _, mode, mount, frame = specs
    assert (gain.default, gain.unit, gain.range, gain.live) == (1.2, '1/s', (0.0, 10.0), True)
    assert mode.choices == ('land', 'hover') and not mount.live and frame.default == 'map'
    assert gain.text() == 'gain of the height loop [1/s]' and 'one of: land, hover' in mode.text()
    assert Config().mount is not Config().mount  # a list default is each instance's own


@pytest.mark.parametrize('values, said', [
    ({'gain': 11.0}, 'parameter gain: 11.0 is outside 0.0-10.0 1/s'),
    ({'gain': 'fast'}, "parameter gain: 'fast' is not a number"),
    ({'retries': 2.5}, 'parameter retries: 2.5 is not an integer'),
    ({'retries': True}, 'parameter retries: True is not an integer'),
    ({'mode': 'circle'}, "parameter mode: 'circle' is not one of land, hover"),
    ({'retries': 12, 'mode': 'hover'}, 'parameter retries: at most 10 with mode hover'),
])
def test_a_value_that_does_not_fit_is_refused_naming_the_parameter(values, said):
    with pytest.raises(ValueError, match=said):
        build(Config, values)


def test_a_whole_number_fits_a_float_and_unknown_names_are_found():
    config = build(Config, {'gain': 2, 'mode': 'hover', 'other': 1})
    assert config.gain == 2 and config.mode == 'hover' and config.not_a_parameter == 7
    assert problems(specs_of(Config), {'gain': 2}) == []
    assert unknown({'gain': 1.0, 'gian': 1.0, 'use_sim_time': True}, specs_of(Config)) == ['gian', 'use_sim_time']


def test_the_docs_table_has_a_row_per_parameter_as_the_yaml_writes_it():
    table = markdown_table(specs_of(Config)).splitlines()
    assert table[0] == '| parameter | default | unit | range | live | meaning |' and len(table) == 7
    assert table[2] == '| `gain` | `1.2` | 1/s | 0.0 - 10.0 | yes | gain of the height loop |'
    assert table[4] == '| `mode` | `land` |  | land, hover | yes | what the failsafe does |'
    assert table[5] == '| `mount` | `[0.1, 0.0, 0.0]` | m |  |  | camera in base_link |'
