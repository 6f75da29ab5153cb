"""
The planner node's parameter table and how its values become a validated config (no ROS import).

:data:`PARAMETERS` is the one place the node's parameters are declared: one row per
:class:`~worm_gait.config.PlannerConfig` field, its default taken from the dataclass, its
description from :data:`DESCRIPTIONS`; the start-up gait is read-only. :func:`config_from` builds
the start-up config, :func:`reconfigure` a run-time one, and :func:`make_planner` the core for a
config. The parameters that rebuild the core change only while it is IDLE (:func:`rebuilds`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import fields, replace
from typing import Any

from worm_common.parameters import specs_for
from worm_description.robot import default_robot
from worm_gait.config import PlannerConfig, PROFILES, TRANSITIONS
from worm_gait.errors import GaitParameterError
from worm_gait.planner import GaitPlanner, PlannerState


__all__ = ['DESCRIPTIONS', 'PARAMETERS', 'READ_ONLY', 'REBUILD', 'config_from', 'make_planner',
           'rebuilds', 'reconfigure']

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
#: Every parameter, in PlannerConfig order, with its default.
PARAMETERS = specs_for(PlannerConfig(), DESCRIPTIONS, read_only=READ_ONLY)


def config_from(values: Mapping[str, Any]) -> PlannerConfig:
    """A validated config from parameter values; GaitParameterError names the bad value."""
    given = {f.name: values[f.name] for f in fields(PlannerConfig) if f.name in values}
    try:
        return PlannerConfig(**given)
    except TypeError as err:
        raise GaitParameterError(f'bad planner parameter: {err}') from err


def reconfigure(config: PlannerConfig, changes: Mapping[str, Any]) -> PlannerConfig:
    """
    ``config`` with run-time ``changes``; GaitParameterError if one is read-only or invalid.

    Only validates: whether the new config may rebuild the core now is :func:`rebuilds`.
    """
    fixed = [name for name in READ_ONLY if name in changes]
    if fixed:
        raise GaitParameterError(f'parameter(s) {", ".join(fixed)} are read-only at run time '
                                 '(gait/command starts gaits)')
    try:
        return replace(config, **changes)
    except TypeError as err:
        raise GaitParameterError(f'bad planner parameter: {err}') from err


def rebuilds(old: PlannerConfig, new: PlannerConfig, state: PlannerState) -> bool:
    """
    Whether ``new`` changes a parameter that rebuilds the core (:data:`REBUILD`).

    Raises GaitParameterError if it does while ``state`` is not IDLE: the update is refused.
    """
    changed = [name for name in REBUILD if getattr(new, name) != getattr(old, name)]
    if changed and state is not PlannerState.IDLE:
        raise GaitParameterError(f'{", ".join(changed)} can change only while the '
                                 f'planner is IDLE; it is {state.name}')
    return bool(changed)


def make_planner(config: PlannerConfig) -> GaitPlanner:
    """The core for ``config``; ParameterError if the joint names do not fit the robot."""
    robot = default_robot().with_overrides({'joint_names': list(config.joint_names)})
    return GaitPlanner(robot, PROFILES[config.trajectory], config.stop_time,
                       TRANSITIONS[config.transition])
