"""
The Hiwonder LX-16A serial bus protocol: commands, frames, fields and units.

A frame is ``55 55 | ID | Len | Cmd | params | Chk`` with ``Len = len(params) + 3`` and
``Chk = ~(ID + Len + Cmd + sum(params)) & 0xFF``; 16-bit fields are little-endian. Each command
has a request layout (what the host sends) and, for reads, a reply layout (what the servo sends
back with its own ID). Positions are units of 0.24 degrees
(``worm_description.robot.DEG_PER_UNIT``).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum, IntFlag
import math
import struct

from worm_description.robot import DEG_PER_UNIT, RAD_PER_UNIT
from worm_driver.errors import ChecksumError, FrameError, ImplausibleReplyError, ProtocolError


__all__ = [
    'BROADCAST_ID',
    'BYTE_TIME_115200',
    'Command',
    'FaultFlag',
    'Frame',
    'HEADER',
    'MAX_ID',
    'PLAUSIBLE',
    'ServoMode',
    'check_plausible',
    'checksum',
    'decode_frame',
    'degrees_to_units',
    'encode_frame',
    'frame_length',
    'is_read',
    'millivolts_to_volts',
    'offset_to_degrees',
    'pack_params',
    'radians_to_units',
    'reply_length',
    'request_length',
    'seconds_to_ms',
    'unpack_params',
    'units_to_degrees',
    'units_to_radians',
    'wire_time',
]

HEADER = b'\x55\x55'
BROADCAST_ID = 0xFE
MAX_ID = 253
#: One byte of 8N1 at 115200 baud: 10 bits [s].
BYTE_TIME_115200 = 10 / 115200


class Command(IntEnum):
    """Every LX-16A command number (3-6, 9, 10, 15 and 16 are undefined)."""

    MOVE_TIME_WRITE = 1
    MOVE_TIME_READ = 2
    MOVE_TIME_WAIT_WRITE = 7
    MOVE_TIME_WAIT_READ = 8
    MOVE_START = 11
    MOVE_STOP = 12
    ID_WRITE = 13
    ID_READ = 14
    ANGLE_OFFSET_ADJUST = 17
    ANGLE_OFFSET_WRITE = 18
    ANGLE_OFFSET_READ = 19
    ANGLE_LIMIT_WRITE = 20
    ANGLE_LIMIT_READ = 21
    VIN_LIMIT_WRITE = 22
    VIN_LIMIT_READ = 23
    TEMP_MAX_LIMIT_WRITE = 24
    TEMP_MAX_LIMIT_READ = 25
    TEMP_READ = 26
    VIN_READ = 27
    POS_READ = 28
    OR_MOTOR_MODE_WRITE = 29
    OR_MOTOR_MODE_READ = 30
    LOAD_OR_UNLOAD_WRITE = 31
    LOAD_OR_UNLOAD_READ = 32
    LED_CTRL_WRITE = 33
    LED_CTRL_READ = 34
    LED_ERROR_WRITE = 35
    LED_ERROR_READ = 36


class ServoMode(IntEnum):
    """Field 1 of OR_MOTOR_MODE_WRITE/READ."""

    SERVO = 0
    MOTOR = 1


class FaultFlag(IntFlag):
    """Bits of the LED_ERROR mask: which faults make the LED flash."""

    NONE = 0
    OVER_TEMPERATURE = 1
    VOLTAGE = 2
    LOCKED_ROTOR = 4


C = Command
#: struct layouts (little-endian) of the parameters the host sends.
_REQUEST: dict[Command, str] = {
    C.MOVE_TIME_WRITE: 'HH', C.MOVE_TIME_WAIT_WRITE: 'HH', C.ID_WRITE: 'B',
    C.ANGLE_OFFSET_ADJUST: 'b', C.ANGLE_LIMIT_WRITE: 'HH', C.VIN_LIMIT_WRITE: 'HH',
    C.TEMP_MAX_LIMIT_WRITE: 'B', C.OR_MOTOR_MODE_WRITE: 'BBh', C.LOAD_OR_UNLOAD_WRITE: 'B',
    C.LED_CTRL_WRITE: 'B', C.LED_ERROR_WRITE: 'B',
}
#: struct layouts of the parameters a servo replies with, for the commands that reply.
_REPLY: dict[Command, str] = {
    C.MOVE_TIME_READ: 'HH', C.MOVE_TIME_WAIT_READ: 'HH', C.ID_READ: 'B',
    C.ANGLE_OFFSET_READ: 'b', C.ANGLE_LIMIT_READ: 'HH', C.VIN_LIMIT_READ: 'HH',
    C.TEMP_MAX_LIMIT_READ: 'B', C.TEMP_READ: 'B', C.VIN_READ: 'H', C.POS_READ: 'h',
    C.OR_MOTOR_MODE_READ: 'BBh', C.LOAD_OR_UNLOAD_READ: 'B', C.LED_CTRL_READ: 'B',
    C.LED_ERROR_READ: 'B',
}
#: What a real LX-16A can report, per reply field (inclusive bounds). POS_READ may be a few
#: hundred units outside 0..1000 when the shaft is pushed past its end; 21845 (``55 55``, a
#: phantom frame's parameters) is impossible. Configuration registers get their protocol range
#: or a wide one where clones differ.
PLAUSIBLE: dict[Command, tuple[tuple[int, int], ...]] = {
    C.MOVE_TIME_READ: ((0, 1000), (0, 30000)), C.MOVE_TIME_WAIT_READ: ((0, 1000), (0, 30000)),
    C.ID_READ: ((0, MAX_ID),), C.ANGLE_OFFSET_READ: ((-125, 125),),
    C.ANGLE_LIMIT_READ: ((0, 1000), (0, 1000)), C.VIN_LIMIT_READ: ((0, 20000), (0, 20000)),
    C.TEMP_MAX_LIMIT_READ: ((0, 255),), C.TEMP_READ: ((0, 150),), C.VIN_READ: ((0, 20000),),
    C.POS_READ: ((-500, 1500),), C.OR_MOTOR_MODE_READ: ((0, 1), (0, 255), (-1000, 1000)),
    C.LOAD_OR_UNLOAD_READ: ((0, 1),), C.LED_CTRL_READ: ((0, 1),), C.LED_ERROR_READ: ((0, 7),),
}
del C


def _layout(command: Command, reply: bool) -> str:
    table = _REPLY if reply else _REQUEST
    if reply and command not in table:
        raise ProtocolError(f'{command.name} has no reply')
    return '<' + table.get(command, '')


def is_read(command: Command) -> bool:
    """True if the servo answers ``command`` (sent to its own ID)."""
    return command in _REPLY


def request_length(command: Command) -> int:
    """The Length byte of a request frame for ``command``."""
    return 3 + struct.calcsize(_layout(command, reply=False))


def reply_length(command: Command) -> int:
    """The Length byte of the reply to ``command``; ProtocolError if it has none."""
    return 3 + struct.calcsize(_layout(command, reply=True))


def frame_length(length_byte: int) -> int:
    """Whole frame size in bytes for a Length byte (header, ID, Length, then Length - 1)."""
    return length_byte + 3


def checksum(body: bytes) -> int:
    """Checksum of ``ID Len Cmd params`` (the frame without header and checksum)."""
    return ~sum(body) & 0xFF


def pack_params(command: Command, values: tuple[int, ...], reply: bool = False) -> bytes:
    """Pack ``values`` as the request (or reply) parameters of ``command``; range-checked."""
    layout = _layout(command, reply)
    try:
        return struct.pack(layout, *values)
    except struct.error as err:
        raise ProtocolError(
            f'{command.name} {"reply" if reply else "request"} takes {layout[1:] or "no"} '
            f'fields, got {values}: {err}') from err


def unpack_params(command: Command, params: bytes, reply: bool = True) -> tuple[int, ...]:
    """Unpack the reply (or request) parameters of ``command``."""
    layout = _layout(command, reply)
    if len(params) != struct.calcsize(layout):
        raise FrameError(
            f'{command.name} {"reply" if reply else "request"} needs '
            f'{struct.calcsize(layout)} parameter bytes, got {len(params)}: {params.hex(" ")}')
    return struct.unpack(layout, params)


@dataclass(frozen=True)
class Frame:
    """One decoded frame: the servo ID, the command and the raw parameter bytes."""

    servo_id: int
    command: Command
    params: bytes = b''

    def encode(self) -> bytes:
        """The frame's bytes on the wire."""
        return encode_frame(self.servo_id, self.command, self.params)

    def values(self, reply: bool = True) -> tuple[int, ...]:
        """The parameters unpacked with the reply (or request) layout of the command."""
        return unpack_params(self.command, self.params, reply)


def encode_frame(servo_id: int, command: Command, params: bytes = b'') -> bytes:
    """Bytes of a frame to ``servo_id`` (0..253, or 254 broadcast)."""
    if not 0 <= servo_id <= BROADCAST_ID:
        raise FrameError(f'servo ID {servo_id} is outside 0..{MAX_ID} (or {BROADCAST_ID})')
    if len(params) > 4:
        raise FrameError(f'{len(params)} parameter bytes exceed the protocol maximum of 4')
    body = bytes((servo_id, len(params) + 3, int(command))) + params
    return HEADER + body + bytes((checksum(body),))


def decode_frame(data: bytes, reply: bool | None = None) -> Frame:
    """
    Decode exactly one complete frame; FrameError or ChecksumError if it is not one.

    The ID must be 0..253 or 254 (broadcast) and the Length the one the command has as a request
    or as a reply (``reply`` True or False: only that direction; None: either).
    """
    if len(data) < 6 or data[:2] != HEADER:
        raise FrameError(f'not a frame (need 55 55 and 6..10 bytes): {data.hex(" ")}')
    servo_id, length, number = data[2], data[3], data[4]
    if frame_length(length) != len(data):
        raise FrameError(f'Length byte {length} does not match {len(data)} frame bytes')
    if servo_id > BROADCAST_ID:
        raise FrameError(f'servo ID {servo_id} is outside 0..{BROADCAST_ID} in {data.hex(" ")}')
    try:
        command = Command(number)
    except ValueError:
        raise FrameError(f'unknown command {number} in {data.hex(" ")}') from None
    allowed = _lengths(command, reply)
    if length not in allowed:
        raise FrameError(f'Length {length} is wrong for {command.name} (allowed '
                         f'{sorted(allowed)}) in {data.hex(" ")}')
    if checksum(data[2:-1]) != data[-1]:
        raise ChecksumError(
            f'checksum {data[-1]:#04x} should be {checksum(data[2:-1]):#04x} in {data.hex(" ")}')
    return Frame(servo_id, command, bytes(data[5:-1]))


def _lengths(command: Command, reply: bool | None) -> set[int]:
    lengths = set()
    if reply is not True:
        lengths.add(request_length(command))
    if reply is not False and is_read(command):
        lengths.add(reply_length(command))
    return lengths


def check_plausible(frame: Frame) -> tuple[int, ...]:
    """The reply fields of ``frame``; ImplausibleReplyError if one is outside :data:`PLAUSIBLE`."""
    values = frame.values(reply=True)
    for value, (lo, hi) in zip(values, PLAUSIBLE.get(frame.command, ()), strict=False):
        if not lo <= value <= hi:
            raise ImplausibleReplyError(
                f'servo {frame.servo_id} {frame.command.name} reply {values} is impossible '
                f'(a field outside {lo}..{hi}): a phantom or corrupt frame')
    return values


def units_to_degrees(units: float) -> float:
    """Servo position units to degrees (0.24 degree a unit)."""
    return units * DEG_PER_UNIT


def degrees_to_units(degrees: float) -> int:
    """Degrees to the nearest servo position unit."""
    return _round(degrees / DEG_PER_UNIT, degrees)


def units_to_radians(units: float) -> float:
    """Servo position units to radians."""
    return units * RAD_PER_UNIT


def radians_to_units(radians: float) -> int:
    """Radians to the nearest servo position unit."""
    return _round(radians / RAD_PER_UNIT, radians)


def offset_to_degrees(offset: int) -> float:
    """ANGLE_OFFSET units (-125..125) to degrees: the same 0.24 degree a unit (±30 degrees)."""
    return offset * DEG_PER_UNIT


def millivolts_to_volts(millivolts: int) -> float:
    """VIN_READ millivolts to volts."""
    return millivolts / 1000.0


def seconds_to_ms(seconds: float) -> int:
    """A duration in seconds to the nearest whole millisecond (the move-time unit)."""
    return _round(seconds * 1000.0, seconds)


def wire_time(n_bytes: int, baud: int = 115200) -> float:
    """Seconds ``n_bytes`` of 8N1 take on the wire (10 bits a byte)."""
    return n_bytes * 10 / baud


def _round(value: float, original: float) -> int:
    if not math.isfinite(value):
        raise ProtocolError(f'cannot convert {original} to whole units')
    return int(round(value))
