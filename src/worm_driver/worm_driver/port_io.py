"""The bus's calls on its transport: each failure counted and turned into a PortError."""

from __future__ import annotations

import sys

from worm_driver.bus_types import BusCounters, Transport
from worm_driver.errors import PortError


__all__ = ['PORT_ERRORS', 'flush', 'read', 'send', 'set_timeout']

#: What a failing port raises: pyserial's SerialException is an OSError, tcflush termios.error.
PORT_ERRORS: tuple[type[Exception], ...] = (OSError,)
if sys.platform != 'win32':  # termios is POSIX
    from termios import error as _TermiosError  # noqa: N812
    PORT_ERRORS = (OSError, _TermiosError)


def flush(transport: Transport, counters: BusCounters) -> None:
    """Drop the port's pending input (if it can)."""
    reset = getattr(transport, 'reset_input_buffer', None)
    try:
        if reset is not None:
            reset()
    except PORT_ERRORS as err:
        counters.port_errors += 1
        raise PortError(f'flushing the port input failed: {err}') from err


def send(transport: Transport, counters: BusCounters, data: bytes) -> None:
    """Write ``data``."""
    try:
        transport.write(data)
    except PORT_ERRORS as err:
        counters.port_errors += 1
        raise PortError(f'writing {data.hex(" ")} failed: {err}') from err


def set_timeout(transport: Transport, counters: BusCounters, timeout: float) -> None:
    """Set the port's read timeout [s]."""
    try:
        transport.timeout = timeout
    except PORT_ERRORS as err:
        counters.port_errors += 1
        raise PortError(f'setting the port timeout failed: {err}') from err


def read(transport: Transport, counters: BusCounters, size: int) -> bytes:
    """Up to ``size`` bytes within the port's timeout."""
    try:
        return bytes(transport.read(size))
    except PORT_ERRORS as err:
        counters.port_errors += 1
        raise PortError(f'reading the port failed: {err}') from err
