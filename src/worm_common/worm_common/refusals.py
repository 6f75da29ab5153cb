"""
Which refused input messages a node logs: the first of each reason, then one per period.

``note`` has no I/O and no clock (the caller passes the time); ``warn`` logs its line. rclpy's
``throttle_duration_sec`` does not do this: its throttle starts with the first *throttled* call,
so the second identical refusal was logged at once (40-50 ms after the first).
"""

from __future__ import annotations

import time
from typing import Any


__all__ = ['RefusalLog']


class RefusalLog:
    """
    Counts refusals; :meth:`note` returns the line to log, or None while throttled.

    The first refusal of each distinct reason (up to ``distinct`` reasons) is logged at once;
    any other is logged only if ``period`` seconds passed since the last line, with the count.
    """

    def __init__(self, period: float = 2.0, distinct: int = 32,
                 prefix: str = 'refused a joint_commands message: ') -> None:
        self.period = period
        self.prefix = prefix
        self.distinct = distinct
        self.count = 0
        self._reasons: set[str] = set()
        self._last: float | None = None

    def note(self, reason: str, now: float) -> str | None:
        """Count one refusal for ``reason`` at ``now`` [s]; the line to log or None."""
        self.count += 1
        if reason not in self._reasons and len(self._reasons) < self.distinct:
            self._reasons.add(reason)
            self._last = now
            return f'{self.prefix}{reason}'
        if self._last is not None and now - self._last < self.period:
            return None
        self._last = now
        return f'{self.prefix}{reason} ({self.count} refused so far)'

    def warn(self, logger: Any, reason: str, now: float | None = None) -> None:
        """Count ``reason`` and log its line as a warning on ``logger`` unless throttled."""
        line = self.note(reason, time.monotonic() if now is None else now)
        if line is not None:
            logger.warning(line)
