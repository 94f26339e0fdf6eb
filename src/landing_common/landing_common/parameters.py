"""A node's parameters from one place, without ROS: each field of a core's config dataclass carries its default, unit,
description, range or choices, and whether a change can apply in flight, as field metadata (`param`). From it come
the node's declarations (node_parameters.py), the checks of a value and of the whole config, the lockstep and
offline runs' configs from a YAML, and the parameter tables of the docs.

  @dataclass
  class Config:
      gain: float = param(1.2, 'gain of the height loop', unit='1/s', low=0.0, high=10.0, live=True)
      mode: str = param('land', 'what the failsafe does', choices=('land', 'hover'), live=True)
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any, Iterable


KINDS = {int: 'an integer', float: 'a number', str: 'a string', bool: 'true or false', list: 'a list'}


def param(default: Any, description: str, *, unit: str = '', low: float | None = None, high: float | None = None,
          choices: Iterable[str] | None = None, live: bool = False) -> Any:
    """A config field that is a node parameter: its default, what it means, and the values it may take; live when
    a change applies in flight (else the node declares it read-only)."""
    meta = {'description': description, 'unit': unit, 'range': None if low is None else (low, high),
            'choices': None if choices is None else tuple(choices), 'live': live}
    if isinstance(default, (list, dict)):
        return dataclasses.field(default_factory=lambda: type(default)(default), metadata={'param': meta})
    return dataclasses.field(default=default, metadata={'param': meta})


@dataclass(frozen=True)
class Spec:
    """One parameter: its name on the node, default and what param() said of it."""

    name: str
    default: Any
    description: str
    unit: str = ''
    range: tuple | None = None
    choices: tuple | None = None
    live: bool = False

    def problem(self, value: Any) -> str | None:
        """Why value does not fit this parameter, or None: the type of the default, the range, the choices."""
        expected = type(self.default)
        if expected is float and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        if not isinstance(value, expected) or (expected is int and isinstance(value, bool)):
            return f'parameter {self.name}: {value!r} is not {KINDS.get(expected, expected.__name__)}'
        if self.range is not None and not self.range[0] <= value <= self.range[1]:
            return f'parameter {self.name}: {value!r} is outside {self.range[0]}-{self.range[1]}{self._unit()}'
        if self.choices is not None and value not in self.choices:
            return f'parameter {self.name}: {value!r} is not one of {", ".join(self.choices)}'
        return None

    def text(self) -> str:
        """The description a node declares: the meaning, the unit, and the choices."""
        unit = f' [{self.unit}]' if self.unit else ''
        choices = f' (one of: {", ".join(self.choices)})' if self.choices else ''
        return f'{self.description}{unit}{choices}'

    def _unit(self) -> str:
        return f' {self.unit}' if self.unit else ''


def specs_of(config_type: type, **overrides: Any) -> list[Spec]:
    """The parameters of a config dataclass (its param() fields, in order); overrides change defaults by name."""
    out = []
    for f in dataclasses.fields(config_type):
        meta = f.metadata.get('param')
        if meta is None:
            continue
        default = f.default_factory() if f.default is dataclasses.MISSING else f.default
        out.append(Spec(f.name, overrides.get(f.name, default), meta['description'], meta['unit'], meta['range'],
                        meta['choices'], meta['live']))
    return out


def problems(specs: Iterable[Spec], values: dict) -> list[str]:
    """What is wrong with each value a spec names (missing ones are not checked)."""
    return [p for s in specs if s.name in values for p in [s.problem(values[s.name])] if p]


def build(config_type: type, values: dict, **extra: Any) -> Any:
    """The config of the values its param() fields name (others are left out), checked field by field and then
    by the config's own check() if it has one; ValueError naming the parameter that does not fit."""
    specs = specs_of(config_type)
    found = problems(specs, values)
    if found:
        raise ValueError(found[0])
    config = config_type(**{s.name: values[s.name] for s in specs if s.name in values}, **extra)
    check = getattr(config, 'check', None)
    if check is not None:
        check()
    return config


def unknown(values: dict, specs: Iterable[Spec]) -> list[str]:
    """The names in values that no spec declares (a YAML key that would be ignored)."""
    names = {s.name for s in specs}
    return sorted(k for k in values if k not in names)


def yaml_text(value: Any) -> str:
    """A default as it is written in a ros__parameters YAML file (true, not True)."""
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, list):
        return '[' + ', '.join(yaml_text(v) for v in value) + ']'
    return str(value)


def markdown_table(specs: Iterable[Spec]) -> str:
    """The parameter table of the docs: name, default, unit, range or choices, live or not, meaning."""
    lines = ['| parameter | default | unit | range | live | meaning |', '|---|---|---|---|---|---|']
    for s in specs:
        allowed = ', '.join(s.choices) if s.choices else ('' if s.range is None else f'{s.range[0]} - {s.range[1]}')
        default = '""' if s.default == '' else f'`{yaml_text(s.default)}`'
        lines.append(f'| `{s.name}` | {default} | {s.unit} | {allowed} | {"yes" if s.live else ""} | '
                     f'{s.description} |')
    return '\n'.join(lines)
