"""
Messages to and from plain dicts, for the CLI (echo, pub) on both backends.

Works on rosidl classes (``get_fields_and_field_types``) and on the DDS backend's dataclasses.
"""

from __future__ import annotations

import array
import dataclasses
import re
import typing
from typing import Any, Mapping

from worm_dds.errors import InterfaceError


__all__ = ['from_dict', 'to_dict']

_NESTED = re.compile(r'^(?:sequence<)?([a-z0-9_]+/[A-Za-z0-9_]+)(?:,\s*\d+)?>?(?:\[\d*\])?$')


def _field_names(msg: Any) -> list[str]:
    if hasattr(msg, 'get_fields_and_field_types'):
        return list(msg.get_fields_and_field_types())
    if dataclasses.is_dataclass(msg):
        return [f.name for f in dataclasses.fields(msg)]
    raise InterfaceError(f'{type(msg).__name__} is not a message')


def _is_message(value: Any) -> bool:
    return hasattr(value, 'get_fields_and_field_types') or (
        dataclasses.is_dataclass(value) and not isinstance(value, type))


def to_dict(msg: Any) -> dict[str, Any]:
    """A message as nested dicts and lists of plain Python values."""
    return {name: _plain(getattr(msg, name)) for name in _field_names(msg)}


def _plain(value: Any) -> Any:
    if _is_message(value):
        return to_dict(value)
    if isinstance(value, (bytes, bytearray)):
        return list(value)
    if isinstance(value, (list, tuple, array.array)):
        return [_plain(v) for v in value]
    if hasattr(value, 'tolist'):  # numpy arrays of rosidl fixed-size fields
        return value.tolist()
    return value


def _element_class(msg: Any, name: str) -> Any:
    """The message class of the elements of sequence field ``name``, if they are messages."""
    if hasattr(msg, 'get_fields_and_field_types'):
        spec = msg.get_fields_and_field_types()[name]
        m = _NESTED.match(spec)
        if not m:
            return None
        from worm_common import messages
        return messages.get(m.group(1))
    hint = type(msg).__annotations__.get(name)
    # cyclonedds annotates sequences as Annotated[Sequence[T], sequence[T]]
    for part in (hint, *typing.get_args(hint)):
        sub = getattr(part, 'subtype', None)
        if isinstance(sub, type) and dataclasses.is_dataclass(sub):
            return sub
    return None


def from_dict(cls: Any, data: Mapping[str, Any] | None) -> Any:
    """A ``cls`` message with the fields given in ``data``; others keep their defaults."""
    msg = cls()
    if data is None:
        return msg
    if not isinstance(data, Mapping):
        raise InterfaceError(f'expected a mapping of fields for {cls.__name__}, got {data!r}')
    names = _field_names(msg)
    for key, value in data.items():
        if key not in names:
            raise InterfaceError(
                f'{cls.__name__} has no field {key!r}; fields: {", ".join(names)}')
        current = getattr(msg, key)
        if _is_message(current):
            setattr(msg, key, from_dict(type(current), value))
            continue
        if isinstance(value, list):
            element = _element_class(msg, key)
            if element is not None:
                value = [from_dict(element, v) for v in value]
        try:
            setattr(msg, key, value)
        except (TypeError, ValueError, AssertionError) as err:
            raise InterfaceError(f'{cls.__name__}.{key}: bad value {value!r}: {err}') from err
    return msg
