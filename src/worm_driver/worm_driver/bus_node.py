"""
The ``bus`` node: ``joint_commands`` in; ``joint_states``, ``servo_states``, ``/diagnostics`` out.

Wiring (see docs/driver.md, "The bus node"): parameters (:mod:`worm_driver.bus_params`) → a
:class:`~worm_driver.config.BusConfig` → the core, :class:`~worm_driver.driver.BusDriver`,
run by :class:`~worm_driver.worker.BusWorker` on the one thread that owns it → messages
(:mod:`worm_driver.bus_messages`); ``enable_torque``, ``set_home/<joint>`` and ``motor_speeds``
are :mod:`worm_driver.bus_services`. The executor only queues commands and hands validated
configs and requests to the worker; the worker hands this node values (joint states, servo
statuses, healths) through its ``publish_*`` methods (both backends' publishers are
thread-safe).
"""

from __future__ import annotations

from collections.abc import Sequence
import time
from typing import Any

from worm_common import messages, parameters, ros
from worm_common.node_main import spin_node
from worm_common.refusals import RefusalLog
from worm_driver.bus_messages import (
    bus_diagnostics,
    forwarding_logger,
    joint_state_msg,
    servo_states_msg,
)
from worm_driver.bus_params import config_from, PARAMETERS, reconfigure
from worm_driver.bus_services import BusRequests
from worm_driver.config import BusConfig
from worm_driver.driver import BusDriver, JointStateSample
from worm_driver.errors import DriverConfigError
from worm_driver.health import Health, HealthLimits, ServoStatus
from worm_driver.mapping import JointMapping
from worm_driver.worker import BusWorker


__all__ = ['BusNode', 'main']

#: Seconds a parameter update waits for the worker to take it (a pass with missing servos can
#: take a few timeouts); then it is refused, not applied later.
RECONFIGURE_WAIT = 5.0


class BusNode(ros.Node):
    """Drives the LX-16A bus through its worker thread; see the module docstring."""

    def __init__(self) -> None:
        super().__init__('bus')
        config = parameters.declare(self, PARAMETERS, config_from, 'bus parameters')
        self._config = config
        log = forwarding_logger(f'worm_driver.bus_node.{id(self)}', self.get_logger())
        self._refusals = RefusalLog()
        self._joint_states = self.create_publisher(messages.JointState, 'joint_states', 10)
        self._servo_states = self.create_publisher(messages.ServoStates, 'servo_states', 10)
        self._diagnostics = self.create_publisher(messages.DiagnosticArray, '/diagnostics', 10)
        self._worker = BusWorker(BusDriver(config, logger=log), self, log, RECONFIGURE_WAIT)
        self.create_subscription(messages.JointState, 'joint_commands', self._on_command, 10)
        self._requests = BusRequests(self, self._worker)
        self._worker.start()
        parameters.on_change(self, PARAMETERS, self._reconfigure)
        self.get_logger().info(
            f'bus up on {config.port} at {config.baud} Bd: ids {list(config.ids)}, joints '
            f'{", ".join(config.joint_names)}, {config.read_rate:g} Hz; watchdog '
            f'{config.watchdog_timeout:g} s -> {config.on_timeout.value}, shutdown -> '
            f'{config.on_shutdown.value}')

    @property
    def config(self) -> BusConfig:
        """The configuration in force (after any accepted run-time update)."""
        return self._config

    # Executor side ----------------------------------------------------------------------
    def _on_command(self, msg: Any) -> None:
        self._worker.put(msg.name, msg.position)

    def _reconfigure(self, changes: dict[str, Any]) -> None:
        config = reconfigure(self._config, changes)
        error = self._worker.reconfigure(config)  # applied by the worker, or refused
        if error:
            raise DriverConfigError(error)
        self._config = config
        self.get_logger().info(f'reconfigured: {", ".join(sorted(changes))}')

    # Worker side (worm_driver.worker.Outputs) -------------------------------------------
    def publish_joint_state(self, sample: JointStateSample) -> None:
        """``joint_states``, stamped at the read."""
        self._joint_states.publish(joint_state_msg(sample, self._stamp_ns(sample.stamp)))

    def publish_servo_states(self, statuses: tuple[ServoStatus, ...], mapping: JointMapping,
                             limits: HealthLimits) -> None:
        """``servo_states`` of every servo."""
        self._servo_states.publish(servo_states_msg(statuses, mapping, limits, time.monotonic(),
                                                    self._stamp_ns()))

    def publish_diagnostics(self, healths: Sequence[Health], port: str, ids: Sequence[int],
                            values: dict[str, str]) -> None:
        """``/diagnostics``: the bus (with the worker's ``values``), then each servo."""
        self._diagnostics.publish(bus_diagnostics(healths, port, ids, values, self._stamp_ns()))

    def refuse(self, reason: str) -> None:
        """Log a refused joint command: the first of each reason at once, then throttled."""
        self._refusals.warn(self.get_logger(), reason)

    def publishing(self) -> bool:
        """Whether the context still runs (rclpy's SIGINT handler shuts it down first)."""
        return bool(self.context.ok())

    def motors_stopped(self) -> None:
        """The driver stopped the motors itself: ``motor_speeds`` goes back to zeros."""
        self._requests.motors_stopped()

    def worker_failed(self) -> None:
        """The worker failed (logged FATAL, on_shutdown applied): end the node."""
        self.context.try_shutdown()

    def _stamp_ns(self, monotonic: float | None = None) -> int:
        """Node-clock time of a ``time.monotonic()`` instant (now if None)."""
        now_ns: int = self.get_clock().now().nanoseconds
        if monotonic is None:
            return now_ns
        return now_ns - round((time.monotonic() - monotonic) * 1e9)

    def destroy_node(self) -> None:
        """Stop the worker, which applies ``on_shutdown`` (hold or unload) last; then destroy."""
        error = self._worker.stop()
        super().destroy_node()
        if error is not None:
            raise RuntimeError('the bus worker failed') from error


def main(args: list[str] | None = None) -> int:
    """Run the bus node until shutdown (``ros2 run worm_driver bus``)."""
    return spin_node(BusNode, args)
