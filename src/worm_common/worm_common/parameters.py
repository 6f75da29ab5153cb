"""
A node's parameters as one table: declared, validated and updated through one path.

A node lists its parameters once as :class:`ParameterSpec` rows (name, default, description,
range, read-only, dynamic typing), usually built over its frozen config dataclass with
:func:`specs_for`, so a default is never restated. :func:`declare` declares them all and builds
the config in one call; :func:`on_change` routes run-time updates through the same builder and
answers rclpy's ``SetParametersResult`` with the builder's reason. The table itself imports no
ROS (only :meth:`ParameterSpec.descriptor` does), so glue modules that define one load anywhere.
"""

from __future__ import annotations

from collections.abc import Callable, Collection, Mapping, Sequence
from dataclasses import dataclass, fields, is_dataclass
from enum import Enum
from typing import Any, TypeVar

from worm_common.errors import StartRefusedError
from worm_description.errors import WormError


__all__ = ['ParameterSpec', 'declare', 'on_change', 'plain', 'ros_value', 'specs_for']

C = TypeVar('C')
#: Errors a config builder raises for a bad value (their text is the refusal's reason).
REFUSALS: tuple[type[Exception], ...] = (WormError, TypeError, ValueError)


def ros_value(value: Any) -> Any:
    """A Python default as a ROS parameter value: enums by value, tuples as lists."""
    if isinstance(value, Enum):
        return value.value
    if isinstance(value, tuple):
        return [ros_value(v) for v in value]
    return value


def plain(value: Any) -> Any:
    """A ROS parameter value as plain Python: arrays (rclpy's ``array.array``) as tuples."""
    if isinstance(value, (list, tuple)) or type(value).__name__ == 'array':
        return tuple(value)
    return value


@dataclass(frozen=True)
class ParameterSpec:
    """One declared parameter."""

    name: str
    default: Any
    description: str
    #: Fixed after start-up (rclpy refuses a set with its own reason).
    read_only: bool = False
    #: Accepts any type (a name or a number, a scalar or a list).
    dynamic: bool = False
    #: Inclusive numeric range, enforced by the runtime on declare and set.
    range: tuple[float, float] | None = None

    def descriptor(self) -> Any:
        """The ``rcl_interfaces/ParameterDescriptor`` of this row."""
        from worm_common import ros
        descriptor = ros.ParameterDescriptor(description=self.description,
                                             read_only=self.read_only,
                                             dynamic_typing=self.dynamic)
        if self.range is not None:
            low, high = self.range
            if isinstance(self.default, int) and not isinstance(self.default, bool):
                descriptor.integer_range = [ros.IntegerRange(from_value=int(low),
                                                             to_value=int(high), step=0)]
            else:
                descriptor.floating_point_range = [ros.FloatingPointRange(
                    from_value=float(low), to_value=float(high), step=0.0)]
        return descriptor


def specs_for(defaults: Any, descriptions: Mapping[str, str], *,
              read_only: Collection[str] = (), dynamic: Collection[str] = (),
              ranges: Mapping[str, tuple[float, float]] | None = None,
              only: Sequence[str] | None = None) -> tuple[ParameterSpec, ...]:
    """
    One row per field of the dataclass instance ``defaults`` (or of ``only``), in field order.

    Every row needs a description; a name in ``read_only``, ``dynamic`` or ``ranges`` that is
    not a row is a mistake of the table and raises ValueError, as does a missing description.
    """
    if not is_dataclass(defaults) or isinstance(defaults, type):
        raise TypeError(f'specs_for needs a dataclass instance, got {defaults!r}')
    names = list(only) if only is not None else [f.name for f in fields(defaults)]
    ranges = ranges or {}
    unknown = (set(read_only) | set(dynamic) | set(ranges)) - set(names)
    missing = [n for n in names if n not in descriptions]
    if unknown or missing:
        raise ValueError(f'parameter table: unknown {sorted(unknown)}, undescribed {missing}')
    return tuple(ParameterSpec(n, ros_value(getattr(defaults, n)), descriptions[n],
                               n in read_only, n in dynamic, ranges.get(n)) for n in names)


def declare(node: Any, specs: Sequence[ParameterSpec], build: Callable[[dict[str, Any]], C],
            what: str = 'parameters') -> C:
    """
    Declare every row on ``node``, then build the config from the values given at start-up.

    A value the builder refuses is logged as fatal, naming it, and raised as StartRefusedError
    (the builder's error its cause): the node does not start with a configuration it cannot
    honour, and ``node_main.spin_node`` ends it with 1 and no traceback.
    """
    try:
        # The runtime refuses an override of the wrong type or out of its range here (rclpy's
        # InvalidParameterTypeException, InvalidParameterValueException: ValueError and kin).
        values = {s.name: plain(node.declare_parameter(s.name, s.default, s.descriptor()).value)
                  for s in specs}
        return build(values)
    except (*REFUSALS, *_declare_refusals()) as err:
        node.get_logger().fatal(f'invalid {what}: {err}')
        raise StartRefusedError(f'invalid {what}: {err}') from err


def _declare_refusals() -> tuple[type[Exception], ...]:
    """The runtime's exceptions for an override it refuses at declaration."""
    from worm_common import ros
    return tuple(ros.PARAMETER_REFUSALS)


def on_change(node: Any, specs: Sequence[ParameterSpec],
              apply: Callable[[dict[str, Any]], None]) -> None:
    """
    Route run-time updates of the table's parameters to ``apply`` (changed values only).

    ``apply`` validates and takes effect, or raises one of :data:`REFUSALS`: the update is then
    refused with that reason and the node keeps its configuration.
    """
    from worm_common import ros
    known = {s.name for s in specs}

    def callback(params: list[Any]) -> Any:
        changes = {p.name: plain(p.value) for p in params if p.name in known}
        if changes:
            try:
                apply(changes)
            except REFUSALS as err:
                node.get_logger().warning(f'parameter update refused: {err}')
                return ros.SetParametersResult(successful=False, reason=str(err))
        return ros.SetParametersResult(successful=True)

    node.add_on_set_parameters_callback(callback)
