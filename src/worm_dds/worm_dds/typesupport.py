"""
Message classes for the DDS backend, generated from the type store's definitions.

Each ROS message becomes a ``cyclonedds`` ``IdlStruct`` dataclass with the DDS type name rmw uses
(``pkg::msg::dds_::Name_``), final extensibility (XCDR1 on the wire, as rmw_cyclonedds writes),
keyword fields with ROS defaults and the message's constants as class attributes.
"""

from __future__ import annotations

from collections.abc import Callable
import dataclasses
from functools import cache, lru_cache
from typing import Any

from cyclonedds.idl import make_idl_struct
from cyclonedds.idl import types as idl_types
from cyclonedds.idl.annotations import final
from rosbags.interfaces import Nodetype
from rosbags.typesys import get_typestore, Stores
from rosbags.typesys.store import Typestore

from worm_common.type_names import normalize_type_name
from worm_dds.errors import InterfaceError
from worm_dds.typestore import dds_type_name, typestore


__all__ = ['message_class', 'ros_type_name', 'service_class', 'type_hash']

#: cyclonedds' IDL types, subscripted at run time (``__class_getitem__``): untyped for mypy.
t: Any = idl_types
# rosidl maps char to uint8 and byte to octet.
_BASE: dict[str, Any] = {
    'bool': bool, 'byte': t.uint8, 'char': t.uint8, 'int8': t.int8, 'uint8': t.uint8,
    'int16': t.int16, 'uint16': t.uint16, 'int32': t.int32, 'uint32': t.uint32,
    'int64': t.int64, 'uint64': t.uint64, 'float32': t.float32, 'float64': t.float64,
    'octet': t.uint8,
}
_ZERO: dict[str, Any] = {'bool': False, 'float32': 0.0, 'float64': 0.0, 'string': ''}
#: Non-zero field defaults of the .msg files we use (rosbags keeps no defaults).
_DEFAULTS: dict[tuple[str, str], Any] = {('geometry_msgs/msg/Quaternion', 'w'): 1.0}


def _base_type(name: str, bound: int) -> Any:
    if name == 'string':
        return t.bounded_str[bound] if bound else str
    if name == 'wstring':
        raise InterfaceError('wstring fields are not supported by the DDS backend')
    return _BASE[name]


def _element(desc: tuple[Any, Any]) -> tuple[Any, Callable[[], Any]]:
    """IDL type and default factory of a non-sequence element description."""
    kind, detail = desc
    if kind == Nodetype.BASE:
        name, bound = detail
        zero = _ZERO.get(name, 0)
        return _base_type(name, bound), lambda: zero
    if kind == Nodetype.NAME:
        cls = message_class(detail)
        return cls, cls
    raise InterfaceError(f'unsupported nested field description {desc!r}')


def _octets(sub: tuple[Any, Any]) -> bool:
    """True for byte-like elements, which cyclonedds reads back as ``bytes``."""
    return sub[0] == Nodetype.BASE and sub[1][0] in ('uint8', 'byte', 'char', 'octet')


def _field(desc: tuple[Any, Any]) -> tuple[Any, Callable[[], Any]]:
    kind, detail = desc
    if kind == Nodetype.ARRAY:
        (sub, length) = detail
        idl, factory = _element(sub)
        if _octets(sub):
            return t.array[idl, length], lambda: bytes(length)
        return t.array[idl, length], lambda: [factory() for _ in range(length)]
    if kind == Nodetype.SEQUENCE:
        (sub, bound) = detail
        idl, _ = _element(sub)
        seq = t.sequence[idl, bound] if bound else t.sequence[idl]
        return seq, (bytes if _octets(sub) else list)
    return _element(desc)


@cache
def message_class(name: str) -> type[Any]:
    """The IdlStruct class of ROS message ``name`` (``pkg/msg/Name`` or ``pkg/Name``).

    An action ``pkg/action/Name`` gives its class (``Goal``, ``Result``, ``Feedback``, ``Impl``).
    """
    ros_name = normalize_type_name(name)
    if ros_name.split('/')[1] == 'action' and ros_name not in typestore().fielddefs:
        from worm_dds.action_interfaces import action_class
        return action_class(ros_name)
    return _build(ros_name, ())


@cache
def service_class(name: str) -> type[Any]:
    """The service type ``pkg/srv/Name``: its ``Request`` and ``Response`` classes, as rosidl's."""
    ros_name = normalize_type_name(name)
    if ros_name.split('/')[1] != 'srv':
        raise InterfaceError(f'{name!r} is not a service type (pkg/srv/Name)')
    parts = {'Request': message_class(f'{ros_name}_Request'),
             'Response': message_class(f'{ros_name}_Response'), '__ros_type__': ros_name}
    return type(ros_name.rsplit('/', 1)[1], (), parts)


#: rmw_cyclonedds' request header, written before a service request's or reply's fields.
SERVICE_HEADER = (('client_guid', 'uint64'), ('sequence_number', 'int64'))


@cache
def service_wire_class(name: str) -> type[Any]:
    """``pkg/srv/Name_Request`` or ``_Response`` with rmw_cyclonedds' header fields first."""
    return _build(normalize_type_name(name), SERVICE_HEADER)


def _build(ros_name: str, leading: tuple[tuple[str, Any], ...]) -> type[Any]:
    store = typestore()
    try:
        consts, fields = store.fielddefs[ros_name]
    except KeyError:
        raise InterfaceError(f'unknown message type {ros_name!r}') from None
    idl: dict[str, Any] = {}
    defaults: dict[str, Any] = {}
    for fname, kind in leading:
        idl[fname], defaults[fname] = _BASE[kind], 0
    for fname, desc in fields:
        idl[fname], factory = _field(desc)
        default = _DEFAULTS.get((ros_name, fname))
        if default is not None:
            defaults[fname] = default
        elif desc[0] == Nodetype.BASE:
            defaults[fname] = factory()
        else:
            defaults[fname] = dataclasses.field(default_factory=factory)
    base = ros_name.rsplit('/', 1)[1]
    cls: type[Any] = final(make_idl_struct(base, dds_type_name(ros_name), idl, dataclassify=False))
    for fname, default in defaults.items():
        setattr(cls, fname, default)
    cls = dataclasses.dataclass(cls)
    for cname, _ctype, value in consts:
        setattr(cls, cname, value)
    cls.__ros_type__ = ros_name
    cls.__wire_leading__ = leading
    cls.__module__ = 'worm_common.messages.' + ros_name.split('/')[0]
    return cls


def ros_type_name(cls_or_msg: Any) -> str:
    """``pkg/msg/Name`` of a generated class or instance."""
    try:
        return str(cls_or_msg.__ros_type__)
    except AttributeError:
        raise InterfaceError(f'{cls_or_msg!r} is not a message class of this backend') from None


def _char_as_uint8(desc: Any) -> Any:
    kind, detail = desc
    if kind == Nodetype.BASE and detail[0] == 'char':
        return (kind, ('uint8', detail[1]))
    if kind in (Nodetype.ARRAY, Nodetype.SEQUENCE):
        return (kind, (_char_as_uint8(detail[0]), detail[1]))
    return desc


@lru_cache(maxsize=1)
def _hash_store() -> Typestore:
    """The store hashes are computed in: ``char`` fields typed uint8, as rosidl hashes them.

    It starts empty and takes each hashed type's closure on demand: registering all of Jazzy's
    ~200 types generated as many classes, a third of a node's start-up.
    """
    return get_typestore(Stores.EMPTY)


def _closure(name: str, fielddefs: dict[str, Any]) -> list[str]:
    """``name`` and every message type its fields use, nested types included."""
    seen, todo = [], [name]
    while todo:
        current = todo.pop()
        if current in seen or current not in fielddefs:
            continue
        seen.append(current)
        for _field_name, desc in fielddefs[current][1]:
            kind, detail = desc
            while kind in (Nodetype.ARRAY, Nodetype.SEQUENCE):
                kind, detail = detail[0]
            if kind == Nodetype.NAME:
                todo.append(detail)
    return seen


def _hash_store_with(name: str) -> Typestore:
    store, source = _hash_store(), typestore().fielddefs
    missing = [n for n in _closure(name, source) if n not in store.fielddefs]
    if missing:
        store.register({n: (source[n][0], [(f, _char_as_uint8(d)) for f, d in source[n][1]])
                        for n in missing})
    return store


@cache
def type_hash(name: str) -> str:
    """RIHS01 type hash of ``name`` as rosidl computes it (rosbags hashes char differently)."""
    ros_name = normalize_type_name(name)
    return str(_hash_store_with(ros_name).hash_rihs01(ros_name))
