"""
Compiled XCDR1 little-endian (de)serialisation of the backend's message classes.

cyclonedds' IDL machinery interprets a message field by field, which costs ~20 µs each way for a
JointState and, run cold after an idle period, dominates a topic's latency. Here one Python
function per message type is generated from the type store's field definitions (the technique
rosbags uses for its own classes) and the bytes are the same as cyclonedds' (the tests compare
every type we use with cyclonedds and rosbags). Received data in another encoding (big-endian,
XCDR2) goes to cyclonedds' own deserializer.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cache
import struct
from typing import Any

from rosbags.interfaces import Nodetype

from worm_dds.typestore import typestore


__all__ = ['Codec', 'codec']

_CODE = {'bool': '?', 'byte': 'B', 'char': 'B', 'octet': 'B', 'int8': 'b', 'uint8': 'B',
         'int16': 'h', 'uint16': 'H', 'int32': 'i', 'uint32': 'I', 'int64': 'q',
         'uint64': 'Q', 'float32': 'f', 'float64': 'd'}
_OCTETS = ('byte', 'char', 'octet', 'uint8')
_HEADER = b'\x00\x01\x00\x00'  # CDR_LE, options 0: what cyclonedds writes for final types
_ZEROS = tuple(bytes(n) for n in range(8))


@dataclass(frozen=True)
class Codec:
    """``serialize(msg) -> bytes`` (header, 4-byte padded) and ``deserialize(bytes) -> msg``."""

    serialize: Callable[[Any], bytes]
    deserialize: Callable[[bytes], Any]


@cache
def codec(cls: type) -> Codec:
    """The compiled codec of a class made by :mod:`worm_dds.typesupport`."""
    ser, des = _functions(cls)
    generated: Any = cls  # its __ros_type__ and deserialize are made at run time
    name = generated.__ros_type__

    def serialize(msg: Any) -> bytes:
        buf = bytearray(_HEADER)
        try:
            ser(msg, buf)
        except (struct.error, TypeError, AttributeError, UnicodeError, OverflowError) as err:
            raise TypeError(f'cannot serialize {name}: {err}') from err
        buf += _ZEROS[-len(buf) % 4]
        return bytes(buf)

    def deserialize(data: bytes) -> Any:
        if data[:2] != _HEADER[:2]:
            return generated.deserialize(data)
        try:
            return des(bytes(data), 4)[0]
        except (struct.error, IndexError, UnicodeError) as err:
            raise ValueError(f'malformed {name} data ({len(data)} bytes): {err}') from err
    return Codec(serialize, deserialize)


@cache
def _functions(cls: type) -> tuple[Callable[..., None], Callable[..., Any]]:
    """Generate, compile and return (ser(msg, buf), des(data, pos) -> (msg, pos)) of ``cls``."""
    generated: Any = cls  # its __ros_type__ and __wire_leading__ are set at run time
    fields: list[tuple[str, Any]] = [(name, (Nodetype.BASE, (kind, 0)))
                                     for name, kind in generated.__wire_leading__]
    fields += list(typestore().fielddefs[generated.__ros_type__][1])
    env: dict[str, Any] = {'_C': cls, '_new': object.__new__, '_Z': _ZEROS,
                           '_pack': struct.pack, '_unpack': struct.unpack_from}
    gen = _Generator(env)
    source = '\n'.join(['def ser(m, b):', *gen.serializer(fields), '',
                        'def des(d, p):', '  o = _new(_C)', *gen.deserializer(fields),
                        '  return o, p'])
    exec(compile(source, f'<cdr {generated.__ros_type__}>', 'exec'), env)
    return env['ser'], env['des']


Known = tuple[int, int]  # the payload offset is ≡ rem (mod mod), mod ∈ {1, 2, 4, 8}


class _Generator:
    """Emits the statements of one type's functions, tracking what is known of the alignment."""

    def __init__(self, env: dict[str, Any]) -> None:
        self.env = env
        self.count = 0

    def _var(self) -> str:
        self.count += 1
        return f'v{self.count}'

    def _nested(self, ros_name: str, which: int) -> str:
        from worm_dds.typesupport import message_class
        self.count += 1
        name = f'_f{self.count}'
        nested: type = message_class(ros_name)
        self.env[name] = _functions(nested)[which]
        return name

    @staticmethod
    def _align(size: int, known: Known, lines: list[str], ind: str, ser: bool) -> Known:
        """Append the statement aligning the position to ``size``; what is known after it."""
        mod, rem = known
        if size == 1:
            return known
        if mod >= size:
            pad = -rem % size
            if pad:
                lines.append(f'{ind}b += _Z[{pad}]' if ser else f'{ind}p += {pad}')
            return (mod, (rem + pad) % mod)
        lines.append(f'{ind}b += _Z[(4 - len(b)) % {size}]' if ser
                     else f'{ind}p += (4 - p) % {size}')
        return (size, 0)

    @staticmethod
    def _advance(known: Known, nbytes: int) -> Known:
        return (known[0], (known[1] + nbytes) % known[0])

    # Serializer --------------------------------------------------------------------------
    def serializer(self, fields: list[tuple[str, Any]]) -> list[str]:
        """Body of ``ser(m, b)``: append message ``m``'s fields to bytearray ``b``."""
        known: Known = (1, 0)  # a nested type starts anywhere
        lines: list[str] = []
        for fname, desc in fields:
            known = self._ser(desc, f'm.{fname}', known, lines, '  ')
        return lines or ['  pass']

    def _ser(self, desc: Any, expr: str, known: Known, lines: list[str], ind: str) -> Known:
        kind, detail = desc
        if kind == Nodetype.BASE and detail[0] == 'string':
            known = self._align(4, known, lines, ind, True)
            s = self._var()
            lines.append(f'{ind}{s} = {expr}.encode()')
            if detail[1]:
                lines.append(f'{ind}if len({s}) > {detail[1]}: raise TypeError('
                             f'"{expr} is longer than {detail[1]}")')
            lines.append(f"{ind}b += _pack('<I', len({s}) + 1); b += {s}; b += b'\\0'")
            return (1, 0)
        if kind == Nodetype.BASE:
            size = struct.calcsize(_CODE[detail[0]])
            known = self._align(size, known, lines, ind, True)
            lines.append(f"{ind}b += _pack('<{_CODE[detail[0]]}', {expr})")
            return self._advance(known, size)
        if kind == Nodetype.NAME:
            lines.append(f'{ind}{self._nested(detail, 0)}({expr}, b)')
            return (1, 0)
        return self._ser_container(kind, detail, expr, known, lines, ind)

    def _ser_container(self, kind: Nodetype, detail: Any, expr: str, known: Known,
                       lines: list[str], ind: str) -> Known:
        sub, length = detail
        v = self._var()
        lines.append(f'{ind}{v} = {expr}')
        if kind == Nodetype.ARRAY:
            lines.append(f'{ind}if len({v}) != {length}: raise TypeError('
                         f'f"{expr} must have {length} elements, got {{len({v})}}")')
        else:
            if length:
                lines.append(f'{ind}if len({v}) > {length}: raise TypeError('
                             f'f"{expr} has {{len({v})}} elements, at most {length}")')
            known = self._align(4, known, lines, ind, True)
            lines.append(f"{ind}b += _pack('<I', len({v}))")
            known = self._advance(known, 4)
        if sub[0] != Nodetype.BASE or sub[1][0] == 'string':
            e = self._var()
            lines.append(f'{ind}for {e} in {v}:')
            self._ser(sub, e, (1, 0), lines, ind + ' ')
            return (1, 0)
        code = _CODE[sub[1][0]]
        size = struct.calcsize(code)
        if sub[1][0] in _OCTETS:
            lines.append(f'{ind}b += bytes({v})')
            return self._advance(known, length) if kind == Nodetype.ARRAY else (1, 0)
        if kind == Nodetype.ARRAY:
            known = self._align(size, known, lines, ind, True)
            lines.append(f"{ind}b += _pack('<{length}{code}', *{v})")
            return self._advance(known, length * size)
        lines.append(f'{ind}if {v}:')
        self._align(size, known, lines, ind + ' ', True)
        lines.append(f"{ind} b += _pack(f'<{{len({v})}}{code}', *{v})")
        return (min(size, 4), 0)

    # Deserializer ------------------------------------------------------------------------
    def deserializer(self, fields: list[tuple[str, Any]]) -> list[str]:
        """Body of ``des(d, p)``: read the fields of ``o`` from bytes ``d`` at ``p``."""
        known: Known = (1, 0)  # a nested type starts anywhere
        lines: list[str] = []
        for fname, desc in fields:
            known = self._des(desc, f'o.{fname}', known, lines, '  ')
        return lines

    def _des(self, desc: Any, target: str, known: Known, lines: list[str], ind: str) -> Known:
        kind, detail = desc
        if kind == Nodetype.BASE and detail[0] == 'string':
            self._align(4, known, lines, ind, False)
            n = self._var()
            lines.append(f"{ind}{n}, = _unpack('<I', d, p); p += 4")
            lines.append(f"{ind}{target} = str(d[p:p + {n} - 1], 'utf-8') if {n} else ''")
            lines.append(f'{ind}p += {n}')
            return (1, 0)
        if kind == Nodetype.BASE:
            size = struct.calcsize(_CODE[detail[0]])
            known = self._align(size, known, lines, ind, False)
            lines.append(f"{ind}{target}, = _unpack('<{_CODE[detail[0]]}', d, p); p += {size}")
            return self._advance(known, size)
        if kind == Nodetype.NAME:
            lines.append(f'{ind}{target}, p = {self._nested(detail, 1)}(d, p)')
            return (1, 0)
        return self._des_container(kind, detail, target, known, lines, ind)

    def _des_container(self, kind: Nodetype, detail: Any, target: str, known: Known,
                       lines: list[str], ind: str) -> Known:
        sub, length = detail
        n = self._var()
        if kind == Nodetype.ARRAY:
            lines.append(f'{ind}{n} = {length}')
        else:
            known = self._align(4, known, lines, ind, False)
            lines.append(f"{ind}{n}, = _unpack('<I', d, p); p += 4")
            known = self._advance(known, 4)
        if sub[0] != Nodetype.BASE or sub[1][0] == 'string':
            e, items = self._var(), self._var()
            lines.append(f'{ind}{items} = []')
            lines.append(f'{ind}for _ in range({n}):')
            self._des(sub, e, (1, 0), lines, ind + ' ')
            lines.append(f'{ind} {items}.append({e})')
            lines.append(f'{ind}{target} = {items}')
            return (1, 0)
        code = _CODE[sub[1][0]]
        size = struct.calcsize(code)
        if sub[1][0] in _OCTETS:  # as cyclonedds: bytes for an array, ints for a sequence
            value = f'd[p:p + {n}]' if kind == Nodetype.ARRAY else f'list(d[p:p + {n}])'
            lines.append(f'{ind}{target} = {value}; p += {n}')
            return self._advance(known, length) if kind == Nodetype.ARRAY else (1, 0)
        if kind == Nodetype.ARRAY:
            known = self._align(size, known, lines, ind, False)
            lines.append(f"{ind}{target} = list(_unpack('<{length}{code}', d, p)); "
                         f'p += {length * size}')
            return self._advance(known, length * size)
        lines.append(f'{ind}if {n}:')
        self._align(size, known, lines, ind + ' ', False)
        lines.append(f"{ind} {target} = list(_unpack(f'<{{{n}}}{code}', d, p)); "
                     f'p += {n} * {size}')
        lines.append(f'{ind}else:')
        lines.append(f'{ind} {target} = []')
        return (min(size, 4), 0)
