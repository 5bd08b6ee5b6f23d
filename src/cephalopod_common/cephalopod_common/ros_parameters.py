"""A parameter dataclass as ROS 2 parameters: ranged descriptors, validated in on_set, applied in post_set.

Every leaf field ``section.name`` of the dataclass becomes the ROS parameter
``prefix.section.name``. Its ParameterDescriptor carries the description, the
unit and the valid set of the field's declaration
(:func:`cephalopod_common.parameters.param`): a FloatingPointRange or
IntegerRange for numbers, the choices for strings; ``ros2 param describe``
shows them. As in ros2/demos (``set_parameters_callback.py``), an update is
validated in the on-set callback, by building the dataclass with the new
values, and applied in the post-set callback; a refused update names the
full parameter and its valid set.
"""
from __future__ import annotations

from collections.abc import Callable
from typing import Generic, TypeVar

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor, SetParametersResult
from rclpy.exceptions import InvalidParameterValueException
from rclpy.node import Node
from rclpy.parameter import Parameter

from .parameters import ParameterError, Parameters, Spec, field_spec, flatten, leaves, rebuild

P = TypeVar("P", bound=Parameters)


def descriptor(name: str, spec: Spec | None) -> ParameterDescriptor:
    """The descriptor of one parameter from its field's declaration."""
    result = ParameterDescriptor(name=name, read_only=spec is not None and spec.read_only)
    if spec is None:
        return result
    unit = f" ({spec.unit})" if spec.unit and spec.bounds is None else ""   # a range states its unit
    valid = f"; valid {spec.valid_text()}" if spec.valid_text() else ""
    result.description = f"{spec.description}{unit}{valid}"
    if spec.bounds is not None and spec.kind is float:
        result.floating_point_range = [FloatingPointRange(from_value=float(spec.bounds[0]),
                                                          to_value=float(spec.bounds[1]), step=0.0)]
    elif spec.bounds is not None and spec.kind is int:
        result.integer_range = [IntegerRange(from_value=int(spec.bounds[0]), to_value=int(spec.bounds[1]),
                                             step=1)]
    elif spec.choices is not None:
        result.additional_constraints = spec.valid_text()
    return result


def _declare(node: Node, name: str, value: object, spec: Spec | None) -> object:
    """Declare one parameter; a start value outside the descriptor's range is the declaration's error
    (its name once, its valid range with the unit), not rclpy's."""
    try:
        return node.declare_parameter(name, value, descriptor(name, spec)).value
    except InvalidParameterValueException:
        override = node._parameter_overrides.get(name)   # what -p gave: rclpy keeps it only here
        if spec is not None and override is not None:
            spec.check(name, override.value)
        raise


class ParameterBridge(Generic[P]):
    """Declares ``params`` on ``node`` under ``prefix`` and keeps ``self.params`` in step with updates.

    Values given at start (``-p name:=value``, a params file) override the
    dataclass's; an invalid one raises ParameterError, which the node kit
    reports as a bad start parameter. ``check(params)``, where given, is the
    node's own rule on top of the declarations (raises ParameterError); it
    runs at start and on every update. ``on_change(params, names)`` runs after
    each accepted update. Fields declared ``read_only`` are set at start only.
    A field that the node declares itself (rclpy's ``use_sim_time``) is read,
    not declared again.
    """

    def __init__(self, node: Node, params: P, prefix: str = "", *,
                 check: Callable[[P], None] | None = None,
                 on_change: Callable[[P, list[str]], None] | None = None) -> None:
        self.prefix = prefix
        self.check = check
        self.on_change = on_change
        specs = {name: field_spec(f) for name, f, _ in leaves(params, prefix)}
        overrides = {}
        for name, value in flatten(params, prefix).items():
            declared = node.get_parameter(name).value if node.has_parameter(name) \
                else _declare(node, name, value, specs[name])
            if declared != value:
                overrides[name] = declared
        self.names = frozenset(flatten(params, prefix))
        self.params: P = self._checked(rebuild(params, prefix, overrides) if overrides else params)
        node.add_on_set_parameters_callback(self._validate)
        node.add_post_set_parameters_callback(self._apply)

    def _changes(self, parameters: list[Parameter]) -> dict[str, object]:
        return {p.name: p.value for p in parameters if p.name in self.names}

    def _validate(self, parameters: list[Parameter]) -> SetParametersResult:
        changes = self._changes(parameters)
        if changes:
            try:
                self._checked(rebuild(self.params, self.prefix, changes))
            except ParameterError as error:
                return SetParametersResult(successful=False, reason=str(error))
        return SetParametersResult(successful=True)

    def _checked(self, params: P) -> P:
        if self.check is not None:
            self.check(params)
        return params

    def _apply(self, parameters: list[Parameter]) -> None:
        changes = self._changes(parameters)
        if changes:
            self.params = rebuild(self.params, self.prefix, changes)
            if self.on_change is not None:
                self.on_change(self.params, sorted(changes))
