"""
The planner's configuration: one frozen, validated dataclass (no ROS import).

:class:`PlannerConfig` holds what the planner node runs with: its rates, the joint names, the
core's trajectory profile, transition and stop time, and the start-up gait. ``__post_init__``
refuses an invalid value with a GaitParameterError naming it. The parameter table is built over
its fields (:mod:`worm_gait.planner_params`), so a default is written once, here.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

from worm_description.checks import check_joint_names, check_rate
from worm_description.robot import default_robot
from worm_gait.errors import GaitParameterError
from worm_gait.planner import Action, GaitRequest
from worm_gait.trajectory import Profile
from worm_gait.transitions import Transition


__all__ = ['PROFILES', 'PlannerConfig', 'TRANSITIONS']

#: The ``trajectory`` names and the profiles they select.
PROFILES = {'cubic': Profile.CUBIC, 'quintic': Profile.QUINTIC}
#: The ``transition`` names and the joint paths they select.
TRANSITIONS = {'joint': Transition.JOINT, 'anchored': Transition.ANCHORED}


@dataclass(frozen=True)
class PlannerConfig:
    """The planner node's parameters; ``__post_init__`` raises GaitParameterError naming one."""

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
        if self.trajectory not in PROFILES:
            raise GaitParameterError(
                f'trajectory {self.trajectory!r} must be one of {", ".join(PROFILES)}')
        if self.transition not in TRANSITIONS:
            raise GaitParameterError(
                f'transition {self.transition!r} must be one of {", ".join(TRANSITIONS)}')
        if not (math.isfinite(self.stop_time) and self.stop_time > 0):
            raise GaitParameterError(f'stop_time {self.stop_time} s must be finite and > 0')

    def startup_request(self) -> GaitRequest:
        """The START command the start-up parameters describe (the core validates it)."""
        return GaitRequest(Action.START, self.step_length, self.phase_time, self.cycles,
                           self.direction, self.stop_distance)
