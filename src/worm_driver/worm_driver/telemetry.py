"""
When the bus driver reads telemetry: positions first, telemetry in the time a cycle leaves.

A telemetry sweep reads TEMP_READ, VIN_READ and LOAD_OR_UNLOAD_READ of each servo in turn, one
servo at a time, every ``1 / telemetry_rate`` s. :class:`TelemetrySchedule` says whether the next
servo fits in what is left of the read cycle (its measured cost against a share of the period);
a cycle in which telemetry was due and none fitted counts as *skipped*. So under lost or corrupt
replies telemetry degrades first, but never stops: once a sweep is :data:`LATE_PERIODS`
telemetry periods late, one servo is read per cycle whatever it costs (the temperature and
voltage checks then run at about a third of the rate at worst). No I/O, no clock: times come in
as arguments.
"""

from __future__ import annotations

from collections.abc import Sequence


__all__ = ['CYCLE_SHARE', 'LATE_PERIODS', 'TelemetrySchedule']

#: Telemetry may run until this fraction of the read period has passed since the cycle began.
CYCLE_SHARE = 0.8
#: Telemetry periods a sweep may be late before one servo per cycle is read whatever it costs.
LATE_PERIODS = 2.0


class TelemetrySchedule:
    """The telemetry sweep over ``ids`` at ``rate`` Hz; see the module docstring."""

    def __init__(self, ids: Sequence[int], rate: float, now: float) -> None:
        self._ids = tuple(ids)
        self.rate = rate
        self._cursor = 0
        self._due = now
        self._sweep_start: float | None = None
        #: Smoothed seconds one servo's telemetry takes.
        self.cost = 0.0
        #: Cycles in which telemetry was due and none fitted.
        self.skipped = 0
        #: Clock time the last complete sweep ended (None before the first).
        self.last_sweep: float | None = None

    @property
    def current(self) -> int:
        """The servo whose telemetry is next."""
        return self._ids[self._cursor]

    def due(self, now: float) -> bool:
        """True if a sweep is due or under way."""
        return self._sweep_start is not None or now >= self._due

    def retune(self, rate: float, now: float) -> None:
        """A new telemetry rate: the next sweep is due within its period at the latest."""
        self.rate = rate
        self._due = min(self._due, now + 1.0 / rate)

    def fits(self, cycle_start: float, period: float, now: float, first: bool) -> bool:
        """
        Whether the next servo's telemetry may run now in a cycle that began at ``cycle_start``.

        ``first``: none was read yet this cycle (only then may a late sweep force one).
        """
        if not self.due(now):
            return False
        if now + self.cost <= cycle_start + CYCLE_SHARE * period:
            return True
        if first and now - self._due > LATE_PERIODS / self.rate:
            return True  # too late: one servo per cycle, whatever it costs
        if first:
            self.skipped += 1
        return False

    def done(self, took: float, now: float) -> bool:
        """The current servo's telemetry took ``took`` s; True if that completed the sweep."""
        if self._sweep_start is None:
            self._sweep_start = now - took
        self.cost = took if self.cost == 0.0 else 0.8 * self.cost + 0.2 * took
        self._cursor = (self._cursor + 1) % len(self._ids)
        if self._cursor:
            return False
        self._due = max(self._sweep_start + 1.0 / self.rate, self._due)
        self._sweep_start = None
        self.last_sweep = now
        return True
