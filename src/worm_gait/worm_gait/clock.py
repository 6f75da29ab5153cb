"""
How far the planner advances between two node-clock readings (pure; the node only logs).

The node steps the core by the node-clock time since its last step, so ``use_sim_time`` works.
Two readings advance nothing: a clock that jumped back (with a warning to log), and a last
reading of 0 (sim time before the first ``/clock``: no elapsed time to count).
"""

from __future__ import annotations

from dataclasses import dataclass


__all__ = ['ClockStep', 'clock_step']


@dataclass(frozen=True)
class ClockStep:
    """The ``dt`` [s] to step the core by and, if the clock misbehaved, a warning to log."""

    dt: float
    warning: str = ''


def clock_step(last_ns: int, now_ns: int) -> ClockStep:
    """The step from node-clock time ``last_ns`` to ``now_ns`` [ns]; never negative."""
    if last_ns == 0:
        return ClockStep(0.0)
    dt = (now_ns - last_ns) * 1e-9
    if dt < 0:
        return ClockStep(0.0, f'clock jumped back by {-dt:.3f} s; planner not advanced')
    return ClockStep(dt)
