"""
The controller node's parameter table and how its values become a validated config (no ROS import).

:data:`PARAMETERS` is the one place the node's parameters are declared: rows over the
``ControllerConfig`` defaults where a parameter is a config field (law, mode, boundary, memory,
stale_timeout, use_model, the read-only joint_names); the others convert: ``rate`` [Hz] is
1 / ``period`` (0.1 … 1000 Hz), a gain has one scalar default for every joint and accepts a
scalar or one value per joint (dynamic typing), and a limit of 0 means none. :func:`config_from`
builds the start-up config, :func:`reconfigure` a run-time one, and :func:`make_controller` the
core for a config. The table loads without a runtime (``worm_common.parameters`` declares it).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
import math
from typing import Any

from worm_common.parameters import ParameterSpec, plain, specs_for
from worm_control.config import ControllerConfig
from worm_control.controller import Controller
from worm_control.errors import ConfigError
from worm_description.errors import ParameterError
from worm_description.robot import default_robot, RobotParameters


__all__ = ['GAINS', 'LIMITS', 'PARAMETERS', 'RATE_RANGE', 'READ_ONLY', 'config_from',
           'config_value', 'make_controller', 'reconfigure']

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
#: Fixed after start-up: the joint set.
READ_ONLY = ('joint_names',)


def _table() -> tuple[ParameterSpec, ...]:
    rows = {s.name: s for s in specs_for(_DEFAULTS, _DESCRIPTIONS, only=_FIELDS,
                                         read_only=READ_ONLY)}
    rows['rate'] = ParameterSpec('rate', 1.0 / _DEFAULTS.period, _DESCRIPTIONS['rate'],
                                 range=RATE_RANGE)
    for name in GAINS:
        rows[name] = ParameterSpec(name, getattr(_DEFAULTS, name)[0], _DESCRIPTIONS[name],
                                   dynamic=True)
    for name in LIMITS:
        rows[name] = ParameterSpec(name, 0.0, _DESCRIPTIONS[name], dynamic=True)
    return tuple(rows[name] for name in _DESCRIPTIONS)


#: Every parameter of the controller node, in declaration order.
PARAMETERS = _table()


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


def _robot(names: Sequence[str]) -> RobotParameters:
    """The robot with its joints named ``names``; ConfigError if it has another joint count."""
    robot = default_robot()
    if tuple(names) == robot.joint_names:
        return robot
    try:
        return robot.with_overrides({'joint_names': list(names)})
    except ParameterError as err:
        raise ConfigError(str(err)) from err


def config_from(values: Mapping[str, Any]) -> ControllerConfig:
    """
    A validated config from parameter values; ConfigError names the bad value.

    ``joint_names`` other than the robot's rename the robot's joints (the same count: the joint
    limits and the smc model are the robot's).
    """
    robot = _robot(values.get('joint_names', default_robot().joint_names))
    fields = dict(config_value(n, v) for n, v in values.items() if n != 'joint_names')
    try:
        return ControllerConfig.create(robot, **fields)
    except TypeError as err:
        raise ConfigError(f'bad controller parameter: {err}') from err


def reconfigure(config: ControllerConfig, changes: Mapping[str, Any]) -> ControllerConfig:
    """
    ``config`` with run-time ``changes``; ConfigError if one is read-only or invalid.

    Only validates: the node hands the result to :meth:`Controller.reconfigure`, which may still
    refuse it (a law it cannot build).
    """
    fixed = [name for name in READ_ONLY if name in changes]
    if fixed:
        raise ConfigError(f'parameter(s) {", ".join(fixed)} are read-only at run time')
    try:
        return config.with_update(dict(config_value(n, v) for n, v in changes.items()))
    except TypeError as err:
        raise ConfigError(f'bad controller parameter: {err}') from err


def make_controller(config: ControllerConfig) -> Controller:
    """The core for ``config``, on the robot with the config's joint names."""
    return Controller(config, _robot(config.joint_names))
