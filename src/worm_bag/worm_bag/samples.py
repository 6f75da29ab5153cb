"""
Seeded random messages of any type in the type store, for round trips, soaks and demos.

``PUBLISHED_TYPES`` lists every type the project publishes (DESIGN.md's topics); the recorder
tests record each of them.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from rosbags.typesys.store import Typestore

from worm_dds.typestore import typestore, WORM_MSGS


__all__ = ['PUBLISHED_TYPES', 'random_message', 'random_cdr']

PUBLISHED_TYPES = (
    'sensor_msgs/msg/JointState', 'sensor_msgs/msg/Range', 'nav_msgs/msg/Odometry',
    'diagnostic_msgs/msg/DiagnosticArray', 'tf2_msgs/msg/TFMessage', 'rosgraph_msgs/msg/Clock',
    *(f'worm_msgs/msg/{name}' for name in WORM_MSGS),
)

_INTS = {'bool': (0, 2), 'byte': (0, 128), 'char': (0, 128), 'int8': (-128, 128),
         'uint8': (0, 256), 'int16': (-2**15, 2**15), 'uint16': (0, 2**16),
         'int32': (-2**31, 2**31), 'uint32': (0, 2**32), 'int64': (-2**63, 2**63),
         'uint64': (0, 2**64)}
_DTYPES = {'bool': np.bool_, 'byte': np.uint8, 'char': np.uint8, 'int8': np.int8,
           'uint8': np.uint8, 'int16': np.int16, 'uint16': np.uint16, 'int32': np.int32,
           'uint32': np.uint32, 'int64': np.int64, 'uint64': np.uint64, 'float32': np.float32,
           'float64': np.float64}


def _scalar(kind: str, rng: np.random.Generator) -> Any:
    if kind in ('string', 'wstring'):
        return ''.join(rng.choice(list('abcdefgh_/ ')) for _ in range(int(rng.integers(0, 9))))
    if kind == 'bool':
        return bool(rng.integers(0, 2))
    if kind in _INTS:
        lo, hi = _INTS[kind]
        return int(rng.integers(lo, hi, dtype=np.uint64 if kind == 'uint64' else np.int64))
    value = float(rng.normal(0, 10))
    return float(np.float32(value)) if kind == 'float32' else value


def _array(kind: str, n: int, rng: np.random.Generator) -> Any:
    if kind in ('string', 'wstring'):
        return [_scalar(kind, rng) for _ in range(n)]
    if kind in _INTS and kind != 'bool':
        lo, hi = _INTS[kind]
        return rng.integers(lo, hi, size=n, dtype=_DTYPES[kind])
    if kind == 'bool':
        return rng.integers(0, 2, size=n).astype(np.bool_)
    return rng.normal(0, 10, size=n).astype(_DTYPES[kind])


def _field(store: Typestore, desc: tuple[Any, Any], rng: np.random.Generator) -> Any:
    node, arg = desc
    if node == 1:  # BASE
        return _scalar(arg[0], rng)
    if node == 2:  # NAME
        return random_message(arg, rng, store)
    sub, size = arg  # ARRAY (fixed size) or SEQUENCE (size 0 = unbounded)
    n = size if node == 3 else int(rng.integers(0, 4 if size == 0 else size + 1))
    if sub[0] == 1:
        return _array(sub[1][0], n, rng)
    return [_field(store, sub, rng) for _ in range(n)]


def random_message(msgtype: str, rng: np.random.Generator,
                   store: Typestore | None = None) -> Any:
    """An instance of ``msgtype`` with every field drawn from ``rng``."""
    store = store or typestore()
    cls = store.types[msgtype]
    _, fields = store.fielddefs[msgtype]
    return cls(**{name: _field(store, desc, rng) for name, desc in fields})


def random_cdr(msgtype: str, rng: np.random.Generator) -> bytes:
    """A CDR-serialized random ``msgtype``."""
    store = typestore()
    return bytes(store.serialize_cdr(random_message(msgtype, rng, store), msgtype))
