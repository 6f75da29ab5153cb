"""
The ``bus`` node: ``joint_commands`` in; ``joint_states``, ``servo_states``, ``/diagnostics`` out.

A thin layer over :class:`worm_driver.driver.BusDriver` (see docs/driver.md, "The bus node").
Bus I/O blocks (a position sweep is ~8 ms on the wire, a missing servo costs a full timeout), so
the core runs in **one worker thread** that owns it: every core call (``command``, ``update``,
``diagnostics``, ``shutdown``) happens there, since the core is not thread-safe. The executor
only runs the ``joint_commands`` subscription, which queues the message and wakes the worker,
and the parameter callback, which validates the new config, hands it to the worker and waits for
:meth:`BusDriver.reconfigure` (a port change reconnects, and is refused if the new port cannot be
opened). Subscriptions stay responsive while the bus waits, commands reach the wire at once (not
at the next read tick), and the worker keeps the read rate on absolute deadlines.
The worker publishes; both backends' publishers are thread-safe.
"""

from __future__ import annotations

from collections import deque
from dataclasses import replace
import logging
import threading
import time
import traceback
from typing import Any

from worm_common import messages, ros
from worm_common.node_main import spin_node
from worm_common.refusals import RefusalLog
from worm_driver.bus_msgs import (
    config_from,
    diagnostic_array,
    ForwardHandler,
    joint_state_msg,
    PARAMETERS,
    reconfigure,
    servo_states_msg,
)
from worm_driver.config import DriverConfig
from worm_driver.driver import BusDriver, DriverState, DriverUpdate
from worm_driver.errors import DriverConfigError, MappingError
from worm_driver.handover import ConfigHandover
from worm_driver.health import Level


__all__ = ['BusNode', 'main']

#: Commands queued between two worker passes beyond which the oldest are dropped.
QUEUE_DEPTH = 10
#: Seconds a parameter update waits for the worker to take it (a pass with missing servos can
#: take a few timeouts); then it is refused, not applied later.
RECONFIGURE_WAIT = 5.0
_DIAGNOSTICS_PERIOD = 1.0
_REASONS_LOGGED = 32
#: Seconds between two logged refusals once each distinct reason has been logged once.
REFUSAL_LOG_PERIOD = 2.0


class BusNode(ros.Node):
    """Drives the LX-16A bus from a worker thread; see the module docstring."""

    def __init__(self) -> None:
        super().__init__('bus')
        values = {p.name: self.declare_parameter(p.name, p.default, ros.ParameterDescriptor(
            description=p.description, read_only=not p.runtime)).value for p in PARAMETERS}
        try:
            config = config_from(values)
        except DriverConfigError as err:
            self.get_logger().fatal(f'invalid bus parameters: {err}')
            raise
        self._core_log = logging.getLogger(f'worm_driver.bus_node.{id(self)}')
        self._core_log.propagate = False
        self._core_log.setLevel(logging.INFO)
        self._core_log.addHandler(ForwardHandler(self.get_logger()))
        self._driver = BusDriver(config, logger=self._core_log)
        self._config = config
        self._cv = threading.Condition()
        self._commands: deque[tuple[list[str], list[float]]] = deque()
        self._handover = ConfigHandover(self._cv, RECONFIGURE_WAIT)
        self._stopping = False
        self._dropped = 0
        self._refusals = RefusalLog(REFUSAL_LOG_PERIOD, _REASONS_LOGGED)
        self._reads: deque[float] = deque(maxlen=256)
        self._shutdown_on_bus = False
        self._joint_states = self.create_publisher(messages.JointState, 'joint_states', 10)
        self._servo_states = self.create_publisher(messages.ServoStates, 'servo_states', 10)
        self._diagnostics = self.create_publisher(messages.DiagnosticArray, '/diagnostics', 10)
        self.create_subscription(messages.JointState, 'joint_commands', self._on_command, 10)
        self._worker_error: BaseException | None = None
        self._worker = threading.Thread(target=self._work, name='bus-worker', daemon=True)
        self._worker.start()
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.get_logger().info(
            f'bus up on {config.port} at {config.baud} Bd: ids {list(config.ids)}, joints '
            f'{", ".join(config.joint_names)}, {config.read_rate:g} Hz; watchdog '
            f'{config.watchdog_timeout:g} s -> {config.on_timeout.value}, shutdown -> '
            f'{config.on_shutdown.value}')

    @property
    def config(self) -> DriverConfig:
        """The configuration in force (after any accepted run-time update)."""
        return self._config

    # Executor side ----------------------------------------------------------------------
    def _on_command(self, msg: Any) -> None:
        with self._cv:
            if len(self._commands) >= QUEUE_DEPTH:
                self._commands.popleft()
                self._dropped += 1
            self._commands.append((list(msg.name), list(msg.position)))
            self._cv.notify()

    def _on_set_parameters(self, params: list[Any]) -> Any:
        changes = {p.name: p.value for p in params if p.name in self._config.__dataclass_fields__}
        if not changes:
            return ros.SetParametersResult(successful=True, reason='')
        try:
            config = reconfigure(self._config, changes)
            error = self._handover.submit(
                config, lambda: not self._stopping and self._worker.is_alive())
        except DriverConfigError as err:
            error = str(err)
        if error:
            self.get_logger().warning(f'parameter update refused, config kept: {error}')
            return ros.SetParametersResult(successful=False, reason=error)
        self._config = config
        self.get_logger().info(f'reconfigured: {", ".join(sorted(changes))}')
        return ros.SetParametersResult(successful=True, reason='')

    # Worker side ------------------------------------------------------------------------
    def _work(self) -> None:
        """The worker thread; an unexpected error stops the node (destroy_node re-raises it)."""
        try:
            self._run()
        except Exception as err:  # a bug, not a bus error: those never leave the core
            self._worker_error = err
            self.get_logger().fatal(f'bus worker failed; shutting down:\n{traceback.format_exc()}')
            self._handover.refuse_all('the bus worker failed')
            self._shutdown_on_bus = self._driver.bus is not None
            self._driver.shutdown()
            self.context.try_shutdown()

    def _run(self) -> None:
        """The worker: commands as they come, a read every 1/read_rate s, then shutdown."""
        next_read = next_states = next_diag = time.monotonic()
        while True:
            with self._cv:
                if self._stopping:
                    break
                commands, requests = list(self._commands), self._handover.take()
                self._commands.clear()
            for request in requests:
                self._handover.apply(request, self._driver.reconfigure)
            for names, positions in commands:
                self._command(names, positions)
            now = time.monotonic()
            if now >= next_read:
                period = 1.0 / self._driver.config.read_rate
                next_read = max(next_read + period, now + 0.2 * period)
                update = self._driver.update()
                try:
                    self._publish_update(update)
                    urgent = any(level is not Level.OK for level, _ in update.events)
                    if now >= next_states:
                        next_states = now + 1.0 / self._driver.config.telemetry_rate
                        self._publish_servo_states()
                    if urgent or now >= next_diag:
                        next_diag = now + _DIAGNOSTICS_PERIOD
                        self._publish_diagnostics()
                except Exception:
                    # rclpy's signal handler shuts the context down before destroy_node runs:
                    # publishing fails from then on, and the worker goes on to on_shutdown.
                    if self.context.ok():
                        raise
                    break
            with self._cv:
                if not self._stopping and not self._commands and not self._handover.pending:
                    self._cv.wait(max(0.0, next_read - time.monotonic()))
        self._handover.refuse_all('the bus node is shutting down')
        self._shutdown_on_bus = self._driver.bus is not None
        self._driver.shutdown()

    def _command(self, names: list[str], positions: list[float]) -> None:
        try:
            self._driver.command(names, positions)
        except MappingError as err:  # CommandError included
            self._refuse(str(err))

    def _refuse(self, reason: str) -> None:
        line = self._refusals.note(reason, time.monotonic())
        if line is not None:
            self.get_logger().warning(line)

    def _stamp_ns(self, monotonic: float | None = None) -> int:
        """Node-clock time of a ``time.monotonic()`` instant (now if None)."""
        now_ns = self.get_clock().now().nanoseconds
        if monotonic is None:
            return now_ns
        return now_ns - round((time.monotonic() - monotonic) * 1e9)

    def _publish_update(self, update: DriverUpdate) -> None:
        sample = update.joint_state
        if sample is None:
            return
        self._reads.append(sample.stamp)
        self._joint_states.publish(joint_state_msg(sample, self._stamp_ns(sample.stamp)))

    def _publish_servo_states(self) -> None:
        d = self._driver
        self._servo_states.publish(servo_states_msg(
            d.statuses(), d.mapping, d.limits, time.monotonic(), self._stamp_ns()))

    def _read_rate(self) -> float:
        recent = [t for t in self._reads if t >= time.monotonic() - 2.0]
        return (len(recent) - 1) / (recent[-1] - recent[0]) if len(recent) > 2 else 0.0

    def _publish_diagnostics(self) -> None:
        d = self._driver
        healths = d.diagnostics()
        c = d.config
        if d.state is DriverState.WATCHDOG:
            bus = healths[0]
            healths[0] = replace(bus, message=f'{bus.message}: {c.on_timeout.value} applied')
        extra = {'on_timeout': c.on_timeout.value, 'on_shutdown': c.on_shutdown.value,
                 'read_rate_hz': f'{self._read_rate():.1f}',
                 'refused_commands': str(self._refusals.count),
                 'dropped_commands': str(self._dropped)}
        self._diagnostics.publish(diagnostic_array(healths, c.port, d.mapping.ids, extra,
                                                   self._stamp_ns()))

    def destroy_node(self) -> None:
        """Stop the worker, which applies ``on_shutdown`` (hold or unload) last; then destroy."""
        with self._cv:
            self._stopping = True
            self._cv.notify()
        self._worker.join(timeout=10.0)
        if self._worker.is_alive():
            self.get_logger().error('bus worker did not stop within 10 s; on_shutdown not '
                                    'confirmed')
        elif self._shutdown_on_bus:
            action = self._driver.config.on_shutdown.value
            self.get_logger().info(f'bus shut down: on_shutdown {action} sent to every servo')
        else:
            self.get_logger().warning('bus shut down while the port was unavailable: '
                                      'on_shutdown not applied')
        super().destroy_node()
        if self._worker_error is not None:
            raise RuntimeError('the bus worker failed') from self._worker_error


def main(args=None):
    """Run the bus node until shutdown (``ros2 run worm_driver bus``)."""
    return spin_node(BusNode, args)
