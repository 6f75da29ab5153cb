"""A node's parameter services (``~/get_parameters``, ``~/set_parameters``, ...), as rclpy's."""

from __future__ import annotations

from typing import Any

from worm_dds.parameter import Parameter
from worm_dds.service import Service
from worm_dds.typesupport import message_class


__all__ = ['ParameterService', 'parameter_from_msg', 'value_to_msg']

_FIELDS = {1: 'bool_value', 2: 'integer_value', 3: 'double_value', 4: 'string_value',
           5: 'byte_array_value', 6: 'bool_array_value', 7: 'integer_array_value',
           8: 'double_array_value', 9: 'string_array_value'}


def value_to_msg(param: Parameter) -> Any:
    """rcl_interfaces/ParameterValue of a parameter."""
    msg = message_class('rcl_interfaces/msg/ParameterValue')(type=param.type_.value)
    if param.type_.value in _FIELDS:
        value = param.value
        setattr(msg, _FIELDS[param.type_.value], list(value) if isinstance(value, list) else value)
    return msg


def parameter_from_msg(msg: Any) -> Parameter:
    """A Parameter from rcl_interfaces/Parameter."""
    kind = Parameter.Type(msg.value.type)
    value = getattr(msg.value, _FIELDS[kind.value]) if kind.value in _FIELDS else None
    if isinstance(value, (bytes, bytearray)):
        value = [bytes([b]) for b in value]
    elif isinstance(value, tuple):
        value = list(value)
    return Parameter(msg.name, kind, value)


class ParameterService:
    """The six parameter services of ``node``, answered from its executor."""

    def __init__(self, node: Any) -> None:
        self._node = node
        base = node.get_fully_qualified_name()
        handlers = {
            'describe_parameters': ('DescribeParameters', self._describe),
            'get_parameters': ('GetParameters', self._get),
            'get_parameter_types': ('GetParameterTypes', self._types),
            'list_parameters': ('ListParameters', self._list),
            'set_parameters': ('SetParameters', self._set),
            'set_parameters_atomically': ('SetParametersAtomically', self._set_atomically),
        }
        self.services = [Service(node.context, f'rcl_interfaces/srv/{srv}', f'{base}/{name}', fn)
                         for name, (srv, fn) in handlers.items()]

    def _describe(self, request: Any, response: Any) -> Any:
        response.descriptors = [self._node.describe_parameter(n) for n in request.names
                                if self._node.has_parameter(n)]
        return response

    def _get(self, request: Any, response: Any) -> Any:
        response.values = [value_to_msg(self._node.get_parameter_or(n)) for n in request.names]
        return response

    def _types(self, request: Any, response: Any) -> Any:
        response.types = bytes(self._node.get_parameter_or(n).type_.value for n in request.names)
        return response

    def _list(self, request: Any, response: Any) -> Any:
        names = sorted(self._node._parameters)
        depth = int(request.depth)

        def shallow(name: str, prefix: str = '') -> bool:
            rest = name[len(prefix) + 1:] if prefix else name
            return depth == 0 or rest.count('.') < depth
        if request.prefixes:
            names = [n for n in names for p in request.prefixes
                     if (n == p or n.startswith(p + '.')) and shallow(n, p)]
        else:
            names = [n for n in names if shallow(n)]
        result = message_class('rcl_interfaces/msg/ListParametersResult')(
            names=names, prefixes=sorted({n.rsplit('.', 1)[0] for n in names if '.' in n}))
        response.result = result
        return response

    def _set(self, request: Any, response: Any) -> Any:
        results = []
        for msg in request.parameters:
            results.append(self._apply([parameter_from_msg(msg)]))
        response.results = results
        return response

    def _set_atomically(self, request: Any, response: Any) -> Any:
        response.result = self._apply([parameter_from_msg(m) for m in request.parameters])
        return response

    def _apply(self, params: list[Parameter]) -> Any:
        result_cls = message_class('rcl_interfaces/msg/SetParametersResult')
        try:
            result = self._node.set_parameters_atomically(params)
        except Exception as err:  # undeclared or read-only: an answer, not a crash
            return result_cls(successful=False, reason=str(err))
        return result_cls(successful=bool(result.successful), reason=str(result.reason))
