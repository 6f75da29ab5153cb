"""
The bus node's requests: ``enable_torque``, ``set_home/<joint>``, the ``motor_speeds`` parameter.

Glue like :mod:`worm_driver.bus_messages` (the node kit is imported when the node builds it, not
at import, so the module loads without it): each request is a call the worker makes on the
driver (:meth:`BusWorker.call`), and the answer is the driver's line or its reason
(:class:`~worm_driver.errors.RequestError`):

- ``enable_torque`` (std_srvs/srv/SetBool): false unloads every servo (joint commands refused
  until true), true loads them; ``message`` says what happened or why not.
- ``set_home/<joint>`` (std_srvs/srv/Trigger): the joint's position now becomes its home, set
  as the node's ``homes`` parameter (validated as any parameter update).
- ``motor_speeds`` (parameter, rad/s per joint): motor mode; refused with the reason. When the
  driver stops the motors itself (``motor_timeout`` passed, torque off, reconnect) the parameter
  is set back to zeros, so it tells what the servos do.
"""

from __future__ import annotations

from functools import partial
import threading
from typing import Any

from worm_driver.driver import BusDriver
from worm_driver.errors import DriverConfigError
from worm_driver.worker import BusWorker


__all__ = ['BusRequests', 'rehomed']

#: Seconds between two looks at whether the driver stopped the motors.
MOTOR_POLL = 0.1


def rehomed(homes: tuple[int, ...], names: tuple[str, ...], joint: str,
            units: int) -> tuple[list[int], str]:
    """``homes`` with ``joint``'s set to ``units``, and the line saying so."""
    i = names.index(joint)
    new = list(homes)
    new[i] = int(units)
    return new, f'{joint}: home {homes[i]} -> {units} units (its position now reads 0 rad)'


class BusRequests:
    """Serves the requests of ``node`` (a bus node) through ``worker``; see the module."""

    def __init__(self, node: Any, worker: BusWorker) -> None:
        from worm_common import messages, parameters
        from worm_driver.bus_params import MOTOR_PARAMETERS, motor_speeds_from
        self._node, self._worker = node, worker
        self._motors_stopped = threading.Event()
        motor = parameters.declare(node, MOTOR_PARAMETERS,
                                   partial(motor_speeds_from, startup=True), 'bus parameters')
        self._zeros = [0.0] * len(motor)
        node.create_service(messages.SetBool, 'enable_torque', self._enable_torque)
        for name in node.config.joint_names:
            node.create_service(messages.Trigger, f'set_home/{name}',
                                partial(self._set_home, name))
        parameters.on_change(node, MOTOR_PARAMETERS, self._set_motor)
        node.create_timer(MOTOR_POLL, self._reset_motor_speeds)

    def motors_stopped(self) -> None:
        """Worker side: the driver stopped the motors; the parameter follows from the executor."""
        self._motors_stopped.set()

    def _answer(self, what: str, ok: bool, message: str, response: Any) -> Any:
        log = self._node.get_logger()
        if ok:  # one call site per severity (rclpy's rule)
            log.info(f'{what}: {message}')
        else:
            log.warning(f'{what}: {message}')
        response.success, response.message = ok, message
        return response

    def _enable_torque(self, request: Any, response: Any) -> Any:
        ok, line = self._worker.call(BusDriver.set_torque, bool(request.data))
        return self._answer(f'enable_torque {bool(request.data)}', ok, str(line), response)

    def _set_home(self, joint: str, request: Any, response: Any) -> Any:
        ok, units = self._worker.call(BusDriver.home_here, joint)
        if not ok:
            return self._answer(f'set_home/{joint}', False, str(units), response)
        config = self._node.config
        assert isinstance(units, int)
        homes, line = rehomed(config.homes, config.joint_names, joint, units)
        from worm_common import ros
        result = self._node.set_parameters([ros.Parameter('homes', value=homes)])[0]
        if not result.successful:
            line = f'{joint}: home not changed: {result.reason}'
        return self._answer(f'set_home/{joint}', bool(result.successful), line, response)

    def _set_motor(self, changes: dict[str, Any]) -> None:
        from worm_driver.bus_params import motor_speeds_from
        speeds = motor_speeds_from(changes)
        ok, line = self._worker.call(BusDriver.set_motor_speeds, speeds)
        if not ok:
            raise DriverConfigError(str(line))
        self._node.get_logger().info(str(line))

    def _reset_motor_speeds(self) -> None:
        if not self._motors_stopped.is_set():
            return
        self._motors_stopped.clear()
        from worm_common import ros
        self._node.set_parameters([ros.Parameter('motor_speeds', value=self._zeros)])
