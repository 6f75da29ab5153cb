"""
The planner's ``walk`` action server (worm_msgs/action/Walk): wiring, the rules in walk.py.

One goal at a time. A new valid goal preempts the running one, as nav2's servers do: the old
goal ends ABORTED with outcome PREEMPTED and the planner's START for the new one is queued (it
replaces the running gait at the next home pose). A cancel is a STOP: the body returns home
along a trajectory and the goal ends CANCELED. A goal the planner would refuse is rejected, its
reason logged.

The goal stays ACCEPTED while it walks and is executed (EXECUTING, then its terminal state) when
it ends: the execute callback then returns the result at once. A coroutine awaiting the end
would be resumed in a busy loop by Jazzy's EventsExecutor (measured: 1.9 s of CPU in 2.0 s).
"""

from __future__ import annotations

import math
from typing import Any, Callable
import uuid

from worm_common import messages, ros
from worm_gait.config import PlannerConfig
from worm_gait.planner import Action, CommandResult, GaitPlanner, GaitRequest
from worm_gait.walk import Outcome, walk_request, WalkGoal, WalkResult


__all__ = ['WALK_TYPE', 'WalkServer']

#: The action's type name.
WALK_TYPE = 'worm_msgs/action/Walk'


def _goal_name(handle: Any) -> str:
    return str(uuid.UUID(bytes=bytes(bytearray(handle.goal_id.uuid))))[:8]


class WalkServer:
    """Serves ``walk`` on ``node`` for the planner the callables give."""

    def __init__(self, node: Any, planner: Callable[[], GaitPlanner],
                 config: Callable[[], PlannerConfig],
                 command: Callable[[GaitRequest, str], CommandResult]) -> None:
        self._node = node
        self._planner, self._config, self._command = planner, config, command
        self._type = messages.get(WALK_TYPE)
        self._handle: Any = None
        self._goal: WalkGoal | None = None
        self._results: dict[bytes, WalkResult] = {}
        self._twin = math.nan
        self._server = ros.ActionServer(
            node, self._type, 'walk', self._execute, goal_callback=self._on_goal,
            handle_accepted_callback=self._on_accepted, cancel_callback=self._on_cancel)
        node.create_subscription(messages.TwinDivergence, 'twin/divergence', self._on_twin, 10)

    @property
    def active(self) -> bool:
        """True while a goal walks."""
        return self._goal is not None

    # --- action callbacks -----------------------------------------------------------------

    def _on_goal(self, goal: Any) -> Any:
        request = walk_request(goal, self._config())
        reason = request if isinstance(request, str) else self._planner().check(request)
        if reason:
            self._node.get_logger().warning(f'walk goal rejected: {reason}')
            return ros.GoalResponse.REJECT
        return ros.GoalResponse.ACCEPT

    def _on_accepted(self, handle: Any) -> None:
        request = walk_request(handle.request, self._config())
        assert not isinstance(request, str)  # checked by _on_goal
        if self._goal is not None:
            self._end(Outcome.PREEMPTED, f'preempted by goal {_goal_name(handle)}')
        result = self._command(request, f'walk goal {_goal_name(handle)}')
        self._handle = handle
        self._goal = WalkGoal(request, started=not self._planner().queued)
        if not result.accepted:     # refused since the goal was checked
            self._end(Outcome.ABORTED, f'refused: {result.reason}')

    def _on_cancel(self, handle: Any) -> Any:
        if handle is not self._handle or self._goal is None:
            return ros.CancelResponse.REJECT
        self._goal.canceling = True
        self._command(GaitRequest(Action.STOP), f'walk goal {_goal_name(handle)} canceled')
        return ros.CancelResponse.ACCEPT

    def _execute(self, handle: Any) -> Any:
        """Called when the goal has ended (see the module docstring): its terminal state."""
        done = self._results.pop(bytes(bytearray(handle.goal_id.uuid)), None)
        if done is None:
            done = WalkResult(0, 0.0, Outcome.ABORTED, 'the goal ended without a result')
        if done.outcome is Outcome.COMPLETED:
            handle.succeed()
        elif done.outcome is Outcome.CANCELED and handle.is_cancel_requested:
            handle.canceled()
        else:
            handle.abort()
        return self._type.Result(cycles_done=done.cycles_done, displacement=done.displacement,
                                 outcome=int(done.outcome), reason=done.reason)

    def _on_twin(self, msg: Any) -> None:
        self._twin = float(msg.rms_total)

    # --- from the planner node ------------------------------------------------------------

    def update(self) -> None:
        """After each planner step: end the goal if the planner says it has ended."""
        if self._goal is None:
            return
        planner = self._planner()
        status = planner.status()
        self._goal.observe(status, planner.queued)
        done = self._goal.outcome(status)
        if done is not None:
            self._finish(done)

    def publish_feedback(self) -> None:
        """Publish the goal's feedback (with each gait/status)."""
        if self._goal is None:
            return
        planner = self._planner()
        fb = self._goal.feedback(planner.status(), planner.cycle_fraction(), self._twin)
        self._handle.publish_feedback(self._type.Feedback(
            state=fb.state, cycle=fb.cycle, phase=fb.phase, phase_progress=fb.phase_progress,
            progress=fb.progress, displacement=fb.displacement,
            twin_divergence=fb.twin_divergence))

    def supersede(self, source: str) -> None:
        """A command from ``source`` took the planner over: the goal ends SUPERSEDED."""
        if self._goal is not None:
            self._end(Outcome.SUPERSEDED, f'superseded by {source}')

    def _end(self, outcome: Outcome, reason: str) -> None:
        assert self._goal is not None
        if self._goal.canceling and outcome is Outcome.PREEMPTED:
            outcome, reason = Outcome.CANCELED, f'canceled; {reason} before reaching home'
        self._finish(self._goal.result(outcome, reason))

    def _finish(self, done: WalkResult) -> None:
        handle, self._handle, self._goal = self._handle, None, None
        line = (f'walk goal {_goal_name(handle)} ended {done.outcome.name}: {done.reason} '
                f'({done.cycles_done} cycle(s), {done.displacement:+.4f} m predicted)')
        if done.outcome in (Outcome.COMPLETED, Outcome.CANCELED):
            self._node.get_logger().info(line)
        else:
            self._node.get_logger().warning(line)
        self._results[bytes(bytearray(handle.goal_id.uuid))] = done
        handle.execute()
