"""
The controller's health rules (pure): the control loop's status and its ``/diagnostics`` record.

Clock-free like the core: ``status_after`` / ``failed_status`` track the one-line status of the
control loop from each update; ``control_health`` is the ``/diagnostics`` rule (the
diagnostic_updater pattern: a pure function returning a :class:`Health`).
"""

from __future__ import annotations

from dataclasses import dataclass

from worm_control.config import ControllerConfig
from worm_control.controller import ControlOutput
from worm_control.joint_trajectory import JointTrajectory
from worm_description.health import Health, Level


__all__ = ['STARTING', 'Status', 'control_health', 'failed_status', 'status_after',
           'trajectory_state']


@dataclass(frozen=True)
class Status:
    """The control loop's state in one line: a diagnostic level and a message."""

    level: Level
    message: str


#: Before the first control step.
STARTING = Status(Level.OK, 'starting')


def status_after(out: ControlOutput, previous: Status) -> Status:
    """
    The status after an update: WARN waiting (no command yet) or stale, OK running.

    An update that holds a command without being stale (time did not advance) keeps
    ``previous``.
    """
    if out.command is None:
        return Status(Level.WARN, f'waiting: {out.reason}')
    if out.stale:
        return Status(Level.WARN, out.reason)
    if out.ready:
        return Status(Level.OK, 'running')
    return previous


def failed_status(err: Exception) -> Status:
    """ERROR: a control step raised ``err``."""
    return Status(Level.ERROR, f'control step failed: {err}')


def control_health(status: Status, config: ControllerConfig, refused_setpoints: int,
                   refused_states: int, hardware_id: str = '', refused_trajectories: int = 0,
                   trajectory: str = 'none') -> Health:
    """
    The ``joint control`` diagnostic: the status, law, mode, rate and refused-input counts.

    ``trajectory`` says what a joint trajectory does (``trajectory_state``).
    """
    values = {'law': config.law, 'mode': config.mode, 'rate [Hz]': f'{1.0 / config.period:g}',
              'refused setpoints': refused_setpoints, 'refused states': refused_states,
              'refused trajectories': refused_trajectories, 'trajectory': trajectory}
    return Health.of('joint control', status.level, status.message, values, hardware_id)


def trajectory_state(running: JointTrajectory | None, pending: JointTrajectory | None,
                     now: float) -> str:
    """``none``, or the running trajectory's joints and time left, and any pending one."""
    parts = []
    if running is not None:
        parts.append(f'running {", ".join(running.names)}: {max(running.end - now, 0.0):.3f} '
                     's left')
    if pending is not None:
        parts.append(f'pending {", ".join(pending.names)}: starts in '
                     f'{max(pending.start - now, 0.0):.3f} s')
    return '; '.join(parts) or 'none'
