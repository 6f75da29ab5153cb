"""
The ``walk`` action's rules, pure (no ROS): goals to planner requests, feedback, outcomes.

A goal (worm_msgs/action/Walk's Goal fields) becomes a START :class:`GaitRequest`, zero step
length and phase time taking the planner's start-up parameters. :class:`WalkGoal` follows the
planner's status after that START and says when and why the goal ended: all cycles played
(COMPLETED), back home after a cancel (CANCELED), an obstacle halt (HALTED), or another
command taking the planner over (PREEMPTED by a newer goal, SUPERSEDED by gait/command).
See docs/actions.md.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum
import math
from typing import Any

from worm_gait.config import PlannerConfig
from worm_gait.planner import Action, GaitRequest, PlannerState, PlannerStatus


__all__ = ['Outcome', 'WalkFeedback', 'WalkGoal', 'WalkResult', 'walk_request']


class Outcome(IntEnum):
    """Why a goal ended (Walk.Result.outcome)."""

    COMPLETED = 1
    CANCELED = 2
    HALTED = 3
    PREEMPTED = 4
    SUPERSEDED = 5
    ABORTED = 6


@dataclass(frozen=True)
class WalkFeedback:
    """The fields of Walk.Feedback."""

    state: int
    cycle: int
    phase: str
    phase_progress: float
    progress: float
    displacement: float
    twin_divergence: float


@dataclass(frozen=True)
class WalkResult:
    """The fields of Walk.Result."""

    cycles_done: int
    displacement: float
    outcome: Outcome
    reason: str


def walk_request(goal: Any, config: PlannerConfig) -> GaitRequest | str:
    """The START a goal asks for, or why it is refused before the planner looks at it."""
    transition = str(goal.transition)
    if transition and transition != config.transition:
        return (f"transition {transition!r} differs from the planner's {config.transition!r}; "
                'set its transition parameter (while idle) or send an empty transition')
    step = float(goal.step_length) or config.step_length
    phase = float(goal.phase_time) or config.phase_time
    return GaitRequest(Action.START, step_length=step, phase_time=phase, cycles=int(goal.cycles),
                       direction=int(goal.direction), stop_distance=float(goal.stop_distance))


class WalkGoal:
    """One accepted goal's view of the planner: its feedback and, once it ends, its result."""

    def __init__(self, request: GaitRequest, started: bool) -> None:
        """``started``: the planner runs this goal's gait now (its START was not queued)."""
        self.request = request
        self.started = started
        self.canceling = False
        self._cycle = 0

    @property
    def _sign(self) -> int:
        return -1 if self.request.direction < 0 else 1

    def displacement(self, cycles: float) -> float:
        """Head displacement the kinematics predict after ``cycles`` cycles [m]."""
        return self._sign * self.request.step_length * cycles

    def observe(self, status: PlannerStatus, queued: bool) -> None:
        """Note the planner's status (``queued``: a START still waits for the home pose)."""
        if not self.started and not queued and status.state is PlannerState.RUNNING:
            self.started = True
        if self.started:
            self._cycle = status.cycle

    def feedback(self, status: PlannerStatus, fraction: float,
                 twin_divergence: float) -> WalkFeedback:
        """Walk.Feedback of ``status``; ``fraction`` is the planner's way through its cycle."""
        cycle, fraction = (self._cycle, fraction) if self.started else (0, 0.0)
        total = self.request.cycles
        progress = min((cycle + fraction) / total, 1.0) if total else math.nan
        return WalkFeedback(int(status.state), cycle, status.phase if self.started else '',
                            float(status.phase_progress) if self.started else 0.0, progress,
                            self.displacement(cycle + fraction), twin_divergence)

    def outcome(self, status: PlannerStatus) -> WalkResult | None:
        """The result once the goal has ended in ``status`` (after :meth:`observe`), else None."""
        if not self.started:
            return None
        if status.state is PlannerState.HALTED:
            return self.result(Outcome.HALTED, f'halted: {status.reason}')
        if status.state is not PlannerState.IDLE:
            return None
        if self.canceling:
            return self.result(Outcome.CANCELED, 'canceled: returned home')
        if self.request.cycles and self._cycle >= self.request.cycles:
            return self.result(Outcome.COMPLETED,
                               f'walked {self._cycle} cycle(s), at home')
        return self.result(Outcome.SUPERSEDED, 'the planner went idle before the cycles '
                           f'were done ({self._cycle} of {self.request.cycles})')

    def result(self, outcome: Outcome, reason: str) -> WalkResult:
        """The result with this goal's cycles and displacement so far."""
        return WalkResult(self._cycle, self.displacement(self._cycle), outcome, reason)
