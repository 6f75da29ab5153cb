"""
Glue of the ``bus`` node: its parameter table, and core values → ROS messages.

No rclpy import: message classes come from ``worm_common.messages``, imported when a builder is
called (not at import), so this module loads without ROS or DDS and the functions run on either
backend. :data:`PARAMETERS` is the one place the node's parameters are declared (name,
default from :class:`~worm_driver.config.DriverConfig`, description, whether it may change at
run time); :func:`config_from` and :func:`reconfigure` turn parameter values into a validated
config.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, fields, replace
from enum import Enum
import logging
import math
from typing import Any

from worm_driver.config import DriverConfig, FIXED_WHILE_RUNNING
from worm_driver.driver_types import JointStateSample
from worm_driver.errors import DriverConfigError
from worm_driver.health import Health, HealthLimits, Level, servo_health, ServoStatus
from worm_driver.mapping import JointMapping


__all__ = ['PARAMETERS', 'RUNTIME', 'BusParameter', 'ForwardHandler', 'config_from',
           'diagnostic_array', 'joint_state_msg', 'reconfigure', 'servo_states_msg']

_DESCRIPTIONS = {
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
}

#: Parameters that may change at run time (BusDriver.reconfigure applies them; a new port or
#: baud reconnects): all but the joint set (ids, joint_names), which is read-only.
RUNTIME = frozenset(f.name for f in fields(DriverConfig)) - FIXED_WHILE_RUNNING


@dataclass(frozen=True)
class BusParameter:
    """One ROS parameter of the bus node."""

    name: str
    default: Any
    description: str
    runtime: bool


def _ros_default(value: Any) -> Any:
    if isinstance(value, Enum):
        return value.value
    if isinstance(value, tuple):
        return list(value)
    return value


def _parameters() -> tuple[BusParameter, ...]:
    defaults = DriverConfig()
    return tuple(BusParameter(f.name, _ros_default(getattr(defaults, f.name)),
                              _DESCRIPTIONS[f.name], f.name in RUNTIME)
                 for f in fields(DriverConfig))


#: Every parameter, in DriverConfig order, with its default.
PARAMETERS = _parameters()


def _plain(value: Any) -> Any:
    """ROS parameter value → plain Python (rclpy gives array.array for numeric arrays)."""
    if isinstance(value, (list, tuple)) or type(value).__name__ == 'array':
        return tuple(value)
    return value


def config_from(values: Mapping[str, Any]) -> DriverConfig:
    """A validated config from parameter values; DriverConfigError names the bad value."""
    try:
        return DriverConfig.from_parameters({k: _plain(v) for k, v in values.items()})
    except TypeError as err:
        raise DriverConfigError(f'bad bus parameter: {err}') from err


def reconfigure(config: DriverConfig, changes: Mapping[str, Any]) -> DriverConfig:
    """
    ``config`` with run-time ``changes``; DriverConfigError if one is read-only or invalid.

    Only validates: the node hands the result to :meth:`BusDriver.reconfigure`, which may still
    refuse it (a port that cannot be opened).
    """
    fixed = sorted(set(changes) - RUNTIME)
    if fixed:
        raise DriverConfigError(f'parameter(s) {", ".join(fixed)} are read-only at run time')
    try:
        return replace(config, **{k: _plain(v) for k, v in changes.items()})
    except TypeError as err:
        raise DriverConfigError(f'bad bus parameter: {err}') from err


class ForwardHandler(logging.Handler):
    """Forwards the core's ``logging`` records to a ROS logger (``get_logger()``)."""

    def __init__(self, ros_logger: Any) -> None:
        super().__init__()
        self._ros = ros_logger

    def emit(self, record: logging.LogRecord) -> None:
        """Log ``record`` at its level on the ROS logger."""
        text = record.getMessage()
        if record.levelno >= logging.ERROR:
            self._ros.error(text)
        elif record.levelno >= logging.WARNING:
            self._ros.warning(text)
        else:
            self._ros.info(text)


def _messages() -> Any:
    from worm_common import messages
    return messages


def _stamp(msg: Any, ns: int) -> None:
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(max(ns, 0), 1_000_000_000)


def joint_state_msg(sample: JointStateSample, stamp_ns: int) -> Any:
    """sensor_msgs/JointState of the joints that answered, stamped at the read."""
    msg = _messages().JointState(name=list(sample.names),
                              position=[float(v) for v in sample.positions],
                              velocity=[float(v) for v in sample.velocities])
    _stamp(msg, stamp_ns)
    return msg


def _fault(status: ServoStatus, limits: HealthLimits, now: float) -> str:
    health = servo_health(status, limits, now)
    return health.message if health.level is Level.ERROR else ''


def servo_states_msg(statuses: Iterable[ServoStatus], mapping: JointMapping,
                     limits: HealthLimits, now: float, stamp_ns: int) -> Any:
    """
    worm_msgs/ServoStates from the core's status snapshots; unknown values are 0 (NaN for floats).

    ``timeouts`` counts the attempts (retries included) that got no reply or an incomplete one,
    ``bad_replies`` those that got corrupt frames or frames from another ID or command;
    ``mode`` is always MODE_SERVO (the driver never selects motor mode).
    """
    messages = _messages()
    servo = messages.ServoState
    out = []
    for s in statuses:
        units = s.position
        angle = mapping.to_radians(s.servo_id, units) if units is not None else math.nan
        out.append(servo(
            id=s.servo_id, joint=s.joint,
            position_units=int(min(max(units, -32768), 32767)) if units is not None else 0,
            position=float(angle),
            temperature=int(min(max(s.temperature, 0), 255)) if s.temperature is not None else 0,
            voltage=float(s.voltage) if s.voltage is not None else math.nan,
            loaded=bool(s.loaded), mode=servo.MODE_SERVO,
            responding=s.last_reply is not None and not s.missing
            and s.consecutive_failures == 0,
            timeouts=s.timeouts, bad_replies=s.bad_replies, fault=_fault(s, limits, now)))
    msg = messages.ServoStates(servos=out)
    _stamp(msg, stamp_ns)
    return msg


def _status(health: Health, hardware_id: str, extra: Mapping[str, str]) -> Any:
    messages = _messages()
    status = messages.DiagnosticStatus(
        name=health.name, message=health.message, hardware_id=hardware_id,
        values=[messages.KeyValue(key=k, value=v)
                for k, v in (*health.values, *extra.items())])
    status.level = messages.diagnostic_level(int(health.level))
    return status


def diagnostic_array(healths: list[Health], port: str, ids: Iterable[int],
                     bus_extra: Mapping[str, str], stamp_ns: int) -> Any:
    """
    diagnostic_msgs/DiagnosticArray: the bus status (hardware_id = port), then one per servo.

    ``healths`` is :meth:`BusDriver.diagnostics`: the bus first, then the servos in ``ids`` order
    (hardware_id ``port/ID``); ``bus_extra`` adds key/values of the node to the bus status.
    """
    statuses = [_status(healths[0], port, bus_extra)]
    statuses += [_status(h, f'{port}/{sid}', {}) for h, sid in zip(healths[1:], ids, strict=True)]
    msg = _messages().DiagnosticArray(status=statuses)
    _stamp(msg, stamp_ns)
    return msg
