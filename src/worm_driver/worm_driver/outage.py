"""
When the bus driver says, on its log, that its port is unavailable or lost, and how it shut down.

Pure and clock-free: :class:`OutageLog` is told each failed open and each loss with the time, and
answers with the line to log now, if any: the first failure of an outage at once (with its
cause), then one line every :data:`REPEAT` s while the driver keeps retrying, and one when the
port is back. A port lost while the node is shutting down is no outage: the driver logs it as
such (WARN), not as an error. :class:`ShutdownReport` is what ``on_shutdown`` achieved.
"""

from __future__ import annotations

from dataclasses import dataclass


__all__ = ['LOSS_GRACE', 'REPEAT', 'OutageLog', 'ShutdownReport']

#: Seconds between two "still unavailable" lines while the driver retries.
REPEAT = 10.0
#: Seconds a lost port's ERROR line waits for a shutdown to begin: at Ctrl-C of a launch the
#: virtual bus often stops a few ms before the bus node hears the signal.
LOSS_GRACE = 0.25


class OutageLog:
    """The lines an outage of ``port`` deserves, throttled; see the module docstring."""

    def __init__(self, port: str, repeat: float = REPEAT) -> None:
        self.port = port
        self.repeat = repeat
        self._since: float | None = None
        self._logged = 0.0
        self._attempts = 0

    @property
    def active(self) -> bool:
        """An outage is going on (announced and not yet over)."""
        return self._since is not None

    def lost(self, now: float) -> None:
        """The open port failed: an outage begins (the driver announces the loss itself)."""
        self._since = self._logged = now
        self._attempts = 0

    def failed(self, now: float, cause: str) -> str | None:
        """An open failed: the line to log now (first at once, then every ``repeat`` s)."""
        self._attempts += 1
        if self._since is None:
            self._since = self._logged = now
            return (f'bus: port {self.port} unavailable: {cause}; retrying with backoff, '
                    f'logged again every {self.repeat:g} s while it lasts')
        if now - self._logged < self.repeat:
            return None
        self._logged = now
        return (f'bus: port {self.port} still unavailable after {self._attempts} attempt(s) '
                f'in {now - self._since:.0f} s: {cause}')

    def connected(self, now: float) -> str | None:
        """The port opened: the line closing an outage (None if there was none)."""
        if self._since is None:
            return None
        since, self._since = self._since, None
        return f'bus: port {self.port} back after {now - since:.1f} s'


@dataclass(frozen=True)
class ShutdownReport:
    """What ``on_shutdown`` did: sent or not (and why), and which servos confirmed it after."""

    action: str
    sent: bool
    #: Servos that answered after it (hold) or read back unloaded (unload).
    confirmed: tuple[int, ...] = ()
    unconfirmed: tuple[int, ...] = ()
    #: Why it was not sent: the port error, or '' if the port was not open.
    error: str = ''
    #: The port had been open (it was lost if it is not now).
    connected: bool = True

    def line(self) -> tuple[bool, str]:
        """(all well, the shutdown line for the log)."""
        if not self.connected:
            return False, 'bus shut down while the port was unavailable: on_shutdown not applied'
        if not self.sent:
            return False, (f'bus shut down: port lost ({self.error}); on_shutdown {self.action} '
                           'not sent')
        head = f'bus shut down: on_shutdown {self.action} sent to every servo'
        what = 'answered after it' if self.action == 'hold' else 'read back unloaded'
        if self.unconfirmed:
            which = ', '.join(map(str, self.unconfirmed))
            return False, f'{head}, but servo(s) {which} never {what}'
        return True, f'{head}; all {len(self.confirmed)} {what}'
