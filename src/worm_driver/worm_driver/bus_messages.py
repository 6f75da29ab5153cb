"""
Glue of the ``bus`` node: core values → ROS messages, and the core's log → the node's logger.

No ROS import at module top: message classes come from ``worm_common.messages``, imported when a
builder is called, so this module loads without ROS or DDS and the functions run on either
backend. Stamps go through :func:`worm_common.stamps.stamp_header`, the DiagnosticArray through
:func:`worm_common.diagnostics.diagnostic_array`. The parameter table is in
:mod:`worm_driver.bus_params`.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import replace
import logging
import math
from typing import Any

from worm_common.stamps import stamp_header
from worm_driver.driver import JointStateSample
from worm_driver.health import Health, HealthLimits, servo_fault, ServoStatus
from worm_driver.mapping import JointMapping


__all__ = ['ForwardHandler', 'bus_diagnostics', 'forwarding_logger', 'joint_state_msg',
           'servo_states_msg']


class ForwardHandler(logging.Handler):
    """Forwards the core's ``logging`` records to a ROS logger (``get_logger()``)."""

    def __init__(self, ros_logger: Any) -> None:
        super().__init__()
        self._ros = ros_logger

    def emit(self, record: logging.LogRecord) -> None:
        """Log ``record`` at its level on the ROS logger (CRITICAL as FATAL)."""
        text = record.getMessage()
        if record.levelno >= logging.CRITICAL:
            self._ros.fatal(text)
        elif record.levelno >= logging.ERROR:
            self._ros.error(text)
        elif record.levelno >= logging.WARNING:
            self._ros.warning(text)
        else:
            self._ros.info(text)


def forwarding_logger(name: str, ros_logger: Any) -> logging.Logger:
    """The ``logging`` logger ``name``, INFO and up, whose records go to ``ros_logger`` only."""
    log = logging.getLogger(name)
    log.propagate = False
    log.setLevel(logging.INFO)
    log.addHandler(ForwardHandler(ros_logger))
    return log


def _messages() -> Any:
    from worm_common import messages
    return messages


def joint_state_msg(sample: JointStateSample, stamp_ns: int) -> Any:
    """sensor_msgs/JointState of the joints that answered, stamped at the read."""
    msg = _messages().JointState(name=list(sample.names),
                              position=[float(v) for v in sample.positions],
                              velocity=[float(v) for v in sample.velocities])
    return stamp_header(msg, stamp_ns)


def servo_states_msg(statuses: Iterable[ServoStatus], mapping: JointMapping,
                     limits: HealthLimits, now: float, stamp_ns: int) -> Any:
    """
    worm_msgs/ServoStates from the core's status snapshots; unknown values are 0 (NaN for floats).

    ``timeouts`` counts the attempts (retries included) that got no reply or an incomplete one,
    ``bad_replies`` those that got corrupt frames or frames from another ID or command;
    ``fault`` is :func:`~worm_driver.health.servo_fault`; ``mode`` MODE_MOTOR while the driver
    turns it in motor mode (``motor_speeds``), else MODE_SERVO.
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
            loaded=bool(s.loaded), mode=servo.MODE_MOTOR if s.motor else servo.MODE_SERVO,
            responding=s.last_reply is not None and not s.missing
            and s.consecutive_failures == 0,
            timeouts=s.timeouts, bad_replies=s.bad_replies, fault=servo_fault(s, limits, now)))
    msg = messages.ServoStates(servos=out)
    return stamp_header(msg, stamp_ns)


def bus_diagnostics(healths: Sequence[Health], port: str, ids: Iterable[int],
                    bus_extra: Mapping[str, str], stamp_ns: int) -> Any:
    """
    diagnostic_msgs/DiagnosticArray: the bus status (hardware_id = port), then one per servo.

    ``healths`` is :meth:`~worm_driver.driver.BusDriver.diagnostics`: the bus first, then the
    servos in ``ids`` order (hardware_id ``port/ID``); ``bus_extra`` adds key/values of the node
    to the bus status.
    """
    from worm_common.diagnostics import diagnostic_array
    bus = replace(healths[0], hardware_id=port, values=healths[0].values + tuple(
        bus_extra.items()))
    servos = [replace(h, hardware_id=f'{port}/{sid}')
              for h, sid in zip(healths[1:], ids, strict=True)]
    return stamp_header(diagnostic_array([bus, *servos], _messages().Time()), stamp_ns)
