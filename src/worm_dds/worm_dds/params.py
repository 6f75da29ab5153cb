"""The parameter half of ``Node``: declaration, overrides, descriptors and set callbacks."""

from __future__ import annotations

from collections.abc import Callable
import copy
from typing import Any

from worm_dds.parameter import (
    check_descriptor,
    InvalidParameterTypeException,
    InvalidParameterValueException,
    Parameter,
    ParameterAlreadyDeclaredException,
    ParameterDescriptor,
    ParameterNotDeclaredException,
    ParameterUninitializedException,
    SetParametersResult,
)
from worm_dds.typesupport import message_class


__all__ = ['ParameterStore']

SetCallback = Callable[[list[Parameter]], Any]


def _coerce_override(value: Any, descriptor: Any) -> Any:
    """Rcl types YAML ``[]`` as an empty list of no type; give it the declared array type."""
    if isinstance(value, tuple):
        return list(value)
    return value


def _to_msg(param: Parameter) -> Any:
    value_cls = message_class('rcl_interfaces/msg/ParameterValue')
    fields = {1: 'bool_value', 2: 'integer_value', 3: 'double_value', 4: 'string_value',
              5: 'byte_array_value', 6: 'bool_array_value', 7: 'integer_array_value',
              8: 'double_array_value', 9: 'string_array_value'}
    value = value_cls(type=param.type_.value)
    if param.type_.value in fields:
        raw = param.value
        setattr(value, fields[param.type_.value], list(raw) if isinstance(raw, list) else raw)
    return message_class('rcl_interfaces/msg/Parameter')(name=param.name, value=value)


class ParameterStore:
    """rclpy's parameter API; mixed into Node."""

    def __init__(self, overrides: dict[str, Any], allow_undeclared: bool) -> None:
        self._parameter_overrides = dict(overrides)
        self._allow_undeclared_parameters = allow_undeclared
        self._parameters: dict[str, Parameter] = {}
        self._descriptors: dict[str, Any] = {}
        self._on_set_callbacks: list[SetCallback] = []

    def declare_parameter(self, name: str, value: Any = None, descriptor: Any = None,
                          ignore_override: bool = False) -> Parameter:
        """Declare ``name`` with default ``value``; an override from the command line wins."""
        return self.declare_parameters('', [(name, value, descriptor or ParameterDescriptor())],
                                       ignore_override)[0]

    def declare_parameters(self, namespace: str, parameters: list[tuple[Any, ...]],
                           ignore_override: bool = False) -> list[Parameter]:
        """Declare several parameters ``namespace.name``."""
        declared = []
        for entry in parameters:
            name = f'{namespace}.{entry[0]}' if namespace else entry[0]
            value = entry[1] if len(entry) > 1 else None
            descriptor = copy.deepcopy(entry[2]) if len(entry) > 2 else ParameterDescriptor()
            if name in self._parameters:
                raise ParameterAlreadyDeclaredException([name])
            if isinstance(value, Parameter.Type):
                descriptor.type = value.value
                value = None
            elif not descriptor.dynamic_typing:
                descriptor.type = Parameter.Type.from_parameter_value(value).value
                if descriptor.type == 0:
                    raise ValueError('Cannot declare a statically typed parameter with default '
                                     'value of type PARAMETER_NOT_SET')
            if not ignore_override and name in self._parameter_overrides:
                value = _coerce_override(self._parameter_overrides[name], descriptor)
                if value == [] and descriptor.type in (5, 6, 7, 8, 9):
                    param = Parameter(name, Parameter.Type(descriptor.type), [])
                else:
                    param = Parameter(name, value=value)
            else:
                param = Parameter(name, value=value)
            descriptor.name = name
            result = check_descriptor(param, descriptor, check_read_only=False, declared=False)
            if result.successful:
                result = self._run_callbacks([param])
            if not result.successful:
                if result.reason.startswith('Wrong parameter type'):
                    raise InvalidParameterTypeException(
                        param, Parameter.Type(descriptor.type).name)
                raise InvalidParameterValueException(name, param.value, result.reason)
            self._parameters[name] = param
            self._descriptors[name] = descriptor
            self._publish_parameter_event([_to_msg(param)], [])
            declared.append(param)
        return declared

    def undeclare_parameter(self, name: str) -> None:
        """Forget a declared parameter."""
        if name not in self._parameters:
            raise ParameterNotDeclaredException([name])
        del self._parameters[name]
        del self._descriptors[name]

    def has_parameter(self, name: str) -> bool:
        """True if ``name`` is declared."""
        return name in self._parameters

    def get_parameter(self, name: str) -> Parameter:
        """The declared parameter ``name``."""
        if name in self._parameters:
            param = self._parameters[name]
            if param.type_ == Parameter.Type.NOT_SET and not self._descriptors[
                    name].dynamic_typing:
                raise ParameterUninitializedException(name)
            return param
        if self._allow_undeclared_parameters:
            return Parameter(name)
        raise ParameterNotDeclaredException([name])

    def get_parameters(self, names: list[str]) -> list[Parameter]:
        """Several declared parameters."""
        return [self.get_parameter(n) for n in names]

    def get_parameter_or(self, name: str, alternative_value: Parameter | None = None) -> Parameter:
        """The parameter, or ``alternative_value`` (default an unset Parameter) if undeclared."""
        if alternative_value is None:
            alternative_value = Parameter(name)
        return self._parameters.get(name, alternative_value)

    def get_parameters_by_prefix(self, prefix: str) -> dict[str, Parameter]:
        """Parameters under ``prefix.``, keyed by the rest of their name."""
        start = prefix + '.' if prefix else ''
        return {k[len(start):]: v for k, v in self._parameters.items() if k.startswith(start)}

    def describe_parameter(self, name: str) -> Any:
        """The parameter's descriptor."""
        if name not in self._descriptors:
            raise ParameterNotDeclaredException([name])
        return self._descriptors[name]

    def add_on_set_parameters_callback(self, callback: SetCallback) -> None:
        """Validate every later change with ``callback(params) -> SetParametersResult``."""
        self._on_set_callbacks.insert(0, callback)

    def remove_on_set_parameters_callback(self, callback: SetCallback) -> None:
        """Stop calling ``callback``."""
        self._on_set_callbacks.remove(callback)

    def _run_callbacks(self, params: list[Parameter]) -> Any:
        for callback in self._on_set_callbacks:
            result = callback(params)
            if not result.successful:
                return result
        return SetParametersResult(successful=True)

    def set_parameters(self, parameter_list: list[Parameter]) -> list[Any]:
        """Set parameters one by one; one result each."""
        return [self.set_parameters_atomically([p]) for p in parameter_list]

    def set_parameters_atomically(self, parameter_list: list[Parameter]) -> Any:
        """Set all or none of the parameters."""
        for p in parameter_list:
            if p.name not in self._parameters and not self._allow_undeclared_parameters:
                raise ParameterNotDeclaredException([p.name])
        for p in parameter_list:
            descriptor = self._descriptors.get(p.name)
            if descriptor is None:
                descriptor = ParameterDescriptor(name=p.name, dynamic_typing=True)
            result = check_descriptor(p, descriptor, check_read_only=True,
                                      declared=p.name in self._parameters)
            if not result.successful:
                return result
        result = self._run_callbacks(list(parameter_list))
        if not result.successful:
            return result
        changed = []
        for p in parameter_list:
            self._parameters[p.name] = p
            self._descriptors.setdefault(p.name, ParameterDescriptor(name=p.name,
                                                                     dynamic_typing=True))
            changed.append(_to_msg(p))
        self._publish_parameter_event([], changed)
        return SetParametersResult(successful=True)

    def _publish_parameter_event(self, new: list[Any], changed: list[Any]) -> None:
        """Overridden by Node to publish /parameter_events."""
