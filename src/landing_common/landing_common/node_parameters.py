"""Declares a node's parameters from their specs (parameters.py) and keeps them honest at run time: each with its
description, unit, range or choices, read-only unless a change applies in flight; the values checked at start (a
ParameterException naming the parameter stops the node); a change (`ros2 param set`) checked the same way and by
the whole config's cross-checks, refused with the reason, and, once accepted, logged and handed to the node."""
from __future__ import annotations

from typing import Any, Callable, Iterable

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor, SetParametersResult
from rclpy.exceptions import ParameterException
from rclpy.node import Node
from rclpy.parameter import Parameter

from .parameters import Spec, problems


class ParameterRefused(ParameterException):
    """A parameter the node cannot start with; the message names it."""

    def __init__(self, message: str):
        super().__init__(message, [])
        self.message = message

    def __str__(self) -> str:
        return self.message


class NodeParameters:
    """The declared values (values[name]); on_change(values) gets every accepted change, check(values) may raise
    ValueError to refuse one that contradicts another parameter."""

    def __init__(self, node: Node, specs: Iterable[Spec], on_change: Callable[[dict], None] | None = None,
                 check: Callable[[dict], Any] | None = None):
        self.node = node
        self.specs = {s.name: s for s in specs}
        self.on_change = on_change
        self.check = check
        self.values = {s.name: node.declare_parameter(s.name, s.default, descriptor(s)).value
                       for s in self.specs.values()}
        found = problems(self.specs.values(), self.values)
        if found:
            raise ParameterRefused(found[0])
        self._validate(self.values)
        node.add_on_set_parameters_callback(self._on_set)
        node.add_post_set_parameters_callback(self._after_set)

    def _validate(self, values: dict) -> None:
        if self.check is not None:
            try:
                self.check(values)
            except ValueError as exc:
                raise ParameterRefused(str(exc)) from exc

    def _on_set(self, changes: list[Parameter]) -> SetParametersResult:
        mine = [p for p in changes if p.name in self.specs]
        for p in mine:
            spec = self.specs[p.name]
            if not spec.live:  # the descriptor refuses it first; a node may declare one read-only at run time too
                return SetParametersResult(successful=False, reason=f'parameter {p.name} is read-only: a change '
                                                                     'cannot apply while the node runs')
            reason = spec.problem(p.value)
            if reason:
                return SetParametersResult(successful=False, reason=reason)
        if mine and self.check is not None:
            try:
                self.check({**self.values, **{p.name: p.value for p in mine}})
            except ValueError as exc:
                return SetParametersResult(successful=False, reason=str(exc))
        return SetParametersResult(successful=True)

    def _after_set(self, changes: list[Parameter]) -> None:
        mine = [p for p in changes if p.name in self.specs]
        if not mine:
            return
        for p in mine:
            spec = self.specs[p.name]
            value = float(p.value) if isinstance(spec.default, float) else p.value
            self.node.get_logger().info(f'parameter {p.name}: {self.values[p.name]!r} -> {value!r}')
            self.values[p.name] = value
        if self.on_change is not None:
            self.on_change(dict(self.values))


def descriptor(spec: Spec) -> ParameterDescriptor:
    """The ROS descriptor of a spec: its text, its range, read-only unless live."""
    d = ParameterDescriptor(description=spec.text(), read_only=not spec.live)
    if spec.choices:
        d.additional_constraints = 'one of: ' + ', '.join(spec.choices)
    if spec.range is not None:
        low, high = spec.range
        if isinstance(spec.default, int) and not isinstance(spec.default, bool):
            d.integer_range = [IntegerRange(from_value=int(low), to_value=int(high), step=1)]
        else:
            d.floating_point_range = [FloatingPointRange(from_value=float(low), to_value=float(high))]
    return d
