"""
Typed errors of worm_driver.

Hierarchy: ``DriverError`` (base, a ``WormError``) splits into ``ProtocolError`` (one frame is
malformed), ``BusError`` (a request/response transaction failed), ``MappingError`` (a joint value
cannot become servo units), ``DriverConfigError`` (a parameter is invalid; its
``ReconfigureError``: a valid config cannot be applied while running) and ``EmulatorError``
(the virtual bus was misused). Every message names the offending value.
"""

from worm_description.errors import ParameterError, WormError


__all__ = [
    'BusError',
    'BusTimeoutError',
    'ChecksumError',
    'CommandError',
    'CorruptReplyError',
    'DriverConfigError',
    'DriverError',
    'DuplicateIdError',
    'EmulatorError',
    'FrameError',
    'ImplausibleReplyError',
    'MappingError',
    'PortError',
    'ProtocolError',
    'ReconfigureError',
    'RequestError',
    'ServoNotFoundError',
    'TruncatedFrameError',
    'UnexpectedReplyError',
]


class DriverError(WormError):
    """Base of every error worm_driver raises on purpose."""


class ProtocolError(DriverError):
    """A frame or a field does not follow the LX-16A protocol."""


class FrameError(ProtocolError):
    """Bad header, ID, Length or command in a frame."""


class TruncatedFrameError(FrameError):
    """A frame stopped before its Length said it would; a later frame started inside it."""


class ChecksumError(ProtocolError):
    """The checksum byte does not match the frame's contents."""


class ImplausibleReplyError(ProtocolError):
    """A reply frame is well formed but reports a value no LX-16A can have (POS_READ 21845)."""


class BusError(DriverError):
    """A request/response transaction on the bus failed."""


class BusTimeoutError(BusError):
    """No valid reply arrived within the timeout."""


class ServoNotFoundError(BusTimeoutError):
    """Not a single byte of reply arrived on any attempt: no servo with that ID answers."""


class CorruptReplyError(BusError):
    """Replies arrived but failed their checksum or framing (two servos on one ID collide)."""


class UnexpectedReplyError(BusError):
    """Valid frames arrived, but none from the requested ID and command."""


class PortError(BusError):
    """The serial port is missing, closed or failed an I/O call."""


class DuplicateIdError(BusError):
    """An operation that needs exactly one servo on the bus found none, or several."""


class MappingError(DriverError, ValueError):
    """A joint value cannot be turned into servo units (NaN, out of range, unknown joint)."""


class CommandError(MappingError):
    """A joint command is malformed: unknown or repeated names, lengths that differ, NaN."""


class DriverConfigError(DriverError, ParameterError):
    """A driver parameter is invalid; the message names it and says why."""


class ReconfigureError(DriverConfigError):
    """A valid config cannot be applied to the running driver (a joint-set change, a bad port)."""


class EmulatorError(DriverError, ValueError):
    """The virtual bus was given a bad fault spec, ID list or link path."""


class RequestError(DriverError):
    """A request of the bus node (torque, motor speeds, re-homing) is refused; says why."""
