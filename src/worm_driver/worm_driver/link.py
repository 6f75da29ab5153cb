"""
The bus driver's port: opened with backoff after failures, dropped on a port error, switched.

:class:`Link` owns the :class:`~worm_driver.transport.Bus` while connected. :meth:`Link.connect`
opens the port (with the injected opener; :func:`open_serial`, pyserial, by default) when the
backoff allows (it doubles from ``reconnect_min`` to ``reconnect_max`` after each failure),
:meth:`Link.drop` closes it after a port error, and :meth:`Link.switch` moves to another port or
baud: it opens the new port first and keeps the old one if that fails.
"""

from __future__ import annotations

from collections.abc import Callable

from worm_driver.config import BusConfig
from worm_driver.errors import DriverError, PortError
from worm_driver.transport import Bus, Transport


__all__ = ['OPEN_ERRORS', 'Link', 'open_serial']

#: What opening a port may raise (open_serial raises PortError; injected openers may differ).
OPEN_ERRORS = (DriverError, OSError, ValueError)


class Link:
    """The port of one bus driver and its reconnect backoff."""

    def __init__(self, config: BusConfig, open_port: Callable[[BusConfig], Transport],
                 clock: Callable[[], float]) -> None:
        self._open_port = open_port
        self._clock = clock
        self._backoff = config.reconnect_min
        self._next_try = clock()
        self.bus: Bus | None = None
        #: Successful opens, and those after the first (reconnects and port switches).
        self.connects = 0
        self.reconnects = 0
        #: Why the last open failed ('' if none did yet).
        self.error = ''
        #: Opens tried (failed or not).
        self.attempts = 0

    def connect(self, config: BusConfig, now: float) -> bool:
        """Open ``config``'s port if the backoff allows; True if it is open now. Never raises."""
        if self.bus is not None:
            return True
        if now < self._next_try:
            return False
        self.attempts += 1
        try:
            transport = self._open_port(config)
        except OPEN_ERRORS as err:
            self.error = str(err)
            self._next_try = now + self._backoff
            self._backoff = min(2 * self._backoff, config.reconnect_max)
            return False
        self._attach(transport, config)
        return True

    def drop(self) -> bool:
        """Close the port after it failed; True if it was open. The next try waits the backoff."""
        was_open = self.close()
        self._next_try = self._clock() + self._backoff
        return was_open

    def close(self) -> bool:
        """Close the port if open (never raises); True if it was."""
        if self.bus is None:
            return False
        self.bus.close()
        self.bus = None
        return True

    def switch(self, config: BusConfig, leave: Callable[[Bus], None]) -> None:
        """
        Move to ``config``'s port and baud: open it, ``leave(old_bus)``, close the old one.

        Raises what the opener raises (PortError for ``open_serial``) and then changes nothing.
        """
        transport = self._open_port(config)
        if self.bus is not None:
            leave(self.bus)
            self.close()
        self._attach(transport, config)

    def retune(self, config: BusConfig) -> None:
        """Apply ``config``'s bus settings to the open bus and its range to the backoff."""
        self._backoff = min(max(self._backoff, config.reconnect_min), config.reconnect_max)
        if self.bus is not None:
            self.bus.configure(config.bus_settings())

    def _attach(self, transport: Transport, config: BusConfig) -> None:
        self.bus = Bus(transport, config.bus_settings(), self._clock)
        self._backoff = config.reconnect_min
        self.connects += 1
        if self.connects > 1:
            self.reconnects += 1


def open_serial(config: BusConfig) -> Transport:
    """Open ``config.port`` with pyserial; PortError if it cannot be opened."""
    import serial

    try:
        port: Transport = serial.Serial(config.port, config.baud, timeout=config.timeout)
    except (serial.SerialException, OSError, ValueError) as err:
        raise PortError(f'cannot open {config.port}: {err}') from err
    return port
