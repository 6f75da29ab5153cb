"""Parameters with rclpy's API: Parameter, Parameter.Type, descriptor checks and exceptions."""

from __future__ import annotations

from collections.abc import Sequence
from enum import Enum
import math
from typing import Any

from worm_dds.typesupport import message_class


__all__ = [
    'FloatingPointRange', 'IntegerRange', 'InvalidParameterTypeException',
    'InvalidParameterValueException', 'Parameter', 'ParameterAlreadyDeclaredException',
    'ParameterDescriptor', 'ParameterImmutableException', 'ParameterNotDeclaredException',
    'ParameterType', 'ParameterUninitializedException', 'SetParametersResult', 'check_descriptor',
]

ParameterDescriptor = message_class('rcl_interfaces/msg/ParameterDescriptor')
ParameterType = message_class('rcl_interfaces/msg/ParameterType')
FloatingPointRange = message_class('rcl_interfaces/msg/FloatingPointRange')
IntegerRange = message_class('rcl_interfaces/msg/IntegerRange')
SetParametersResult = message_class('rcl_interfaces/msg/SetParametersResult')


def _all(values: Any, kind: type) -> bool:
    return isinstance(values, (list, tuple)) and all(
        isinstance(v, kind) and (kind is bool or not isinstance(v, bool)) for v in values)


class Parameter:
    """A named, typed parameter value."""

    class Type(Enum):
        """Parameter types (rcl_interfaces/ParameterType)."""

        NOT_SET = 0
        BOOL = 1
        INTEGER = 2
        DOUBLE = 3
        STRING = 4
        BYTE_ARRAY = 5
        BOOL_ARRAY = 6
        INTEGER_ARRAY = 7
        DOUBLE_ARRAY = 8
        STRING_ARRAY = 9

        @classmethod
        def from_parameter_value(cls, value: Any) -> Parameter.Type:
            """The type of a Python value; TypeError if it has none."""
            if value is None:
                return cls.NOT_SET
            kind: type
            for kind, scalar in ((bool, cls.BOOL), (int, cls.INTEGER), (float, cls.DOUBLE),
                                 (str, cls.STRING)):
                if isinstance(value, kind):
                    return scalar
            if isinstance(value, (list, tuple)):
                for kind, arr in ((bytes, cls.BYTE_ARRAY), (bool, cls.BOOL_ARRAY),
                                  (int, cls.INTEGER_ARRAY), (float, cls.DOUBLE_ARRAY),
                                  (str, cls.STRING_ARRAY)):
                    if _all(value, kind):
                        return arr
                raise TypeError(
                    f"The given value is not a list of one of the allowed types '{value}'.")
            raise TypeError(f"The given value is not one of the allowed types '{value}'.")

        def check(self, value: Any) -> bool:
            """True if ``value`` is of this type."""
            try:
                actual = Parameter.Type.from_parameter_value(value)
            except TypeError:
                return False
            if actual == self:
                return True
            empty_list = isinstance(value, (list, tuple)) and not value
            return empty_list and self.name.endswith('_ARRAY')

    def __init__(self, name: str, type_: Parameter.Type | None = None, value: Any = None):
        if type_ is None:
            type_ = Parameter.Type.from_parameter_value(value)
        if not isinstance(type_, Parameter.Type):
            raise TypeError(f"type must be an instance of '{Parameter.Type!r}'")
        if not type_.check(value):
            raise ValueError(f"Type '{type_}' and value '{value}' do not agree")
        self._name = name
        self._type = type_
        self._value = list(value) if isinstance(value, tuple) else value

    @property
    def name(self) -> str:
        """The parameter's name."""
        return self._name

    @property
    def type_(self) -> Parameter.Type:
        """The parameter's type."""
        return self._type

    @property
    def value(self) -> Any:
        """The parameter's value."""
        return self._value

    def __repr__(self) -> str:
        return f'Parameter({self._name!r}, {self._type}, {self._value!r})'


class ParameterAlreadyDeclaredException(Exception):
    """Raised when declaring a parameter that was declared before."""

    def __init__(self, parameters: Sequence[str]) -> None:
        super().__init__(f'Parameter(s) already declared: {list(parameters)}')


class ParameterNotDeclaredException(Exception):
    """Raised when using a parameter that was not declared."""

    def __init__(self, parameters: Sequence[str]) -> None:
        super().__init__(f'Invalid access to undeclared parameter(s): {list(parameters)}')


class ParameterImmutableException(Exception):
    """Raised when changing a read-only parameter."""

    def __init__(self, name: str) -> None:
        super().__init__(f'Attempted to modify read-only parameter: {name}')


class ParameterUninitializedException(Exception):
    """Raised when reading a statically typed parameter that has no value."""

    def __init__(self, name: str) -> None:
        super().__init__(f"The parameter '{name}' is not initialized")


class InvalidParameterTypeException(Exception):
    """Raised when a parameter value does not have its declared type."""

    def __init__(self, parameter: Parameter, expected_type: str) -> None:
        super().__init__(
            f"Trying to set parameter '{parameter.name}' to '{parameter.value}' of type "
            f"'{parameter.type_.name}', expecting type '{expected_type}'")


class InvalidParameterValueException(Exception):
    """Raised when a parameter value is rejected."""

    def __init__(self, name: str, value: Any, reason: str) -> None:
        super().__init__(
            f"Invalid parameter value ({value}) for parameter '{name}'. Reason: {reason}")


def _in_range(value: float, low: float, high: float, step: float, tol: float) -> bool:
    if abs(value - low) <= tol or abs(value - high) <= tol:
        return True
    if value < low or value > high:
        return False
    if step == 0:
        return True
    ratio = (value - low) / step
    return abs(ratio - round(ratio)) <= tol


def check_descriptor(param: Parameter, descriptor: Any, *, check_read_only: bool,
                     declared: bool) -> Any:
    """The SetParametersResult of applying ``descriptor`` to ``param`` (rclpy's rules)."""
    if check_read_only and descriptor.read_only:
        return SetParametersResult(
            successful=False, reason=f'Trying to set a read-only parameter: {param.name}.')
    if descriptor.dynamic_typing:
        descriptor.type = param.type_.value
    elif declared and param.type_ == Parameter.Type.NOT_SET:
        return SetParametersResult(successful=False,
                                   reason='Static parameter cannot be undeclared')
    elif param.type_ != Parameter.Type.NOT_SET and param.type_.value != descriptor.type:
        return SetParametersResult(
            successful=False,
            reason=(f"Wrong parameter type, expected '{Parameter.Type(descriptor.type)}'"
                    f" got '{param.type_}'"))
    if param.type_ == Parameter.Type.INTEGER and descriptor.integer_range:
        r = descriptor.integer_range[0]
        if not _in_range(param.value, r.from_value, r.to_value, r.step, 0):
            return SetParametersResult(
                successful=False,
                reason=f'Parameter {param.name} out of range. Min: {r.from_value}, Max: '
                       f'{r.to_value}, step: {r.step}')
    if param.type_ == Parameter.Type.DOUBLE and descriptor.floating_point_range:
        r = descriptor.floating_point_range[0]
        ok = math.isfinite(param.value) and _in_range(
            param.value, r.from_value, r.to_value, r.step, 1e-9)
        if not ok:
            return SetParametersResult(
                successful=False,
                reason=f'Parameter {param.name} out of range. Min: {r.from_value}, Max: '
                       f'{r.to_value}, step: {r.step}')
    return SetParametersResult(successful=True)
