"""
The twin node's physics loop: how many physics steps each timer tick runs, and its pace.

Pure (no ROS imports); the wall and CPU clocks are injected. The node calls
:meth:`TickLoop.steps_due`, runs the steps, then :meth:`TickLoop.done`, from a timer at the
publish rate:

- real time: the sim time follows the node clock. Each tick runs the whole physics steps due
  since the loop started (``floor((now − origin) · rate) − steps done``), so the achieved
  real-time factor is 1 over any interval however the timer jitters. A backlog beyond
  ``max_catch_up`` is dropped (the origin moves on; counted as dropped time), a clock that jumps
  back re-anchors the origin; a tick that takes longer than the publish period is an overrun.
- as fast as possible: every tick runs one publish period of physics steps (no overruns).

The loop measures itself where it runs: each tick leaves a sample, kept over a trailing window of
``window`` seconds of the tick clock (the diagnostics period). :attr:`TickLoop.pace` is the pace
over the window ending at the latest tick (what ``twin/divergence`` carries, every tick);
:meth:`TickLoop.stats` the statistics over the window ending at a given clock time (what
``/diagnostics`` reports). Reading either changes nothing.

A window's real-time factor is the physics time run over the clock time between the ticks that
bound it (real time) or over the wall time (as fast as possible). In real time it is 1 unless
time was dropped (where a read falls between two ticks does not enter), and 0 in a window without
a tick. The twin keeps real time over a window unless time was dropped in it or its factor is
below :data:`MIN_REAL_TIME_FACTOR`; a window not yet ``window`` long (at start-up, or after the
window grew) is judged on dropped time alone, as one physics step of rounding weighs on a short
one. As fast as possible the twin always keeps time (it publishes its own clock).
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
import math
import time
from typing import NamedTuple

from worm_sim.errors import SimConfigError


__all__ = ['FAST_TICK', 'MIN_REAL_TIME_FACTOR', 'LoopStats', 'Pace', 'TickLoop']

#: Below this real-time factor over a window, the twin is behind real time.
MIN_REAL_TIME_FACTOR = 0.99
#: As fast as possible, the tick timer's period on the steady clock [s] (never the limit).
FAST_TICK = 1e-4
#: Clock times closer than this [s] are the same instant (window bounds).
_EPS = 1e-9


@dataclass(frozen=True)
class Pace:
    """Whether the twin keeps real time, as ``twin/divergence`` carries it."""

    keeping_time: bool = True
    real_time_factor: float = 1.0
    #: Simulated time dropped since the start [s].
    dropped: float = 0.0


@dataclass(frozen=True)
class LoopStats:
    """The loop over one window (its ticks, overruns, dropped time and pace) and the totals."""

    sim_time: float
    wall: float
    real_time_factor: float
    cpu_fraction: float
    ticks: int
    overruns: int
    overruns_total: int
    dropped: float
    dropped_total: float
    tick_mean: float
    tick_max: float
    keeping_time: bool

    @property
    def pace(self) -> Pace:
        """The window's pace."""
        return Pace(self.keeping_time, self.real_time_factor, self.dropped_total)


class _Sample(NamedTuple):
    """The loop at the end of one tick: its clocks, the totals so far, the tick's cost."""

    clock: float
    wall: float
    cpu: float
    steps: int
    overruns: int
    dropped: float
    cost: float


def _check_window(window: float) -> None:
    if not (math.isfinite(window) and window > 0):
        raise SimConfigError(f'loop statistics window {window} s must be > 0')


class TickLoop:
    """Physics steps per tick for a timer-driven loop, with its pace over a trailing window."""

    def __init__(self, physics_rate: float, publish_rate: float, real_time: bool = True,
                 max_catch_up: float = 0.1, window: float = 1.0,
                 wall: Callable[[], float] = time.monotonic,
                 cpu: Callable[[], float] = time.process_time) -> None:
        """Loop at ``publish_rate`` [Hz] over physics at ``physics_rate`` [Hz]; ``window`` [s]."""
        if not (math.isfinite(physics_rate) and physics_rate > 0):
            raise SimConfigError(f'physics rate {physics_rate} Hz must be > 0')
        self.rate, self.real_time = physics_rate, real_time
        self.period, self.catch_up, self.window = 0.0, 0, 0.0
        self.retime(publish_rate, max_catch_up, window)
        self._wall, self._cpu = wall, cpu
        self._origin: float | None = None
        self.steps = 0
        self.overruns = 0
        self.dropped = 0.0
        self.clock_jumps = 0
        #: Clock time of the latest tick (None before the first).
        self._now: float | None = None
        #: The window's samples: the one opening it (at or before its start), then its ticks.
        self._samples: deque[_Sample] = deque()

    def retime(self, publish_rate: float, max_catch_up: float, window: float) -> None:
        """New publish rate [Hz], catch-up bound and window [s]; the schedule carries on."""
        if not (math.isfinite(publish_rate) and 0 < publish_rate <= self.rate):
            raise SimConfigError(f'publish rate {publish_rate} Hz must be in (0, physics rate '
                                 f'{self.rate} Hz]')
        _check_window(window)
        self.period = 1.0 / publish_rate
        self.catch_up = max(1, round(max_catch_up * self.rate))
        self.window = window

    @property
    def timer_period(self) -> float:
        """The period [s] of the timer that ticks the loop: the publish period, or FAST_TICK."""
        return self.period if self.real_time else FAST_TICK

    @property
    def sim_time(self) -> float:
        """Physics time run so far [s]."""
        return self.steps / self.rate

    def sim_time_at(self, now: float) -> float | None:
        """The sim time [s] the schedule puts at clock time ``now``.

        None before the first tick, and as fast as possible (no schedule).
        """
        if not self.real_time or self._origin is None:
            return None
        return now - self._origin

    def steps_due(self, now: float) -> int:
        """Physics steps to run at clock time ``now`` [s] (0 before the first due step)."""
        if self._origin is None:
            self._origin = now
            self._open(now)                 # the first window opens at the first tick
        self._now = now
        if not self.real_time:
            return max(1, round(self.period * self.rate))
        due = math.floor((now - self._origin) * self.rate + 1e-6) - self.steps
        if due < 0:
            self._origin = now - self.steps / self.rate
            self.clock_jumps += 1
            self._open(now)                 # the clock before the jump does not compare
            return 0
        if due > self.catch_up:
            lost = due - self.catch_up
            self._origin += lost / self.rate
            self.dropped += lost / self.rate
            due = self.catch_up
        return due

    def done(self, steps: int, cost: float) -> None:
        """Record the tick that ran ``steps`` physics steps in ``cost`` wall seconds."""
        if self._now is None:
            raise RuntimeError('TickLoop.done before the first steps_due')
        self.steps += steps
        if self.real_time and cost > self.period:
            self.overruns += 1
        self._samples.append(self._sample(self._now, cost))
        start = self._now - self.window + _EPS
        while len(self._samples) > 1 and self._samples[1].clock <= start:
            self._samples.popleft()

    def _sample(self, now: float, cost: float) -> _Sample:
        return _Sample(now, self._wall(), self._cpu(), self.steps, self.overruns, self.dropped,
                       cost)

    def _open(self, now: float) -> None:
        self._samples = deque([self._sample(now, 0.0)])

    @property
    def pace(self) -> Pace:
        """The pace over the window ending at the latest tick (the default before one)."""
        if len(self._samples) < 2:
            return Pace(dropped=self.dropped)
        opening, last = self._samples[0], self._samples[-1]
        full = opening.clock <= last.clock - self.window + _EPS
        rtf, keeping = self._judge(opening, last, full)
        return Pace(keeping, rtf, last.dropped)

    def stats(self, now: float | None = None) -> LoopStats:
        """
        The statistics over the window ending at clock time ``now`` [s] (default: the latest tick).

        Pure: two reads at one time give the same answer. The window holds the ticks after its
        start, ``now − window``; none when the loop has stalled for a window.
        """
        samples = list(self._samples)
        if not samples:
            return LoopStats(self.sim_time, 0.0, 0.0, 0.0, 0, 0, self.overruns, 0.0,
                             self.dropped, 0.0, 0.0, True)
        end = samples[-1].clock if now is None else now
        start = end - self.window + _EPS
        at = max((k for k, s in enumerate(samples) if s.clock <= start), default=0)
        opening, ticks = samples[at], samples[at + 1:]
        last = ticks[-1] if ticks else opening
        rtf, keeping = self._judge(opening, last, opening.clock <= start)
        costs = [s.cost for s in ticks] or [0.0]
        span = last.wall - opening.wall
        return LoopStats(
            sim_time=self.sim_time, wall=span, real_time_factor=rtf,
            cpu_fraction=(last.cpu - opening.cpu) / span if span > 0 else 0.0,
            ticks=len(ticks), overruns=last.overruns - opening.overruns,
            overruns_total=self.overruns, dropped=last.dropped - opening.dropped,
            dropped_total=self.dropped, tick_mean=sum(costs) / len(costs), tick_max=max(costs),
            keeping_time=keeping)

    def _judge(self, opening: _Sample, last: _Sample, full: bool) -> tuple[float, bool]:
        """The real-time factor between two samples, and whether the loop kept time."""
        span = last.clock - opening.clock if self.real_time else last.wall - opening.wall
        sim = (last.steps - opening.steps) / self.rate
        rtf = sim / span if span > 0 and last is not opening else 0.0
        if not self.real_time:
            return rtf, True
        dropped = last.dropped - opening.dropped
        return rtf, dropped == 0.0 and (not full or rtf >= MIN_REAL_TIME_FACTOR)
