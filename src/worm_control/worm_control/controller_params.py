"""
The controller node's parameters as one table, and the controller built from their values.

Rows over the ``ControllerConfig`` defaults where a parameter is a config field (law, mode,
boundary, memory, stale_timeout, use_model, the read-only joint_names); the others convert:
``rate`` [Hz] is 1 / ``period`` (0.1 … 1000 Hz), a gain has one scalar default for every joint
and accepts a scalar or one value per joint (dynamic typing), and a limit of 0 means none. No ROS
import: the table loads without a runtime (``worm_common.parameters`` declares it on a node).
"""

from __future__ import annotations

from collections.abc import Mapping
import math
from typing import Any

from worm_common.parameters import ParameterSpec, plain, specs_for
from worm_control.config import ControllerConfig
from worm_control.controller import Controller
from worm_control.errors import ConfigError
from worm_description.robot import default_robot


__all__ = ['GAINS', 'LIMITS', 'RATE_RANGE', 'SPECS', 'build_controller',
           'config_changes', 'config_value']

_DEFAULTS = ControllerConfig.create()
_GAIN = 'scalar (every joint) or one value per joint'
#: Per-joint gains: one scalar default, a scalar or a list at run time.
GAINS = ('kp', 'kd', 'ki', 'lam', 'mu', 'beta', 'ks')
#: Per-joint limits: 0 (or an empty list) = none.
LIMITS = ('output_limit', 'integral_limit')
#: Accepted control rates [Hz].
RATE_RANGE = (0.1, 1000.0)
_DESCRIPTIONS = {
    'law': 'control law: pd, pid, fpid or smc',
    'mode': 'servo (position targets θd + u) or torque (efforts, sim)',
    'rate': 'control and joint_commands rate [Hz]',
    'kp': f'proportional gain K_p, {_GAIN}',
    'kd': f'derivative gain K_d (K_v of PD), {_GAIN}',
    'ki': f'integral gain K_i (pid, fpid), {_GAIN}',
    'lam': f'fpid integral order λ, {_GAIN}',
    'mu': f'fpid derivative order μ, {_GAIN}',
    'beta': f'smc sliding-surface slope β [1/s], {_GAIN}',
    'ks': f'smc switching gain K_s, {_GAIN}',
    'boundary': 'smc boundary layer ξ (0 = sign)',
    'memory': 'fpid Grünwald–Letnikov memory [samples]',
    'output_limit': f'|u| limit [rad or N·m], {_GAIN}; 0 = none',
    'integral_limit': f'|integral term| limit (pid, fpid), {_GAIN}; 0 = none',
    'stale_timeout': 'joint_states older than this [s] hold the last command',
    'use_model': 'smc in torque mode uses the chain model for τ_eq',
    'joint_names': 'joint names in robot order (head first)',
}
#: Parameters that are config fields of the same name and default.
_FIELDS = ('law', 'mode', 'boundary', 'memory', 'stale_timeout', 'use_model', 'joint_names')


def _specs() -> tuple[ParameterSpec, ...]:
    rows = {s.name: s for s in specs_for(_DEFAULTS, _DESCRIPTIONS, only=_FIELDS,
                                         read_only=('joint_names',))}
    rows['rate'] = ParameterSpec('rate', 1.0 / _DEFAULTS.period, _DESCRIPTIONS['rate'],
                                 range=RATE_RANGE)
    for name in GAINS:
        rows[name] = ParameterSpec(name, getattr(_DEFAULTS, name)[0], _DESCRIPTIONS[name],
                                   dynamic=True)
    for name in LIMITS:
        rows[name] = ParameterSpec(name, 0.0, _DESCRIPTIONS[name], dynamic=True)
    return tuple(rows[name] for name in _DESCRIPTIONS)


#: Every parameter of the controller node, in declaration order.
SPECS = _specs()


def config_value(name: str, value: Any) -> tuple[str, Any]:
    """The (config field, value) of parameter ``name``; ConfigError if it cannot convert."""
    value = plain(value)
    if isinstance(value, tuple):
        value = [float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else v
                 for v in value]
    if name == 'rate':
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
            raise ConfigError(f'rate {value!r} must be a finite number > 0 [Hz]')
        return 'period', 1.0 / value
    if name in LIMITS and value in (0, 0.0, []):
        return name, None
    return name, value


def config_changes(changes: Mapping[str, Any]) -> dict[str, Any]:
    """Config-field changes for run-time parameter ``changes``; ConfigError if one is refused."""
    if 'joint_names' in changes:
        raise ConfigError('joint_names is read-only')
    return dict(config_value(name, value) for name, value in changes.items())


def build_controller(values: Mapping[str, Any]) -> Controller:
    """
    The controller for the start-up ``values`` of :data:`SPECS`; ConfigError naming a bad one.

    ``joint_names`` other than the robot's rename the robot's joints (same count for the smc
    model).
    """
    robot = default_robot()
    names = tuple(values['joint_names'])
    if names != robot.joint_names:
        robot = robot.with_overrides({'joint_names': names})
    fields = dict(config_value(n, v) for n, v in values.items() if n != 'joint_names')
    return Controller(ControllerConfig.create(robot, **fields), robot)
