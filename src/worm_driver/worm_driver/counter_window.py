"""The bus counters of the last second, for ``/diagnostics`` (no I/O; times come in)."""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass


__all__ = ['CounterWindow', 'Counts']


@dataclass(frozen=True)
class Counts:
    """Running totals at one instant: bus requests, failed attempts, skipped telemetry."""

    time: float
    requests: int = 0
    failed: int = 0
    telemetry_skipped: int = 0


class CounterWindow:
    """
    Totals sampled at each read cycle, kept for ``span`` seconds.

    :meth:`since` reads the change over the window without changing anything, so every caller
    of ``diagnostics()`` sees the same figures (a second caller no longer shrinks the window).
    """

    def __init__(self, span: float = 1.0) -> None:
        self.span = span
        self._samples: deque[Counts] = deque()

    def record(self, counts: Counts) -> None:
        """Add the totals of one cycle; totals that went down (a new bus) restart the window."""
        samples = self._samples
        if samples and counts.requests < samples[-1].requests:
            samples.clear()
        samples.append(counts)
        while len(samples) > 1 and counts.time - samples[1].time >= self.span:
            samples.popleft()

    @property
    def cycles(self) -> int:
        """Read cycles recorded since the window's start."""
        return max(len(self._samples) - 1, 0)

    def since(self, latest: Counts) -> tuple[float, int]:
        """The failed share of requests and the skipped telemetry from the window's start on."""
        oldest = self._samples[0] if self._samples else latest
        if latest.requests < oldest.requests:
            oldest = Counts(latest.time)
        requests = latest.requests - oldest.requests
        failed = latest.failed - oldest.failed
        return (failed / requests if requests > 0 else 0.0,
                latest.telemetry_skipped - oldest.telemetry_skipped)
