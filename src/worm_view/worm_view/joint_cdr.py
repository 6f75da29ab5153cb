"""
Reading the joint names and positions out of a serialised ``sensor_msgs/msg/JointState``.

The view forwards CDR as it arrives and needs only the joint angles of the robot's two joint
states to place their frames, so it reads them straight from the bytes (no message classes, on
either runtime). Plain CDR (XCDR1), either byte order; alignment counts from after the 4-byte
encapsulation header. Malformed data raises :class:`JointStateCdrError`.
"""

from __future__ import annotations

from dataclasses import dataclass
import struct
from typing import Any

from worm_view.errors import ViewError


__all__ = ['JointSample', 'JointStateCdrError', 'read_joint_state']


class JointStateCdrError(ViewError, ValueError):
    """The bytes are not a CDR JointState (short, a bad length, an unknown encapsulation)."""


@dataclass(frozen=True)
class JointSample:
    """What the scene needs of one JointState: its stamp [ns] and each joint's position."""

    stamp_ns: int
    positions: dict[str, float]


class _Reader:
    def __init__(self, data: bytes) -> None:
        if len(data) < 4 or data[0] != 0 or data[1] not in (0, 1):
            raise JointStateCdrError(f'not plain CDR: header {data[:4].hex()}')
        self._end = '<' if data[1] == 1 else '>'
        self._data = memoryview(data)[4:]
        self._pos = 0

    def _take(self, fmt: str, size: int, count: int = 1) -> tuple[Any, ...]:
        self._pos = (self._pos + size - 1) // size * size
        stop = self._pos + size * count
        if stop > len(self._data):
            raise JointStateCdrError(f'JointState ends early at byte {self._pos + 4}')
        values = struct.unpack_from(f'{self._end}{count}{fmt}', self._data, self._pos)
        self._pos = stop
        return values

    def u32(self) -> int:
        return int(self._take('I', 4)[0])

    def i32(self) -> int:
        return int(self._take('i', 4)[0])

    def string(self) -> str:
        size = self.u32()
        if size == 0 or self._pos + size > len(self._data):
            raise JointStateCdrError(f'bad string length {size} at byte {self._pos + 4}')
        raw = bytes(self._data[self._pos:self._pos + size - 1])
        self._pos += size
        return raw.decode('utf-8', errors='replace')

    def count(self) -> int:
        n = self.u32()
        if n > len(self._data):
            raise JointStateCdrError(f'sequence of {n} elements in {len(self._data)} bytes')
        return n

    def doubles(self) -> list[float]:
        n = self.count()
        return [float(v) for v in self._take('d', 8, n)] if n else []


def read_joint_state(data: bytes) -> JointSample:
    """Stamp and name → position of a serialised JointState; JointStateCdrError if malformed."""
    r = _Reader(data)
    sec, nanosec = r.i32(), r.u32()
    r.string()  # frame_id
    names = [r.string() for _ in range(r.count())]
    positions = r.doubles()
    if len(positions) != len(names):
        raise JointStateCdrError(f'{len(names)} names but {len(positions)} positions')
    return JointSample(sec * 1_000_000_000 + nanosec, dict(zip(names, positions, strict=True)))
