"""
The planner node's parameters: :class:`PlannerNodeConfig` and its table, written once.

Each parameter is a field of the frozen config (its default) and a line of
:data:`DESCRIPTIONS`; :data:`SPECS` is built over them. No ROS import: the node declares the
table with ``worm_common.parameters.declare`` and routes updates through :func:`reconfigure`,
which keeps the rule that the parameters rebuilding the core change only while it is IDLE.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, fields, replace
import math
from typing import Any

from worm_common.parameters import specs_for
from worm_description.checks import check_joint_names, check_rate
from worm_description.robot import default_robot
from worm_gait.errors import GaitParameterError
from worm_gait.planner import GaitPlanner
from worm_gait.planner_types import Action, GaitRequest, PlannerState
from worm_gait.trajectory import Profile
from worm_gait.transitions import Transition


__all__ = ['DESCRIPTIONS', 'PlannerNodeConfig', 'READ_ONLY', 'REBUILD', 'SPECS', 'build',
           'make_planner', 'reconfigure']

_PROFILES = {'cubic': Profile.CUBIC, 'quintic': Profile.QUINTIC}
_TRANSITIONS = {'joint': Transition.JOINT, 'anchored': Transition.ANCHORED}


@dataclass(frozen=True)
class PlannerNodeConfig:
    """The node's parameters; ``__post_init__`` raises GaitParameterError naming a bad value."""

    rate: float = 50.0
    status_rate: float = 5.0
    joint_names: tuple[str, ...] = default_robot().joint_names
    trajectory: str = 'cubic'
    transition: str = 'joint'
    stop_time: float = 1.0
    start: bool = False
    step_length: float = 0.02
    phase_time: float = 1.0
    cycles: int = 0
    direction: int = 1
    stop_distance: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, 'joint_names', tuple(self.joint_names))
        check_rate('rate', self.rate, 1000.0, GaitParameterError)
        check_rate('status_rate', self.status_rate, 100.0, GaitParameterError)
        check_joint_names(self.joint_names, GaitParameterError)
        if self.trajectory not in _PROFILES:
            raise GaitParameterError(
                f'trajectory {self.trajectory!r} must be one of {", ".join(_PROFILES)}')
        if self.transition not in _TRANSITIONS:
            raise GaitParameterError(
                f'transition {self.transition!r} must be one of {", ".join(_TRANSITIONS)}')
        if not (math.isfinite(self.stop_time) and self.stop_time > 0):
            raise GaitParameterError(f'stop_time {self.stop_time} s must be finite and > 0')

    def startup_request(self) -> GaitRequest:
        """The START command the start-up parameters describe (the core validates it)."""
        return GaitRequest(Action.START, self.step_length, self.phase_time, self.cycles,
                           self.direction, self.stop_distance)


DESCRIPTIONS = {
    'rate': 'joint_setpoints publishing rate [Hz], (0, 1000]',
    'status_rate': 'periodic gait/status rate [Hz] (it is also sent on every change)',
    'joint_names': 'joint names, head end first (one per joint of the robot); IDLE only',
    'trajectory': 'transition polynomial: cubic (thesis eq. 4.49) or quintic; IDLE only',
    'transition': 'joint paths between key poses: joint (thesis, uniform) or anchored '
                  '(footprint-keeping shifts, extension unrolled from the moving end); IDLE only',
    'stop_time': 'least duration of a return home [s]; IDLE only',
    'start': 'start the gait below at start-up (read-only; use gait/command at run time)',
    'step_length': 'start-up gait: step length eta [m] (read-only)',
    'phase_time': 'start-up gait: duration of each transition [s] (read-only)',
    'cycles': 'start-up gait: number of cycles, 0 = until stopped (read-only)',
    'direction': 'start-up gait: 1 head-forward, -1 tail-forward (read-only)',
    'stop_distance': 'start-up gait: halt below this range reading [m], 0 = off (read-only)',
}
#: The start-up gait: fixed after start-up (at run time, gait/command starts gaits).
READ_ONLY = ('start', 'step_length', 'phase_time', 'cycles', 'direction', 'stop_distance')
#: Parameters that rebuild the core; they may change only while the planner is IDLE.
REBUILD = ('joint_names', 'trajectory', 'transition', 'stop_time')
SPECS = specs_for(PlannerNodeConfig(), DESCRIPTIONS, read_only=READ_ONLY)


def build(values: Mapping[str, Any]) -> PlannerNodeConfig:
    """The config of the declared values (GaitParameterError names a bad one)."""
    return PlannerNodeConfig(**{f.name: values[f.name] for f in fields(PlannerNodeConfig)
                                if f.name in values})


def make_planner(config: PlannerNodeConfig) -> GaitPlanner:
    """The core for ``config``; ParameterError if the joint names do not fit the robot."""
    robot = default_robot().with_overrides({'joint_names': list(config.joint_names)})
    return GaitPlanner(robot, _PROFILES[config.trajectory], config.stop_time,
                       _TRANSITIONS[config.transition])


def reconfigure(config: PlannerNodeConfig, changes: Mapping[str, Any],
                state: PlannerState) -> tuple[PlannerNodeConfig, GaitPlanner | None]:
    """
    ``config`` with ``changes``, and the new core if they rebuild it (else None).

    Raises GaitParameterError for a bad value or for a rebuild unless ``state`` is IDLE, and
    ParameterError if the joint names do not fit the robot: the update is then refused.
    """
    new = replace(config, **changes)
    rebuild = [n for n in REBUILD if getattr(new, n) != getattr(config, n)]
    if rebuild and state is not PlannerState.IDLE:
        raise GaitParameterError(f'{", ".join(rebuild)} can change only while the '
                                 f'planner is IDLE; it is {state.name}')
    return new, (make_planner(new) if rebuild else None)
