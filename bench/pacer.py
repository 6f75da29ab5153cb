"""
A sleeping pacer for bench/sim_rtf.py: real time (sleep to each tick) or as fast as possible.

The twin node does not use it (its loop is timer driven: worm_sim.twin_loop).

The clock and the sleep are injected (``time.perf_counter`` and ``time.sleep`` by default), so
tests drive a fake clock. In real time, :meth:`Pacer.wait` sleeps until the next tick and records
how late it woke (jitter); a tick already more than one period late is an overrun and the
schedule restarts from now instead of bursting to catch up. As fast as possible, it never sleeps.
Either way it reports the achieved real-time factor. Tests: src/worm_sim/test/test_bench_pacer.py.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
import math
import time

import numpy as np


__all__ = ['Pacer', 'PacingStats']


@dataclass(frozen=True)
class PacingStats:
    """Ticks, overruns, simulated and wall time [s], real-time factor, lateness [s]."""

    ticks: int
    overruns: int
    sim_time: float
    wall_time: float
    real_time_factor: float
    late_p50: float
    late_p99: float
    late_max: float


class Pacer:
    """Ticks every ``period`` of simulated time, paced to the wall clock when ``realtime``."""

    def __init__(self, period: float, realtime: bool = True,
                 clock: Callable[[], float] = time.perf_counter,
                 sleep: Callable[[float], None] = time.sleep, spin: float = 0.0002,
                 keep: int = 100000) -> None:
        """``spin``: the last seconds before a tick are busy-waited for precision."""
        if not (math.isfinite(period) and period > 0):
            raise ValueError(f'pacing period {period} s must be > 0')
        self.period, self.realtime = period, realtime
        self._clock, self._sleep, self._spin, self._keep = clock, sleep, spin, keep
        self.reset()

    def reset(self) -> None:
        """Start a new schedule now."""
        self._start = self._clock()
        self._next = self._start + self.period
        self._ticks = 0
        self._overruns = 0
        self._late: list[float] = []

    def wait(self) -> float:
        """Block until the next tick (real time) and return how late it is [s]."""
        self._ticks += 1
        if not self.realtime:
            return 0.0
        now = self._clock()
        if now - self._next > self.period:
            late = now - self._next
            self._overruns += 1
            self._next = now + self.period
            return late
        remaining = self._next - now
        if remaining > self._spin:
            self._sleep(remaining - self._spin)
        while (now := self._clock()) < self._next:
            pass
        late = now - self._next
        if len(self._late) < self._keep:
            self._late.append(late)
        self._next += self.period
        return late

    def stats(self) -> PacingStats:
        """Statistics since the last reset."""
        wall = self._clock() - self._start
        sim = self._ticks * self.period
        late = np.array(self._late) if self._late else np.zeros(1)
        return PacingStats(self._ticks, self._overruns, sim, wall,
                           sim / wall if wall > 0 else math.inf,
                           float(np.percentile(late, 50)), float(np.percentile(late, 99)),
                           float(late.max()))
