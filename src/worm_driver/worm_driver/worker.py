"""
The ``bus`` node's worker: the one thread that owns the :class:`~worm_driver.driver.BusDriver`.

Bus I/O blocks (a position sweep is ~8 ms on the wire, a missing servo costs a full timeout) and
the core is not thread-safe, so every core call (``command``, ``update``, ``diagnostics``,
``statuses``, ``shutdown``) happens on this thread. The node's executor only calls :meth:`put`
(queue a joint command, at most :data:`QUEUE_DEPTH`, and wake the worker) and
:meth:`BusWorker.reconfigure` (hand a validated config over and wait until
:meth:`BusDriver.reconfigure` applied or refused it). So subscriptions stay responsive while the
bus waits and commands reach the wire at once, not at the next read tick. Reads run every
1/``read_rate`` s on absolute deadlines; what is due goes to the node's :class:`Outputs`, on this
thread and as values (the node never sees the core): each joint state, the servos' statuses at
``telemetry_rate``, the healths every :data:`DIAGNOSTICS_PERIOD` and at once after a WARN or
ERROR event. The last act is ``on_shutdown``. No ROS import.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Iterable, Sequence
import logging
import threading
import time
import traceback
from typing import Protocol, TypeVar

from worm_driver.config import BusConfig
from worm_driver.driver import BusDriver, DriverUpdate, JointStateSample
from worm_driver.errors import MappingError
from worm_driver.handover import ConfigHandover
from worm_driver.health import Health, HealthLimits, Level, ServoStatus
from worm_driver.mapping import JointMapping


__all__ = ['DIAGNOSTICS_PERIOD', 'QUEUE_DEPTH', 'RATE_SPAN', 'BusWorker', 'Outputs', 'rate_of']

T = TypeVar('T')

#: Commands queued between two worker passes beyond which the oldest are dropped.
QUEUE_DEPTH = 10
#: Seconds between two diagnostics while nothing urgent happens.
DIAGNOSTICS_PERIOD = 1.0
#: Seconds of joint-state stamps the measured read rate covers.
RATE_SPAN = 2.0


class Outputs(Protocol):
    """Where the worker's results go (the node), as values; every call comes from its thread."""

    def publish_joint_state(self, sample: JointStateSample) -> None:
        """A joint state just read."""

    def publish_servo_states(self, statuses: tuple[ServoStatus, ...], mapping: JointMapping,
                             limits: HealthLimits) -> None:
        """The servos' statuses in joint order, with the mapping and limits in force."""

    def publish_diagnostics(self, healths: Sequence[Health], port: str, ids: Sequence[int],
                            values: dict[str, str]) -> None:
        """
        The health of the bus on ``port``, then of each servo in ``ids`` order.

        ``values`` are the worker's key/values for the bus status.
        """

    def refuse(self, reason: str) -> None:
        """A joint command was refused for ``reason``."""

    def publishing(self) -> bool:
        """Whether publishing still works (False once the ROS context shut down)."""

    def worker_failed(self) -> None:
        """The worker failed with a bug (it logged it and applied on_shutdown): stop the node."""

    def motors_stopped(self) -> None:
        """The driver stopped the motors itself (motor watchdog, torque off, reconnect)."""


def rate_of(stamps: Iterable[float], now: float, span: float = RATE_SPAN) -> float:
    """Events per second among the ascending ``stamps`` of the last ``span`` s; 0 below 3."""
    recent = [t for t in stamps if t >= now - span]
    return (len(recent) - 1) / (recent[-1] - recent[0]) if len(recent) > 2 else 0.0


class BusWorker:
    """Runs the driver on its own thread; see the module docstring."""

    def __init__(self, driver: BusDriver, outputs: Outputs, log: logging.Logger,
                 reconfigure_wait: float = 5.0,
                 clock: Callable[[], float] = time.monotonic) -> None:
        self.driver = driver
        self._outputs = outputs
        self._log = log
        self._clock = clock
        self._cv = threading.Condition()
        self._commands: deque[tuple[list[str], list[float]]] = deque()
        self._handover = ConfigHandover(self._cv, reconfigure_wait)
        self._stopping = False
        #: Commands dropped from a full queue; commands the driver refused.
        self.dropped = self.refused = 0
        self._reads: deque[float] = deque(maxlen=256)
        self._next_states = self._next_diagnostics = clock()
        driver.stopping = self._is_stopping
        #: The unexpected error that ended the worker, if one did.
        self.error: Exception | None = None
        self._thread = threading.Thread(target=self._work, name='bus-worker', daemon=True)

    def start(self) -> None:
        """Start the thread (once)."""
        self._thread.start()

    # Executor side ------------------------------------------------------------------------
    def put(self, names: Sequence[str], positions: Sequence[float]) -> None:
        """Queue a joint command (beyond :data:`QUEUE_DEPTH` the oldest is dropped); wake up."""
        with self._cv:
            if len(self._commands) >= QUEUE_DEPTH:
                self._commands.popleft()
                self.dropped += 1
            self._commands.append((list(names), list(positions)))
            self._cv.notify()

    def reconfigure(self, config: BusConfig) -> str:
        """Hand ``config`` over and wait: '' once the driver applied it, else why not."""
        return self._handover.submit(
            config, lambda: not self._stopping and self._thread.is_alive())

    def call(self, method: Callable[..., T], *args: object) -> tuple[bool, T | str]:
        """
        ``method(driver, *args)`` on the worker thread: (True, its result) or (False, why not).

        A RequestError (or another driver error) is the answer, not a failure of the worker.
        """
        return self._handover.submit_job(
            lambda: method(self.driver, *args),
            lambda: not self._stopping and self._thread.is_alive())

    def stop(self, timeout: float = 10.0) -> Exception | None:
        """Stop the thread, which applies ``on_shutdown`` last, and log how; its error if any."""
        with self._cv:
            self._stopping = True
            self._cv.notify()
        self._thread.join(timeout=timeout)
        if self._thread.is_alive():
            self._log.error(f'bus worker did not stop within {timeout:g} s; on_shutdown not '
                            'confirmed')
        else:
            well, line = self.driver.shutdown().line()  # the report of the shutdown it made
            (self._log.info if well else self._log.warning)(line)
        return self.error

    def _is_stopping(self) -> bool:
        """Stop requested, or the ROS context closed (so the node is going down)."""
        return self._stopping or not self._outputs.publishing()

    def values(self) -> dict[str, str]:
        """The worker's key/values for the bus status (actions, read rate, refused, dropped)."""
        c = self.driver.config
        return {'on_timeout': c.on_timeout.value, 'on_shutdown': c.on_shutdown.value,
                'read_rate_hz': f'{rate_of(self._reads, self._clock()):.1f}',
                'refused_commands': str(self.refused), 'dropped_commands': str(self.dropped)}

    # Worker side --------------------------------------------------------------------------
    def _work(self) -> None:
        try:
            self._run()
        except Exception as err:  # a bug, not a bus error: those never leave the core
            self.error = err
            self._log.critical(f'bus worker failed; shutting down:\n{traceback.format_exc()}')
            self._shut_down('the bus worker failed')
            self._outputs.worker_failed()

    def _shut_down(self, reason: str) -> None:
        self._handover.refuse_all(reason)
        self.driver.shutdown()

    def _run(self) -> None:
        """Commands as they come, a read every 1/read_rate s on absolute deadlines, then stop."""
        next_read = self._clock()
        while True:
            with self._cv:
                if self._stopping:
                    break
                commands, requests = list(self._commands), self._handover.take()
                self._commands.clear()
            for request in requests:
                self._handover.apply(request, self.driver.reconfigure)
            for names, positions in commands:
                self._command(names, positions)
            if self.driver.take_motors_stopped():
                self._outputs.motors_stopped()
            now = self._clock()
            if now >= next_read:
                period = 1.0 / self.driver.config.read_rate
                next_read = max(next_read + period, now + 0.2 * period)
                if not self._read(now):
                    break
            with self._cv:
                if not self._stopping and not self._commands and not self._handover.pending:
                    self._cv.wait(max(0.0, next_read - self._clock()))
        self._shut_down('the bus node is shutting down')

    def _command(self, names: list[str], positions: list[float]) -> None:
        try:
            self.driver.command(names, positions)
        except MappingError as err:  # CommandError included
            self.refused += 1
            self._outputs.refuse(str(err))

    def _read(self, now: float) -> bool:
        """One read cycle and what is due of it; False once publishing stopped working."""
        update = self.driver.update()
        try:
            self._publish(update, now)
        except Exception:
            # rclpy's signal handler shuts the context down before the node is destroyed:
            # publishing fails from then on, and the worker goes on to on_shutdown.
            if self._outputs.publishing():
                raise
            return False
        return True

    def _publish(self, update: DriverUpdate, now: float) -> None:
        out, sample, driver = self._outputs, update.joint_state, self.driver
        if sample is not None:
            self._reads.append(sample.stamp)
            out.publish_joint_state(sample)
        if now >= self._next_states:
            self._next_states = now + 1.0 / driver.config.telemetry_rate
            out.publish_servo_states(driver.statuses(), driver.mapping, driver.limits)
        urgent = any(level is not Level.OK for level, _ in update.events)
        if urgent or now >= self._next_diagnostics:
            self._next_diagnostics = now + DIAGNOSTICS_PERIOD
            out.publish_diagnostics(driver.diagnostics(), driver.config.port, driver.mapping.ids,
                                    self.values())
