"""
The rules the controller node applies around the core: which stamp to trust, and its health.

Pure and clock-free like the core: times are seconds from the node's clock. ``trusted_stamp``
picks the time an input is taken at; ``status_after`` / ``failed_status`` track the one-line
status of the control loop from each update; ``control_health`` is the ``/diagnostics`` rule
(the diagnostic_updater pattern: a pure function returning a :class:`Health`). The clock-jump
rule is :meth:`worm_control.controller.Controller.observe_clock` (it resets the core).
"""

from __future__ import annotations

from dataclasses import dataclass

from worm_control.config import ControllerConfig
from worm_control.controller import ControlOutput
from worm_description.health import Health, Level


__all__ = ['STAMP_LEAD', 'STAMP_TRUST', 'STARTING', 'Status', 'control_health',
           'failed_status', 'status_after', 'trusted_stamp']

#: Header stamps older than this against the node clock are not trusted [s].
STAMP_TRUST = 1.0
#: Header stamps at most this far ahead of the node clock are trusted [s] (rounding, not skew).
STAMP_LEAD = 1e-3


def trusted_stamp(stamped: float, now: float, trust: float = STAMP_TRUST) -> float:
    """
    The time an input is taken at: its header stamp ``stamped``, else the receive time ``now``.

    The stamp is the sample time (the bus stamps at the read). A stamp of zero (not stamped),
    ahead of ``now`` or more than ``trust`` seconds behind it comes from another clock (a sim
    publishing its own time to a wall-clock node): ``now`` is used instead.
    """
    if stamped > 0.0 and now - trust < stamped <= now + STAMP_LEAD:
        return stamped
    return now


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
                   refused_states: int, hardware_id: str = '') -> Health:
    """The ``joint control`` diagnostic: the status, law, mode, rate and refused-input counts."""
    values = {'law': config.law, 'mode': config.mode, 'rate [Hz]': f'{1.0 / config.period:g}',
              'refused setpoints': refused_setpoints, 'refused states': refused_states}
    return Health.of('joint control', status.level, status.message, values, hardware_id)
