"""
The bus node's core, without ROS: joint commands in, joint states and health out.

:class:`BusDriver` owns the bus (opened with an injected ``open_port``) and an injected clock. The
node calls :meth:`BusDriver.command` from its ``joint_commands`` subscription and
:meth:`BusDriver.update` from a timer at ``read_rate``; ``update`` reconnects with backoff after
the port disappears, runs the watchdog, reads positions and, at ``telemetry_rate``, temperature,
voltage and load state, unloading a servo that is too hot or out of its voltage range;
:meth:`BusDriver.reconfigure` applies a new config while running (a new port reconnects). Bus
errors never escape: they are counted, logged and reported by :meth:`BusDriver.diagnostics`.
Each cycle reads every joint's position, then the telemetry of as many servos as the time left
allows (:mod:`worm_driver.telemetry`). Per-servo bookkeeping is in
:mod:`worm_driver.servo_ledger`, the port, its opener and its backoff in :mod:`worm_driver.link`.
The node's requests: :meth:`BusDriver.set_torque` (``enable_torque``),
:meth:`BusDriver.set_motor_speeds` (``motor_speeds``, stopped after ``motor_timeout`` unless
set again) and :meth:`BusDriver.home_here` (``set_home/<joint>``); RequestError says why not.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from enum import Enum
from functools import partial
import logging
import time
from typing import TypeVar

from worm_driver.config import BusConfig, SafeAction
from worm_driver.counter_window import CounterWindow, Counts
from worm_driver.errors import (
    BusError,
    CommandError,
    DriverError,
    PortError,
    ReconfigureError,
    RequestError,
)
from worm_driver.health import bus_health, BusStatus, Health, Level, servo_health, ServoStatus
from worm_driver.link import Link, OPEN_ERRORS, open_serial
from worm_driver.motor import describe_speeds, motor_units
from worm_driver.moves import first_move_ms, plan_moves
from worm_driver.outage import LOSS_GRACE, OutageLog, ShutdownReport
from worm_driver.protocol import BROADCAST_ID, Command
from worm_driver.servo import Servo, stop_all
from worm_driver.servo_ledger import Event, ServoLedger
from worm_driver.telemetry import TelemetrySchedule
from worm_driver.transport import Bus, Transport


__all__ = ['DIAGNOSTICS_WINDOW', 'BusDriver', 'DriverState', 'DriverUpdate', 'JointStateSample']

T = TypeVar('T')

#: Seconds of bus counters the failure ratio and the skipped telemetry on /diagnostics cover.
DIAGNOSTICS_WINDOW = 1.0


#: Extra attempts of the read that checks ``on_shutdown`` reached a servo.
SHUTDOWN_CHECK_RETRIES = 2

class DriverState(str, Enum):
    """What the driver is doing (reported on diagnostics)."""

    DISCONNECTED = 'disconnected'
    IDLE = 'idle'
    ACTIVE = 'active'
    WATCHDOG = 'watchdog'
    TORQUE_OFF = 'torque_off'
    SHUTDOWN = 'shutdown'


@dataclass(frozen=True)
class JointStateSample:
    """Joints that answered: stamp [s], positions [rad], velocities [rad/s]."""

    stamp: float
    names: tuple[str, ...]
    positions: tuple[float, ...]
    velocities: tuple[float, ...]


@dataclass(frozen=True)
class DriverUpdate:
    """Result of one :meth:`BusDriver.update`: a joint-state sample if any, and events."""

    joint_state: JointStateSample | None
    telemetry: bool
    events: tuple[Event, ...]


class BusDriver:
    """Owns the bus; see the module docstring. Not thread-safe: call from one executor."""

    def __init__(self, config: BusConfig,
                 open_port: Callable[[BusConfig], Transport] = open_serial,
                 clock: Callable[[], float] = time.monotonic,
                 logger: logging.Logger | None = None) -> None:
        self.config = config
        self.mapping = config.mapping()
        self.limits = config.health_limits()
        self._link = Link(config, open_port, clock)
        self._clock = clock
        self._log = logger or logging.getLogger('worm_driver.driver')
        self._ledger = ServoLedger(self.mapping)
        self._status = self._ledger.status  # the same dict: the ledger updates it
        self._targets: dict[int, int] = {}
        self._load_sent: dict[int, bool] = dict.fromkeys(self._status, False)
        self._mode = DriverState.IDLE
        #: Motor-mode speed value of each servo turning; when they stop unless set again.
        self._motor: dict[int, int] = {}
        self._motor_deadline: float | None = None
        #: The motors were stopped by the driver (watchdog, torque off, reconnect) since the
        #: last :meth:`take_motors_stopped`.
        self._motors_stopped = False
        self._shut = False
        self._last_command: float | None = None
        self._telemetry = TelemetrySchedule(self.mapping.ids, config.telemetry_rate, clock())
        self._events: list[tuple[Level, str]] = []
        self._window = CounterWindow(DIAGNOSTICS_WINDOW)
        self.last_error = ''
        self._outage = OutageLog(config.port)
        #: A lost port's ERROR line, held until (clock time, line) unless a shutdown begins.
        self._loss_line: tuple[float, str] | None = None
        self._report: ShutdownReport | None = None
        #: Whether the node is shutting down (the worker sets it: stop requested or context
        #: closed); a port lost then is logged as such, at WARN.
        self.stopping: Callable[[], bool] = lambda: False

    @property
    def state(self) -> DriverState:
        """Shutdown, disconnected, or the command state (idle, active, watchdog)."""
        if self._shut:
            return DriverState.SHUTDOWN
        return DriverState.DISCONNECTED if self._bus is None else self._mode

    @property
    def bus(self) -> Bus | None:
        """The bus while connected."""
        return self._link.bus

    @property
    def _bus(self) -> Bus | None:
        return self._link.bus

    @property
    def reconnects(self) -> int:
        """Port opens after the first (after a lost port, or a port change)."""
        return self._link.reconnects

    def command(self, names: Sequence[str], positions: Sequence[float]) -> None:
        """Validate, map and send position targets [rad]; raises only CommandError/MappingError."""
        targets = self.mapping.targets(names, positions)
        if self._mode is DriverState.TORQUE_OFF:
            raise CommandError('torque is off (enable_torque false): joint command not sent')
        targets = {sid: units for sid, units in targets.items() if sid not in self._motor}
        if self._shut:
            return
        now = self._clock()
        last, active = self._last_command, self._mode is DriverState.ACTIVE
        if last is not None and active:
            time_ms = self.config.move_time_for(now - last)
        else:  # a first move: from where the joints measure, speed-limited
            time_ms = first_move_ms(self.config, targets,
                                    {i: s.position for i, s in self._status.items()})
        self._last_command = now
        self._mode = DriverState.ACTIVE
        self._guard(lambda: self._send_moves(targets, time_ms))

    def update(self) -> DriverUpdate:
        """
        One read cycle: reconnect, watchdog, positions, then telemetry in the time left.

        ``telemetry`` in the result: a telemetry sweep completed. Never raises.
        """
        sample = None
        telemetry = False
        now = self._clock()
        self._log_loss(now)
        if not self._shut and self._connected(now):
            self._guard(lambda: self._watchdog(now))
            self._guard(lambda: self._motor_watchdog(now))
            sample = self._guard(lambda: self._read_positions(now))
            if self._bus is not None:
                telemetry = self._guard(lambda: self._read_telemetry(now)) is True
        self._window.record(self._counts(now))
        events, self._events = tuple(self._events), []
        return DriverUpdate(sample, telemetry, events)

    def reconfigure(self, config: BusConfig) -> tuple[str, ...]:
        """
        Apply a new config while running; the names of the fields that changed.

        Everything applies at once but the joint set: a change of ``ids`` or ``joint_names``
        raises :class:`ReconfigureError` (restart to change it). A new ``port`` or ``baud``
        reconnects: the new port is opened first (ReconfigureError naming it if that fails, and
        nothing changes), then the old bus gets the old ``on_shutdown``, as at a shutdown, and is
        closed. The bus settings apply from the next transaction, the mapping and the limits from
        the next command, the health thresholds and rates from the next tick.
        """
        if not isinstance(config, BusConfig):
            raise ReconfigureError(f'reconfigure needs a BusConfig, got {config!r}')
        if self._shut:
            raise ReconfigureError('the driver is shut down; nothing to reconfigure')
        changed = self.config.changes_to(config)
        if 'port' in changed or 'baud' in changed:
            self._switch_port(config)
        self.config = config
        self.mapping = config.mapping()
        self.limits = config.health_limits()
        self._link.retune(config)
        if {'homes', 'directions'} & set(changed):
            self._ledger.forget_motion()  # a velocity across two calibrations would be wrong
        now = self._clock()
        self._telemetry.retune(config.telemetry_rate, now)
        self._ledger.retry_by(now + config.missing_retry)
        return changed

    def shutdown(self) -> ShutdownReport:
        """
        Apply ``on_shutdown`` (hold or unload), check it, close the port; idempotent.

        The check: every servo is read once after it (POS_READ for hold, LOAD_OR_UNLOAD_READ
        reading unloaded for unload). A port lost now is logged at WARN, not as an outage.
        """
        if self._report is not None:
            return self._report
        action = self.config.on_shutdown
        stopping, self.stopping = self.stopping, lambda: True
        try:
            self._log_loss(self._clock())
            if self._bus is None:
                report = ShutdownReport(action.value, sent=False, error=self.last_error,
                                        connected=self._link.connects > 0)
            else:
                report = self._apply_on_shutdown()
        finally:
            self.stopping = stopping
        self._link.close()
        self._shut = True
        self._report = report
        return report

    def _apply_on_shutdown(self) -> ShutdownReport:
        action = self.config.on_shutdown
        try:
            assert self._bus is not None
            self._stop_motors(self._bus)
            self._safe_action(action)
        except PortError as err:
            self._disconnect(err)
            return ShutdownReport(action.value, sent=False, error=str(err))
        except BusError as err:  # an echo-on write may fail short of the port
            return ShutdownReport(action.value, sent=False, error=str(err))
        confirmed: list[int] = []
        for sid in self.mapping.ids:
            bus = self._bus
            if bus is None:
                break
            command = Command.POS_READ if action is SafeAction.HOLD else \
                Command.LOAD_OR_UNLOAD_READ
            try:    # asked again on a lost reply: a busy host must not make a false alarm
                value = bus.read(sid, command, retries=SHUTDOWN_CHECK_RETRIES)[0]
            except PortError as err:
                self._disconnect(err)
                break
            except BusError:
                continue
            if action is SafeAction.HOLD or value == 0:
                confirmed.append(sid)
        unconfirmed = tuple(i for i in self.mapping.ids if i not in confirmed)
        return ShutdownReport(action.value, sent=True, confirmed=tuple(confirmed),
                              unconfirmed=unconfirmed)

    def statuses(self) -> tuple[ServoStatus, ...]:
        """A snapshot of every servo's status, in joint order."""
        return tuple(replace(s, motor=s.servo_id in self._motor)
                     for s in self._ledger.snapshot(self.mapping.ids))

    # Requests: enable_torque, motor_speeds, set_home/<joint> -------------------------------
    def _require(self, what: str) -> Bus:
        if self._shut or self._bus is None:
            raise RequestError(f'port {self.config.port} unavailable: {what}')
        return self._bus

    def _request(self, what: str, action: Callable[[], T]) -> T:
        """Run a request's bus writes: a lost port disconnects; either is a RequestError."""
        try:
            return action()
        except PortError as err:
            self._disconnect(err)
            raise RequestError(f'port lost ({err}): {what}') from err
        except BusError as err:
            raise RequestError(f'{err}: {what}') from err

    def set_torque(self, enabled: bool) -> str:
        """
        Unload every servo (False; joint commands are refused until True) or load them (True).

        Loading refuses while a servo is unloaded for safety; loaded servos hold where they are
        and the next joint command is a speed-limited first move. What happened, or RequestError.
        """
        bus = self._require('torque not changed')
        if not enabled:
            self._request('torque not changed', lambda: self._stop_motors(bus))
            self._request('torque not changed',
                          lambda: bus.write(BROADCAST_ID, Command.LOAD_OR_UNLOAD_WRITE, 0))
            self._forget_targets()
            self._mode = DriverState.TORQUE_OFF
            return 'torque off: every servo unloaded; joint commands refused until torque on'
        faulted = [f'servo {s.servo_id} ({s.joint}): temperature {s.temperature or 0:.0f} °C, '
                   f'voltage {s.voltage or 0:.2f} V' for s in self.statuses() if s.safe]
        if faulted:
            raise RequestError(f'unloaded for safety, torque not enabled: {"; ".join(faulted)}')
        self._request('torque not changed',
                      lambda: bus.write(BROADCAST_ID, Command.LOAD_OR_UNLOAD_WRITE, 1))
        self._forget_targets()
        self._mode = DriverState.IDLE
        return 'torque on: every servo loaded, holding where it is'

    def set_motor_speeds(self, speeds: Sequence[float]) -> str:
        """
        Turn the joints at ``speeds`` [rad/s] in motor mode (0: position mode, holding there).

        Nonzero speeds last ``motor_timeout`` s unless set again. RequestError names a wrong
        count, a speed beyond ``motor_speed_max``, torque off, or a servo that cannot turn.
        """
        units = motor_units(self.mapping, speeds, self.config.motor_speed_max)
        bus = self._require('motor speeds not applied')
        turning = [sid for sid, raw in units.items() if raw]
        if turning and self._mode is DriverState.TORQUE_OFF:
            raise RequestError('torque is off (enable_torque false): motor speeds not applied')
        for s in self.statuses():
            if s.servo_id in turning and (s.safe or s.missing):
                why = 'unloaded for safety' if s.safe else 'not answering'
                raise RequestError(f'servo {s.servo_id} ({s.joint}) is {why}: motor speeds not '
                                   'applied')
        for sid, raw in units.items():
            if raw:
                self._request('motor speeds not applied',
                              partial(Servo(bus, sid).set_motor_mode, raw))
                self._motor[sid] = raw
            elif sid in self._motor:
                self._request('motor speeds not applied', Servo(bus, sid).set_servo_mode)
                self._forget_targets(sid)
                del self._motor[sid]
        self._motor_deadline = self._clock() + self.config.motor_timeout if turning else None
        return describe_speeds(self.mapping, units, speeds)

    def home_here(self, joint: str) -> int:
        """
        The servo units ``joint`` is at now (read fresh): its new home; or RequestError.

        Refused while joint commands arrive (the next one would move the joint by the change):
        only when idle, after the watchdog or with torque off; and not in motor mode.
        """
        if joint not in self.mapping.names:
            raise RequestError(f'unknown joint {joint!r}; known: {", ".join(self.mapping.names)}')
        sid = self.mapping.joint(joint).servo_id
        if sid in self._motor:
            raise RequestError(f'{joint} is in motor mode: set its motor_speeds to 0 first; '
                               'home not changed')
        if self._mode is DriverState.ACTIVE and self._last_command is not None:
            age = self._clock() - self._last_command
            raise RequestError(f'joint commands are arriving (the last {age:.2f} s ago): stop '
                               f'them first, as the next one would move {joint} by the change; '
                               'home not changed')
        bus = self._require('home not changed')
        try:
            units = int(bus.read(sid, Command.POS_READ)[0])
        except PortError as err:
            self._disconnect(err)
            raise RequestError(f'port lost ({err}): home not changed') from err
        except BusError as err:
            raise RequestError(f'servo {sid} ({joint}) did not answer ({err}): home not '
                               'changed') from err
        if not 0 <= units <= 1000:
            raise RequestError(f'{joint} is at {units} units, outside 0..1000: home not changed')
        return units

    def take_motors_stopped(self) -> bool:
        """Whether the driver stopped the motors since the last call (then False again)."""
        stopped, self._motors_stopped = self._motors_stopped, False
        return stopped

    def _stop_motors(self, bus: Bus) -> None:
        """Every turning servo back in position mode, holding where it is."""
        for sid in list(self._motor):
            Servo(bus, sid).set_servo_mode()
            self._forget_targets(sid)
            del self._motor[sid]
            self._motors_stopped = True
        self._motor_deadline = None

    def _motor_watchdog(self, now: float) -> None:
        if self._motor_deadline is None or now <= self._motor_deadline or self._bus is None:
            return
        names = ', '.join(self.mapping.by_id(sid).name for sid in self._motor)
        self._stop_motors(self._bus)
        self._event(Level.WARN, f'bus: motor_speeds not set again within motor_timeout '
                                f'{self.config.motor_timeout:g} s: stopped {names}')

    def diagnostics(self) -> list[Health]:
        """
        Health of the bus, then of each servo; changes nothing, so any number may ask.

        The failure ratio and the skipped telemetry cover the last :data:`DIAGNOSTICS_WINDOW`.
        """
        now = self._clock()
        offline = ''
        if self._bus is None:
            offline = 'port lost' if self._link.connects else 'port unavailable'
        counters = self._bus.counters.as_dict() if self._bus is not None else {}
        ratio, skipped = self._window.since(self._counts(now))
        sweep = self._telemetry.last_sweep
        bus = BusStatus(self.config.port, self.state.value, self._bus is not None,
                        self.reconnects, ratio, self.last_error, tuple(counters.items()),
                        telemetry_skipped=skipped,
                        telemetry_age=None if sweep is None else now - sweep,
                        read_cycles=self._window.cycles,
                        reply_timeout=self._bus.reply_timeout if self._bus is not None else None,
                        on_timeout=self.config.on_timeout.value)
        return [bus_health(bus)] + [servo_health(s, self.limits, now, offline)
                                    for s in self.statuses()]

    def _counts(self, now: float) -> Counts:
        c = self._bus.counters if self._bus is not None else None
        return Counts(now, c.requests if c else 0, c.timeouts if c else 0, self._telemetry.skipped)

    # Internals.
    def _event(self, level: Level, message: str) -> None:
        self._events.append((level, message))
        log = {Level.OK: self._log.info, Level.WARN: self._log.warning}.get(level, self._log.error)
        log(message)

    def _guard(self, action: Callable[[], T]) -> T | None:
        """Run a bus action; a port error disconnects, other driver errors are recorded."""
        try:
            return action()
        except PortError as err:
            self._disconnect(err)
        except DriverError as err:
            self.last_error = str(err)
        return None

    def _connected(self, now: float) -> bool:
        """Connected, or connected now if the reconnect backoff allows."""
        if self._bus is not None:
            return True
        tried = self._link.attempts
        if not self._link.connect(self.config, now):
            self.last_error = self._link.error
            if self._link.attempts > tried:  # an open failed now, not the backoff waiting
                self._log_outage(now)
            return False
        self._log_loss(now, force=True)  # the loss before the reconnect, in that order
        back = self._outage.connected(now)
        if back:
            self._log.info(back)
        self._forget_targets()  # the servos may have lost power: LOAD, hold where they are
        bus = self._bus
        if self._motor and bus is not None:  # they may still turn
            self._guard(lambda: self._stop_motors(bus))
        if self._mode is DriverState.ACTIVE:
            self._mode = DriverState.IDLE  # the next move is a first move
        self._event(Level.OK, f'bus: connected to {self.config.port}')
        return True

    def _switch_port(self, config: BusConfig) -> None:
        old = self.config

        def leave(bus: Bus) -> None:
            try:
                self._safe_action(old.on_shutdown, bus)
                self._log.info('bus: on_shutdown %s sent on %s', old.on_shutdown.value, old.port)
            except BusError as err:  # the old port may be gone already: that is why it changes
                self._log.warning('bus: on_shutdown on %s failed: %s', old.port, err)
        try:
            self._link.switch(config, leave)
        except OPEN_ERRORS as err:
            raise ReconfigureError(f'port {config.port!r} at {config.baud} Bd cannot be opened '
                                   f'({err}); keeping {old.port!r}') from err
        self._forget_targets()
        self._ledger.forget_motion()
        if self._mode is not DriverState.TORQUE_OFF:
            self._mode = DriverState.IDLE  # the first move on the new port is a first move
        self._event(Level.OK, f'bus: switched from {old.port} to {config.port} at '
                              f'{config.baud} Bd')

    def _disconnect(self, err: Exception) -> None:
        self.last_error = str(err)
        if not self._link.drop():
            return
        now = self._clock()
        self._outage.lost(now)
        if self.stopping():
            self._log.warning(f'bus: port lost while shutting down ({err})')
            return
        # /diagnostics at once; the log line once it is clear no shutdown caused the loss
        self._events.append((Level.ERROR, f'bus: port lost ({err})'))
        self._loss_line = (now + LOSS_GRACE, f'bus: port lost ({err}); reconnecting')

    def _log_loss(self, now: float, force: bool = False) -> None:
        """Log a held port-lost line: as an ERROR once its grace passed, at WARN if stopping."""
        if self._loss_line is None:
            return
        due, line = self._loss_line
        if self.stopping():
            self._loss_line = None
            self._log.warning(line.replace('; reconnecting', ' while shutting down'))
        elif now >= due or force:
            self._loss_line = None
            self._log.error(line)

    def _log_outage(self, now: float) -> None:
        """A failed open: the outage's first line at once (an event), then throttled."""
        if self.stopping():
            return
        first = not self._outage.active
        line = self._outage.failed(now, self._link.error)
        if line is not None and first:
            self._event(Level.ERROR, line)
        elif line is not None:
            self._log.error(line)

    def _send_moves(self, targets: dict[int, int], time_ms: int) -> None:
        """Preset every joint (unnamed ones hold; see :mod:`worm_driver.moves`), start them."""
        if self._bus is None:
            return
        ids = tuple(i for i in self.mapping.ids if i not in self._motor)
        plan = plan_moves(ids, targets, self._targets, self._status, self._load_sent, time_ms)
        self._bus.write_many(plan.batch)
        self._targets.update(plan.targets)
        for servo_id in plan.started:
            self._load_sent[servo_id] = True

    def _forget_targets(self, *ids: int) -> None:
        """Joints ``ids`` (all if none): hold where they measure, LOAD before the next move."""
        for sid in ids or tuple(self._status):
            self._targets.pop(sid, None)
            self._load_sent[sid] = False

    def _watchdog(self, now: float) -> None:
        if self._mode is not DriverState.ACTIVE or self._last_command is None:
            return
        if now - self._last_command <= self.config.watchdog_timeout:
            return
        self._mode = DriverState.WATCHDOG
        action = self.config.on_timeout
        self._event(Level.WARN, f'bus: no joint command for {now - self._last_command:.2f} s '
                                f'(> {self.config.watchdog_timeout} s): {action.value}')
        self._safe_action(action)

    def _safe_action(self, action: SafeAction, bus: Bus | None = None) -> None:
        bus = bus or self._bus
        assert bus is not None
        if action is SafeAction.HOLD:
            stop_all(bus)
            self._targets.clear()  # stopped short of them: unnamed joints hold where they are
        else:
            bus.write(BROADCAST_ID, Command.LOAD_OR_UNLOAD_WRITE, 0)
            self._forget_targets()

    # The reads of a cycle: positions, then telemetry.
    def _read_positions(self, now: float) -> JointStateSample | None:
        names: list[str] = []
        positions: list[float] = []
        velocities: list[float] = []
        start = self._clock()
        for joint in self.mapping.joints:
            sid = joint.servo_id
            if self._bus is None:
                return None
            units = self._read(sid, Command.POS_READ, now)
            if units is None:
                continue
            angle, speed = self._ledger.position(joint, units, self._clock())
            names.append(joint.name)
            positions.append(angle)
            velocities.append(speed)
        if not names:
            return None
        stamp = (start + self._clock()) / 2
        return JointStateSample(stamp, tuple(names), tuple(positions), tuple(velocities))

    def _read(self, sid: int, command: Command, now: float) -> int | None:
        """One register of one servo (a missing servo only every ``missing_retry``)."""
        ledger = self._ledger
        if ledger.skips(sid, now):
            return None
        bus = self._bus
        assert bus is not None
        try:
            value = bus.read(sid, command, retries=0 if self._status[sid].missing else None)[0]
        except PortError:
            raise
        except BusError as err:
            self._note(ledger.failed(sid, err, bus.last_failures, now, self.config))
            if self._status[sid].missing:
                self._forget_targets(sid)  # it may come back reset
            return None
        self._note(ledger.replied(sid, self._clock(), bus.last_failures))
        return value

    def _note(self, event: Event | None) -> None:
        if event is not None:
            self._event(*event)

    def _read_telemetry(self, cycle_start: float) -> bool:
        """Telemetry of as many servos as the cycle has time for; True if a sweep completed."""
        schedule = self._telemetry
        period = 1.0 / self.config.read_rate
        first = True
        while self._bus is not None and schedule.fits(cycle_start, period, self._clock(), first):
            first = False
            start = self._clock()
            self._servo_telemetry(schedule.current, start)
            if schedule.done(self._clock() - start, self._clock()):
                return True
        return False

    def _servo_telemetry(self, sid: int, now: float) -> None:
        """TEMP_READ, VIN_READ, LOAD_OR_UNLOAD_READ of ``sid``; unload it if out of range."""
        temperature = self._read(sid, Command.TEMP_READ, now)
        voltage = self._read(sid, Command.VIN_READ, now) if temperature is not None else None
        loaded = self._read(sid, Command.LOAD_OR_UNLOAD_READ, now) if voltage is not None \
            else None
        if loaded is None or self._bus is None:
            return
        assert temperature is not None and voltage is not None
        self._ledger.telemetry(sid, temperature, voltage, loaded, now)
        safe = self._ledger.safety(sid, self.limits)
        if safe:  # unload first: if that fails, the next telemetry tries again
            Servo(self._bus, sid).set_loaded(False)
            self._forget_targets(sid)
        if safe is not None:
            self._note(self._ledger.set_safe(sid, safe))
