"""
The values of the LX-16A bus: its transport protocol, echo modes, settings and counters.

Re-exported by :mod:`worm_driver.bus`, which uses them.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from enum import Enum
from typing import Protocol

from worm_driver.errors import DriverConfigError
from worm_driver.protocol import Frame


__all__ = ['BusCounters', 'BusSettings', 'Collected', 'EchoMode', 'Transport']


class Transport(Protocol):
    """What the bus needs of a port (pyserial's ``Serial`` is one)."""

    timeout: float | None

    def read(self, size: int = 1) -> bytes:
        """Up to ``size`` bytes, fewer after ``timeout`` seconds."""

    def write(self, data: bytes) -> int | None:
        """Queue ``data`` for sending."""


class EchoMode(str, Enum):
    """How the bus treats its own bytes coming back on a one-wire line."""

    OFF = 'off'
    ON = 'on'
    AUTO = 'auto'


@dataclass(frozen=True)
class BusSettings:
    """Timing and echo settings; defaults suit the Hiwonder USB/TTL board."""

    #: Seconds to wait for a reply on one attempt (libraries need >= 20 ms through USB).
    timeout: float = 0.05
    #: Extra attempts after a failed one.
    retries: int = 2
    echo: EchoMode = EchoMode.AUTO

    def __post_init__(self) -> None:
        if not 0.001 <= self.timeout <= 5.0:
            raise DriverConfigError(f'bus timeout {self.timeout} s is outside 0.001..5 s')
        if not 0 <= self.retries <= 10:
            raise DriverConfigError(f'bus retries {self.retries} is outside 0..10')
        object.__setattr__(self, 'echo', EchoMode(self.echo))


@dataclass
class BusCounters:
    """What happened on the bus since it was created (for diagnostics)."""

    requests: int = 0
    writes: int = 0
    replies: int = 0
    retries: int = 0
    timeouts: int = 0
    not_found: int = 0
    checksum_errors: int = 0
    frame_errors: int = 0
    unexpected: int = 0
    echoes: int = 0
    missing_echoes: int = 0
    port_errors: int = 0

    def as_dict(self) -> dict[str, int]:
        """A copy as a plain dict."""
        return asdict(self)


@dataclass
class Collected:
    """Every reply heard within a listening window, and how many bad frames came with them."""

    frames: list[Frame] = field(default_factory=list)
    corrupt: int = 0
    received_bytes: int = 0
    #: Bytes that were not part of any valid frame (garbage, collisions).
    stray_bytes: int = 0
