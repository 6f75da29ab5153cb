"""
The twin node's physics loop bookkeeping: how many physics steps each timer tick runs, and health.

Pure (no ROS imports); the wall and CPU clocks are injected. The node calls
:meth:`TickLoop.steps_due` from a timer at the publish rate:

- real time: the sim time follows the node clock. Each tick runs the whole physics steps due
  since the loop started (``floor((now − origin) · rate) − steps done``), so the achieved
  real-time factor is 1 over any interval however the timer jitters. A backlog beyond
  ``max_catch_up`` is dropped (the origin moves on; counted as dropped time), a clock that jumps
  back re-anchors the origin; a tick that takes longer than the publish period is an overrun.
- as fast as possible: every tick runs one publish period of physics steps (no overruns).

A window's real-time factor is the physics time run over the clock time between the ticks that
bound it (real time) or over the wall time (as fast as possible). In real time it is 1 unless
time was dropped: where the diagnostics timer happens to fall between two ticks does not enter.

:func:`loop_health` is the diagnostic rule (level, message, key/values).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
import math
import time

from worm_description.health import Level
from worm_sim.errors import SimConfigError


__all__ = ['FAST_TICK', 'MIN_REAL_TIME_FACTOR', 'LoopStats', 'Pace', 'TickLoop', 'loop_health',
           'pace']

#: Below this real-time factor over a window, the twin is behind real time.
MIN_REAL_TIME_FACTOR = 0.99
#: As fast as possible, the tick timer's period on the steady clock [s] (never the limit).
FAST_TICK = 1e-4


@dataclass(frozen=True)
class LoopStats:
    """One diagnostics window (since the previous :meth:`TickLoop.window`) and the totals."""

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


@dataclass(frozen=True)
class Pace:
    """Whether the twin keeps real time, as ``twin/divergence`` carries it."""

    keeping_time: bool = True
    real_time_factor: float = 1.0
    dropped: float = 0.0


def pace(stats: LoopStats, real_time: bool) -> Pace:
    """The pace over one window: behind if time was dropped or the factor fell below 0.99."""
    keeping = (not real_time or (stats.dropped == 0.0
                                 and stats.real_time_factor >= MIN_REAL_TIME_FACTOR))
    return Pace(keeping, stats.real_time_factor, stats.dropped_total)


class TickLoop:
    """Physics steps per tick for a timer-driven loop, with pacing statistics."""

    def __init__(self, physics_rate: float, publish_rate: float, real_time: bool = True,
                 max_catch_up: float = 0.1, wall: Callable[[], float] = time.monotonic,
                 cpu: Callable[[], float] = time.process_time) -> None:
        """Loop at ``publish_rate`` [Hz] over physics at ``physics_rate`` [Hz]."""
        if not (math.isfinite(physics_rate) and physics_rate > 0
                and math.isfinite(publish_rate) and 0 < publish_rate <= physics_rate):
            raise SimConfigError(f'publish rate {publish_rate} Hz must be in (0, physics rate '
                                 f'{physics_rate} Hz]')
        self.rate, self.real_time = physics_rate, real_time
        self.period = 1.0 / publish_rate
        self.catch_up = max(1, round(max_catch_up * physics_rate))
        self._wall, self._cpu = wall, cpu
        self._origin: float | None = None
        self.steps = 0
        self.overruns = 0
        self.dropped = 0.0
        self.clock_jumps = 0
        self._mark = (self._wall(), self._cpu(), 0, 0, 0.0)
        self._costs: list[float] = []
        #: Clock time of the latest tick, and of the latest tick before the window began.
        self._now: float | None = None
        self._mark_now: float | None = None

    def retime(self, publish_rate: float, max_catch_up: float) -> None:
        """New publish rate [Hz] and catch-up bound [s]; the schedule and counts carry on."""
        if not (math.isfinite(publish_rate) and 0 < publish_rate <= self.rate):
            raise SimConfigError(f'publish rate {publish_rate} Hz must be in (0, physics rate '
                                 f'{self.rate} Hz]')
        self.period = 1.0 / publish_rate
        self.catch_up = max(1, round(max_catch_up * self.rate))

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
            self._origin = self._mark_now = now
            self._mark = (self._wall(), self._cpu(), 0, 0, 0.0)   # the first window starts here
        self._now = now
        if not self.real_time:
            return max(1, round(self.period * self.rate))
        due = math.floor((now - self._origin) * self.rate + 1e-6) - self.steps
        if due < 0:
            self._origin = self._mark_now = now - self.steps / self.rate
            self.clock_jumps += 1
            return 0
        if due > self.catch_up:
            lost = due - self.catch_up
            self._origin += lost / self.rate
            self.dropped += lost / self.rate
            due = self.catch_up
        return due

    def done(self, steps: int, cost: float) -> None:
        """Record a tick that ran ``steps`` physics steps in ``cost`` wall seconds."""
        self.steps += steps
        self._costs.append(cost)
        if self.real_time and cost > self.period:
            self.overruns += 1

    def window(self) -> LoopStats:
        """Statistics since the previous call (and totals); starts a new window."""
        wall, cpu = self._wall(), self._cpu()
        wall0, cpu0, steps0, overruns0, dropped0 = self._mark
        span = wall - wall0
        sim = (self.steps - steps0) / self.rate
        clock = span
        if self.real_time and self._now is not None and self._mark_now is not None:
            clock = self._now - self._mark_now
        costs = self._costs or [0.0]
        stats = LoopStats(
            sim_time=self.sim_time, wall=span,
            real_time_factor=sim / clock if clock > 0 and self._costs else 0.0,
            cpu_fraction=(cpu - cpu0) / span if span > 0 else 0.0,
            ticks=len(self._costs), overruns=self.overruns - overruns0,
            overruns_total=self.overruns, dropped=self.dropped - dropped0,
            dropped_total=self.dropped, tick_mean=sum(costs) / len(costs),
            tick_max=max(costs))
        self._mark = (wall, cpu, self.steps, self.overruns, self.dropped)
        self._mark_now = self._now
        self._costs = []
        return stats


def loop_health(stats: LoopStats, real_time: bool, refused: int = 0, last_refusal: str = '',
                error: str = '') -> tuple[Level, str, dict[str, str]]:
    """Level, message and key/values of the simulation loop over one window."""
    values = {
        'real_time': str(real_time).lower(),
        'real_time_factor': f'{stats.real_time_factor:.3f}',
        'cpu_percent': f'{100 * stats.cpu_fraction:.1f}',
        'sim_time_s': f'{stats.sim_time:.3f}',
        'ticks': str(stats.ticks),
        'overruns': str(stats.overruns_total),
        'overruns_window': str(stats.overruns),
        'dropped_s': f'{stats.dropped_total:.3f}',
        'tick_mean_ms': f'{1e3 * stats.tick_mean:.3f}',
        'tick_max_ms': f'{1e3 * stats.tick_max:.3f}',
        'refused_messages': str(refused),
        'last_refusal': last_refusal,
    }
    rtf = f'real-time factor {stats.real_time_factor:.2f}'
    if error:
        return Level.ERROR, error, values
    if real_time and not pace(stats, real_time).keeping_time:
        return (Level.WARN,
                f'falling behind real time: {rtf}, {stats.dropped:.3f} s dropped', values)
    if refused:
        return Level.WARN, f'{refused} input message(s) refused: {last_refusal}', values
    return Level.OK, f'running, {rtf}', values
