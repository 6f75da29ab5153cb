"""Message classes of the DDS backend: defaults, constants, bytes identical to rosbags' CDR.

And the compiled codec the backend publishes and takes with, against cyclonedds' machinery.
"""

from __future__ import annotations

import numpy as np
import pytest
from rosbags.typesys.base import Nodetype

from worm_dds.cdr import codec
from worm_dds.errors import InterfaceError
from worm_dds.typestore import typestore, WORM_MSGS
from worm_dds.typesupport import message_class, type_hash


PUBLISHED = [
    'sensor_msgs/msg/JointState', 'sensor_msgs/msg/Range', 'nav_msgs/msg/Odometry',
    'diagnostic_msgs/msg/DiagnosticArray', 'tf2_msgs/msg/TFMessage', 'rosgraph_msgs/msg/Clock',
    'rcl_interfaces/msg/ParameterEvent', 'rmw_dds_common/msg/ParticipantEntitiesInfo',
    *[f'worm_msgs/msg/{n}' for n in WORM_MSGS],
]


def _sample(store, name: str, seed: int):
    """A message filled with varied values, as (ours, rosbags') pair."""
    rng = np.random.default_rng(seed)
    consts, fields = store.fielddefs[name]
    ours = message_class(name)()
    theirs = {}
    for fname, desc in fields:
        a, b = _value(store, desc, rng)
        setattr(ours, fname, a)
        theirs[fname] = b
    return ours, store.types[name](**theirs)


def _scalar(kind: str, rng):
    if kind in ('float32', 'float64'):
        v = float(np.float32(rng.normal())) if kind == 'float32' else float(rng.normal())
        return v, v
    if kind == 'bool':
        v = bool(rng.integers(2))
        return v, v
    if kind == 'string':
        v = ''.join(rng.choice(list('abcxyz_/é'), size=int(rng.integers(0, 6))))
        return v, v
    # rosbags packs byte as a signed char: keep byte values below 128.
    bits = {'int8': 7, 'int16': 15, 'int32': 31, 'int64': 40, 'uint8': 8, 'byte': 7,
            'char': 8, 'uint16': 16, 'uint32': 32, 'uint64': 40}[kind]
    signed = kind.startswith('int')
    v = int(rng.integers(-(2 ** bits) if signed else 0, 2 ** bits))
    return v, v


def _value(store, desc, rng):
    kind, detail = desc
    if kind == Nodetype.BASE:
        return _scalar(detail[0], rng)
    if kind == Nodetype.NAME:
        return _sample(store, detail, int(rng.integers(1 << 30)))
    sub, length = detail
    n = length if kind == Nodetype.ARRAY else (int(rng.integers(0, 4)) if not length
                                              else min(length, 1))
    pairs = [_value(store, sub, rng) for _ in range(n)]
    ours = [p[0] for p in pairs]
    theirs = [p[1] for p in pairs]
    if sub[0] == Nodetype.BASE and sub[1][0] != 'string':
        dtype = {'float32': np.float32, 'float64': np.float64, 'bool': np.bool_}.get(
            sub[1][0], {'int8': np.int8, 'int16': np.int16, 'int32': np.int32,
                        'int64': np.int64, 'uint16': np.uint16, 'uint32': np.uint32,
                        'uint64': np.uint64}.get(sub[1][0], np.uint8))
        theirs = np.array(theirs, dtype=dtype)
    return ours, theirs


@pytest.mark.parametrize('name', PUBLISHED)
@pytest.mark.parametrize('seed', [1, 2, 3])
def test_serialized_bytes_equal_rosbags_cdr(name: str, seed: int) -> None:
    store = typestore()
    ours, theirs = _sample(store, name, seed)
    assert ours.serialize() == bytes(store.serialize_cdr(theirs, name))


@pytest.mark.parametrize('name', PUBLISHED)
def test_default_message_round_trips(name: str) -> None:
    cls = message_class(name)
    msg = cls()
    assert cls.deserialize(msg.serialize()) == msg


def test_dds_type_names_follow_rmw() -> None:
    assert message_class('sensor_msgs/msg/JointState').__idl_typename__ == \
        'sensor_msgs::msg::dds_::JointState_'
    assert message_class('worm_msgs/GaitCommand').__idl_typename__ == \
        'worm_msgs::msg::dds_::GaitCommand_'


def test_constants_and_ros_defaults_are_kept() -> None:
    assert message_class('worm_msgs/msg/GaitCommand').TAIL_FORWARD == -1
    assert message_class('sensor_msgs/msg/Range').ULTRASOUND == 0
    assert message_class('geometry_msgs/msg/Quaternion')().w == 1.0
    assert message_class('geometry_msgs/msg/PoseWithCovariance')().covariance == [0.0] * 36


def test_keyword_fields_and_independent_mutable_defaults() -> None:
    js = message_class('sensor_msgs/msg/JointState')
    a, b = js(name=['j']), js()
    a.position.append(1.0)
    assert b.position == [] and a.name == ['j']


def test_unknown_type_is_refused_by_name() -> None:
    with pytest.raises(InterfaceError, match="unknown message type 'nope_msgs/msg/Thing'"):
        message_class('nope_msgs/msg/Thing')


def test_published_jazzy_type_hash_is_reproduced() -> None:
    assert type_hash('rmw_dds_common/msg/ParticipantEntitiesInfo') == (
        'RIHS01_91a0593bacdcc50ea9bdcf849a938b128412cc1ea821245c663bcd26f83c295e')


def test_from_dict_builds_nested_message_sequences() -> None:
    from worm_dds.msgdict import from_dict, to_dict
    cls = message_class('worm_msgs/msg/ControllerState')
    msg = from_dict(cls, {'law': 'pd', 'components': [{'name': 'p', 'values': [0.5]}]})
    assert type(msg.components[0]).__name__ == 'ControlComponent'
    assert cls.deserialize(msg.serialize()) == msg
    assert to_dict(msg)['components'] == [{'name': 'p', 'values': [0.5]}]


# The compiled codec (worm_dds.cdr) against cyclonedds' own IDL machinery ----------
def _all_types() -> list[str]:
    store = typestore()
    return sorted(n for n, (_, fields) in store.fielddefs.items()
                  if 'wstring' not in repr(fields))


def _padded(data: bytes) -> bytes:
    return data.ljust((len(data) + 3) & ~3, b'\0')


@pytest.mark.parametrize('name', _all_types())
def test_codec_writes_and_reads_what_cyclonedds_does(name: str) -> None:
    store = typestore()
    cls = message_class(name)
    for seed in (1, 2, 3):
        msg, _ = _sample(store, name, seed)
        wire = _padded(msg.serialize())
        assert codec(cls).serialize(msg) == wire
        theirs = cls.deserialize(wire)  # octet arrays read back as bytes, sequences as lists
        assert codec(cls).deserialize(wire) == theirs
        assert codec(cls).serialize(theirs) == wire


def test_codec_reads_empty_sequences_before_aligned_fields() -> None:
    cls = message_class('sensor_msgs/msg/JointState')
    msg = cls(name=[], position=[], velocity=[1.5], effort=[])
    wire = codec(cls).serialize(msg)
    assert wire == _padded(msg.serialize())
    assert codec(cls).deserialize(wire) == msg


def test_codec_hands_big_endian_data_to_cyclonedds() -> None:
    from cyclonedds.idl import Endianness  # the serializer's own argument type
    cls = message_class('nav_msgs/msg/Odometry')
    msg, _ = _sample(typestore(), 'nav_msgs/msg/Odometry', 4)
    wire = msg.serialize(endianness=Endianness.Big)
    assert wire[:2] == b'\x00\x00'
    assert codec(cls).deserialize(wire) == msg


def test_codec_refuses_truncated_data_naming_the_type() -> None:
    cls = message_class('sensor_msgs/msg/JointState')
    wire = codec(cls).serialize(cls(name=['a', 'b'], position=[1.0, 2.0]))
    with pytest.raises(ValueError, match=r'malformed sensor_msgs/msg/JointState data \(20 b'):
        codec(cls).deserialize(wire[:20])


def test_codec_refuses_bad_field_values_naming_them() -> None:
    cls = message_class('sensor_msgs/msg/JointState')
    with pytest.raises(TypeError, match='cannot serialize sensor_msgs/msg/JointState'):
        codec(cls).serialize(cls(position=['nope']))
    imu = message_class('sensor_msgs/msg/Imu')
    with pytest.raises(TypeError, match='orientation_covariance must have 9 elements, got 2'):
        codec(imu).serialize(imu(orientation_covariance=[0.0, 1.0]))


def test_codec_of_service_wire_class_writes_rmw_request_header() -> None:
    from worm_dds.typesupport import service_wire_class
    cls = service_wire_class('rcl_interfaces/srv/GetParameters_Request')
    msg = cls(client_guid=2**63 + 5, sequence_number=-7, names=['a', 'bc'])
    wire = codec(cls).serialize(msg)
    assert wire == _padded(msg.serialize())
    assert codec(cls).deserialize(wire) == msg
