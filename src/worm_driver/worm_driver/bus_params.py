"""
The ``bus`` node's parameter table and how its values become a validated config (no ROS import).

:data:`PARAMETERS` is the one place the node's parameters are declared: one
:class:`~worm_common.parameters.ParameterSpec` per :class:`~worm_driver.config.BusConfig`
field, its default taken from the dataclass, its description from :data:`DESCRIPTIONS`; the
joint set (``ids``, ``joint_names``) is read-only. :func:`config_from` builds the start-up config,
:func:`reconfigure` a run-time one; both raise :class:`~worm_driver.errors.DriverConfigError`
naming the bad value. :data:`MOTOR_PARAMETERS` is the run-time motor request
``motor_speeds`` (not configuration: zero at start-up, it lasts ``motor_timeout`` s), read by
:func:`motor_speeds_from`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import fields, replace
import math
from typing import Any

from worm_common.parameters import ParameterSpec, plain, specs_for
from worm_driver.config import BusConfig, FIXED_WHILE_RUNNING
from worm_driver.errors import DriverConfigError


__all__ = ['DESCRIPTIONS', 'MOTOR_PARAMETERS', 'PARAMETERS', 'RUNTIME', 'config_from',
           'motor_speeds_from', 'reconfigure']

DESCRIPTIONS = {
    'port': 'serial port of the LX-16A bus adapter',
    'baud': 'baud rate of the bus',
    'ids': 'servo bus ID of each joint, in joint order',
    'joint_names': 'joint names in robot order (head first)',
    'homes': 'servo units at joint angle 0, per joint',
    'directions': 'sign of joint angle per servo unit (+1 or -1), per joint',
    'lower_limits': 'lower joint limit [rad], per joint',
    'upper_limits': 'upper joint limit [rad], per joint',
    'clamp': 'clamp commands outside the limits (with a warning) instead of refusing them',
    'read_rate': 'position read and joint_states rate [Hz]',
    'telemetry_rate': 'temperature, voltage and load read and servo_states rate [Hz]',
    'move_time': 'move time policy: elapsed (time since the previous command) or fixed',
    'move_time_ms': 'move time of fixed moves and of the first move after idle [ms]',
    'move_time_min_ms': 'shortest elapsed move time [ms]',
    'move_time_max_ms': 'longest elapsed move time [ms]',
    'first_move_speed': 'fastest first move after idle, watchdog or reconnect [rad/s]',
    'watchdog_timeout': 'seconds without joint_commands before on_timeout applies',
    'on_timeout': 'on watchdog timeout: hold (MOVE_STOP) or unload (torque off)',
    'on_shutdown': 'at shutdown: hold (MOVE_STOP) or unload (torque off)',
    'echo': 'adapter echo: off (USB/TTL board), on (one-wire adapter) or auto',
    'timeout': 'reply timeout of one attempt [s]',
    'min_timeout': 'shortest reply timeout once reply times are measured [s]',
    'retries': 'extra attempts of a failed read',
    'temperature_warn': 'servo temperature WARN threshold [degC]',
    'temperature_error': 'servo temperature that unloads the servo and reports ERROR [degC]',
    'voltage_min': 'lowest servo supply voltage; below it the servo is unloaded [V]',
    'voltage_max': 'highest servo supply voltage; above it the servo is unloaded [V]',
    'voltage_warn_margin': 'WARN below voltage_min + this margin [V]',
    'stale_after': 'servo data older than this is STALE on /diagnostics [s]',
    'missing_after': 'consecutive failed reads after which a servo is reported missing',
    'missing_retry': 'seconds between single-attempt retries of a missing servo',
    'reconnect_min': 'first reconnect delay after the port is lost [s]',
    'reconnect_max': 'longest reconnect delay (the delay doubles up to it) [s]',
    'motor_speed_max': 'fastest motor-mode speed motor_speeds may ask for [rad/s]',
    'motor_timeout': 'seconds a motor_speeds setting lasts unless set again; then motors stop',
}

#: Parameters that may change at run time (BusDriver.reconfigure applies them; a new port or
#: baud reconnects): all but the joint set (ids, joint_names), which is read-only.
RUNTIME = frozenset(f.name for f in fields(BusConfig)) - FIXED_WHILE_RUNNING

#: Every parameter, in BusConfig order, with its default.
PARAMETERS: tuple[ParameterSpec, ...] = specs_for(BusConfig(), DESCRIPTIONS,
                                                  read_only=FIXED_WHILE_RUNNING)


#: The motor-mode request: one speed per joint [rad/s], 0 = position mode (the default).
MOTOR_PARAMETERS: tuple[ParameterSpec, ...] = (ParameterSpec(
    'motor_speeds', [0.0] * len(BusConfig().ids),
    'motor-mode speed per joint [rad/s], 0 = position mode; set it again within motor_timeout '
    's to keep turning'),)


def motor_speeds_from(values: Mapping[str, Any], startup: bool = False) -> tuple[float, ...]:
    """``motor_speeds`` as floats; DriverConfigError if not numbers, or nonzero at start-up."""
    raw = plain(values['motor_speeds'])
    try:
        speeds = tuple(float(v) for v in raw)
    except (TypeError, ValueError) as err:
        raise DriverConfigError(f'motor_speeds {raw!r} must be numbers [rad/s]') from err
    if startup and any(v != 0.0 or not math.isfinite(v) for v in speeds):
        raise DriverConfigError(f'motor_speeds {list(speeds)} must be 0 at start-up (set them '
                                'at run time, within motor_timeout of each other)')
    return speeds


def config_from(values: Mapping[str, Any]) -> BusConfig:
    """A validated config from parameter values; DriverConfigError names the bad value."""
    try:
        return BusConfig.from_parameters({k: plain(v) for k, v in values.items()})
    except TypeError as err:
        raise DriverConfigError(f'bad bus parameter: {err}') from err


def reconfigure(config: BusConfig, changes: Mapping[str, Any]) -> BusConfig:
    """
    ``config`` with run-time ``changes``; DriverConfigError if one is read-only or invalid.

    Pure, and only validates: the node hands the result to :meth:`BusDriver.reconfigure`, which
    may still refuse it (a port that cannot be opened).
    """
    fixed = sorted(set(changes) - RUNTIME)
    if fixed:
        raise DriverConfigError(f'parameter(s) {", ".join(fixed)} are read-only at run time')
    try:
        return replace(config, **{k: plain(v) for k, v in changes.items()})
    except TypeError as err:
        raise DriverConfigError(f'bad bus parameter: {err}') from err
