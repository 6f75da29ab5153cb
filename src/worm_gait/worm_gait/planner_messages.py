"""
Translation between the planner core's values and ROS messages, for the planner node.

``worm_common.messages`` is imported when a builder is called, so this module loads without a
ROS runtime; :func:`request_of` reads any object with GaitCommand's fields. Stamps are node-clock
nanoseconds, written by ``worm_common.stamps``.
"""

from __future__ import annotations

from typing import Any

from worm_common.stamps import stamp_header
from worm_gait.planner import Action, CommandResult, GaitRequest, PlannerStatus, Setpoint


__all__ = ['command_line', 'request_of', 'setpoint_msg', 'status_msg']


def request_of(msg: Any) -> GaitRequest:
    """The core's request for a worm_msgs/GaitCommand (values copied, not checked)."""
    return GaitRequest(int(msg.action), float(msg.step_length), float(msg.phase_time),
                       int(msg.cycles), int(msg.direction), float(msg.stop_distance))


def command_line(source: str, request: GaitRequest, result: CommandResult) -> str:
    """The log line of a command's outcome: '<source>: START accepted' or '… refused: why'."""
    try:
        action = Action(request.action).name
    except ValueError:
        action = f'action {request.action}'
    if not result.accepted:
        return f'{source}: {action} refused: {result.reason}'
    return f'{source}: {action} accepted' + (f' ({result.note})' if result.note else '')


def setpoint_msg(setpoint: Setpoint, ns: int) -> Any:
    """sensor_msgs/JointState (name, position, velocity) stamped ``ns``."""
    from worm_common import messages
    msg = messages.JointState(name=list(setpoint.names), position=list(setpoint.positions),
                              velocity=list(setpoint.velocities))
    return stamp_header(msg, ns)


def status_msg(status: PlannerStatus, ns: int) -> Any:
    """worm_msgs/GaitStatus of the core's status, stamped ``ns``."""
    from worm_common import messages
    msg = messages.GaitStatus(
        state=int(status.state), cycle=status.cycle, cycles_requested=status.cycles_requested,
        phase=status.phase, phase_progress=float(status.phase_progress),
        hump_angle=float(status.hump_angle), step_length=float(status.step_length),
        reason=status.reason)
    return stamp_header(msg, ns)
