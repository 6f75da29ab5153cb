"""
Value types of the gait planner: actions, states, requests, results, setpoints, status.

The integer values of :class:`Action` and :class:`PlannerState` are those of worm_msgs'
GaitCommand and GaitStatus constants, so the ROS node copies them across unchanged.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from enum import IntEnum


__all__ = ['Action', 'CommandResult', 'GaitRequest', 'PlannerState', 'PlannerStatus', 'Setpoint']


class Action(IntEnum):
    """What a command asks for (GaitCommand.action)."""

    START = 1
    STOP = 2
    PAUSE = 3
    RESUME = 4


class PlannerState(IntEnum):
    """What the planner is doing (GaitStatus.state)."""

    IDLE = 0
    RUNNING = 1
    PAUSED = 2
    STOPPING = 3
    HALTED = 4


@dataclass(frozen=True)
class GaitRequest:
    """
    A command to the planner (the fields of GaitCommand).

    ``step_length`` η [m] > 0, ``phase_time`` [s] per transition > 0, ``cycles`` (0 = until
    stopped), ``direction`` +1 head-forward / −1 tail-forward (0 means +1), ``stop_distance`` [m]
    (0 = off). STOP, PAUSE and RESUME ignore everything but ``action``.
    """

    action: int
    step_length: float = 0.0
    phase_time: float = 1.0
    cycles: int = 0
    direction: int = 1
    stop_distance: float = 0.0


@dataclass(frozen=True)
class CommandResult:
    """Whether a command was accepted; ``reason`` says why not, ``note`` what happens next."""

    accepted: bool
    state: PlannerState
    reason: str = ''
    note: str = ''


@dataclass(frozen=True)
class Setpoint:
    """Desired joint positions [rad], velocities [rad/s] and accelerations [rad/s²], by name."""

    names: tuple[str, ...]
    positions: tuple[float, ...]
    velocities: tuple[float, ...]
    accelerations: tuple[float, ...]


@dataclass(frozen=True)
class PlannerStatus:
    """The planner's state (the fields of GaitStatus); θ [rad] and η [m] of the active gait."""

    state: PlannerState
    cycle: int
    cycles_requested: int
    phase: str
    phase_progress: float
    hump_angle: float
    step_length: float
    reason: str

    def milestone(self) -> PlannerStatus:
        """This status without its phase progress (the node sends gait/status when it changes)."""
        return replace(self, phase_progress=0.0)
