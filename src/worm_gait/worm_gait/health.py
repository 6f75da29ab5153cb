"""The planner's health rule (pure): its status as one ``/diagnostics`` record."""

from __future__ import annotations

from worm_description.health import Health, Level
from worm_gait.planner import PlannerState, PlannerStatus


__all__ = ['HARDWARE_ID', 'NAME', 'planner_health']

#: Status name (the node prefixes its own name) and hardware id of the planner's record.
NAME = 'gait planner'
HARDWARE_ID = 'worm_gait'


def planner_health(status: PlannerStatus, error: str = '') -> Health:
    """
    The planner's diagnostic status: level, message and key/values state, cycle, phase, reason.

    ERROR with ``error`` (a core error in the node's timer); WARN if halted or if the last
    command was refused; else OK, the message naming the state.
    """
    values = {'state': status.state.name, 'cycle': status.cycle, 'phase': status.phase,
              'reason': status.reason}
    if error:
        level, message = Level.ERROR, error
    elif status.state is PlannerState.HALTED:
        level, message = Level.WARN, f'halted: {status.reason}'
    elif status.reason:
        level, message = Level.WARN, f'last command refused: {status.reason}'
    else:
        level, message = Level.OK, status.state.name.lower()
    return Health.of(NAME, level, message, values, HARDWARE_ID)
