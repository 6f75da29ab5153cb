"""
The bus node's core, without ROS: joint commands in, joint states and health out.

:class:`BusDriver` owns the bus (opened with an injected ``open_port``) and an injected clock. The
node calls :meth:`BusDriver.command` from its ``joint_commands`` subscription and
:meth:`BusDriver.update` from a timer at ``read_rate``; ``update`` reconnects with backoff after
the port disappears, runs the watchdog, reads positions and, at ``telemetry_rate``, temperature,
voltage and load state, unloading a servo that is too hot or out of its voltage range. Bus
errors never escape: they are counted, logged and reported by :meth:`BusDriver.diagnostics`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import replace
import logging
import math
import time

from worm_driver.bus import Bus, Transport
from worm_driver.config import DriverConfig, MoveTimePolicy, SafeAction
from worm_driver.driver_types import DriverState, DriverUpdate, JointStateSample, open_serial
from worm_driver.errors import BusError, BusTimeoutError, CommandError, DriverError, PortError
from worm_driver.health import bus_health, BusStatus, Health, Level, servo_health, ServoStatus
from worm_driver.protocol import BROADCAST_ID, Command, millivolts_to_volts
from worm_driver.servo import Servo, stop_all


__all__ = ['BusDriver', 'DriverState', 'DriverUpdate', 'JointStateSample', 'open_serial']


class BusDriver:
    """Owns the bus; see the module docstring. Not thread-safe: call from one executor."""

    def __init__(self, config: DriverConfig,
                 open_port: Callable[[DriverConfig], Transport] = open_serial,
                 clock: Callable[[], float] = time.monotonic,
                 logger: logging.Logger | None = None) -> None:
        self.config = config
        self.mapping = config.mapping()
        self.limits = config.health_limits()
        self._open_port = open_port
        self._clock = clock
        self._log = logger or logging.getLogger('worm_driver.driver')
        self._status = {j.servo_id: ServoStatus(j.servo_id, j.name) for j in self.mapping.joints}
        self._prev: dict[int, tuple[float, float]] = {}
        self._targets: dict[int, int] = {}
        self._load_sent: dict[int, bool] = dict.fromkeys(self._status, False)
        self._next_try: dict[int, float] = dict.fromkeys(self._status, 0.0)
        self._bus: Bus | None = None
        self._mode = DriverState.IDLE
        self._shut = False
        self._last_command: float | None = None
        self._next_connect = clock()
        self._backoff = config.reconnect_min
        self._next_telemetry = 0.0
        self._events: list[tuple[Level, str]] = []
        self._seen_failures = (0, 0)
        self.reconnects = 0
        self.connects = 0
        self.last_error = ''

    @property
    def state(self) -> DriverState:
        """Shutdown, disconnected, or the command state (idle, active, watchdog)."""
        if self._shut:
            return DriverState.SHUTDOWN
        return DriverState.DISCONNECTED if self._bus is None else self._mode

    @property
    def bus(self) -> Bus | None:
        """The bus while connected."""
        return self._bus

    def command(self, names: Sequence[str], positions: Sequence[float]) -> None:
        """Validate, map and send position targets [rad]; raises only CommandError/MappingError."""
        if not names:  # would feed the watchdog and re-load unloaded servos without moving them
            raise CommandError('a joint command names no joint')
        if len(names) != len(positions):
            raise CommandError(f'{len(names)} joint names but {len(positions)} positions')
        if len(set(names)) != len(names):
            raise CommandError(f'joint names repeat: {list(names)}')
        targets: dict[int, int] = {}
        for name, value in zip(names, positions, strict=True):
            if name not in self.mapping.names:
                raise CommandError(
                    f'unknown joint {name!r}; known: {", ".join(self.mapping.names)}')
            try:
                angle = float(value)
            except (TypeError, ValueError):
                angle = math.nan
            if isinstance(value, bool) or not math.isfinite(angle):
                raise CommandError(f'{name}: position {value!r} is not a finite number')
            targets[self.mapping.joint(name).servo_id] = self.mapping.to_units(name, angle)
        if self._shut:
            return
        now = self._clock()
        time_ms = self._move_time(now)
        self._last_command = now
        self._mode = DriverState.ACTIVE
        self._guard(lambda: self._send_moves(targets, time_ms))

    def update(self) -> DriverUpdate:
        """One timer tick: reconnect, watchdog, position read, telemetry when due. Never raises."""
        sample = None
        telemetry = False
        now = self._clock()
        if not self._shut and (self._bus is not None or self._try_connect(now)):
            self._guard(lambda: self._watchdog(now))
            sample = self._guard(lambda: self._read_positions(now))
            if self._bus is not None and now >= self._next_telemetry:
                self._next_telemetry = now + 1.0 / self.config.telemetry_rate
                telemetry = self._guard(self._read_telemetry) is not None
        events, self._events = tuple(self._events), []
        return DriverUpdate(sample, telemetry, events)

    def shutdown(self) -> None:
        """Apply ``on_shutdown`` (hold or unload) and close the port; idempotent."""
        if self._shut:
            return
        if self._bus is not None:
            self._guard(lambda: self._safe_action(self.config.on_shutdown))
            if self._bus is not None:
                self._bus.close()
        self._bus = None
        self._shut = True

    def statuses(self) -> tuple[ServoStatus, ...]:
        """A snapshot of every servo's status, in joint order."""
        return tuple(self._status[i] for i in self.mapping.ids)

    def diagnostics(self) -> list[Health]:
        """Health of the bus, then of each servo."""
        now = self._clock()
        counters = self._bus.counters.as_dict() if self._bus is not None else {}
        total = counters.get('requests', 0)
        failed = counters.get('timeouts', 0)
        d_total, d_failed = total - self._seen_failures[0], failed - self._seen_failures[1]
        self._seen_failures = (total, failed)
        ratio = d_failed / d_total if d_total > 0 else 0.0
        bus = BusStatus(self.config.port, self.state.value, self._bus is not None,
                        self.reconnects, ratio, self.last_error, tuple(counters.items()))
        return [bus_health(bus)] + [servo_health(s, self.limits, now) for s in self.statuses()]

    # Internals.
    def _event(self, level: Level, message: str) -> None:
        self._events.append((level, message))
        log = {Level.OK: self._log.info, Level.WARN: self._log.warning}.get(level, self._log.error)
        log(message)

    def _guard(self, action: Callable[[], object]) -> object:
        """Run a bus action; a port error disconnects, other driver errors are recorded."""
        try:
            return action()
        except PortError as err:
            self._disconnect(err)
        except DriverError as err:
            self.last_error = str(err)
        return None

    def _try_connect(self, now: float) -> bool:
        if now < self._next_connect:
            return False
        try:
            transport = self._open_port(self.config)
        except (DriverError, OSError, ValueError) as err:
            self.last_error = str(err)
            self._next_connect = now + self._backoff
            self._backoff = min(2 * self._backoff, self.config.reconnect_max)
            return False
        self._bus = Bus(transport, self.config.bus_settings(), self._clock)
        self._backoff = self.config.reconnect_min
        self._load_sent = dict.fromkeys(self._status, False)
        self.connects += 1
        if self.connects > 1:
            self.reconnects += 1
        self._event(Level.OK, f'bus: connected to {self.config.port}')
        return True

    def _disconnect(self, err: Exception) -> None:
        self.last_error = str(err)
        if self._bus is not None:
            self._bus.close()
            self._bus = None
            self._event(Level.ERROR, f'bus: port lost ({err}); reconnecting')
        self._next_connect = self._clock() + self._backoff

    def _move_time(self, now: float) -> int:
        c = self.config
        if c.move_time is MoveTimePolicy.FIXED or self._last_command is None \
                or self._mode is not DriverState.ACTIVE:
            return c.move_time_ms
        elapsed = int(round((now - self._last_command) * 1000))
        return min(max(elapsed, c.move_time_min_ms), c.move_time_max_ms)

    def _send_moves(self, targets: dict[int, int], time_ms: int) -> None:
        """Preset every joint (unnamed ones keep their target) and start them together."""
        if self._bus is None:
            return
        batch: list[tuple[int, Command, tuple[int, ...]]] = []
        started: list[int] = []
        for servo_id in self.mapping.ids:
            status = self._status[servo_id]
            units = targets.get(servo_id, self._targets.get(servo_id, status.position))
            if status.safe or units is None:
                continue
            self._targets[servo_id] = units
            if not self._load_sent[servo_id]:
                batch.append((servo_id, Command.LOAD_OR_UNLOAD_WRITE, (1,)))
            units = min(max(units, 0), 1000)
            batch.append((servo_id, Command.MOVE_TIME_WAIT_WRITE, (units, time_ms)))
            started.append(servo_id)
        if len(started) == len(self.mapping.ids):
            batch.append((BROADCAST_ID, Command.MOVE_START, ()))
        else:  # a broadcast would also start the stale preset of a skipped servo
            batch += [(servo_id, Command.MOVE_START, ()) for servo_id in started]
        self._bus.write_many(batch)
        for servo_id in started:
            self._load_sent[servo_id] = True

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

    def _safe_action(self, action: SafeAction) -> None:
        assert self._bus is not None
        if action is SafeAction.HOLD:
            stop_all(self._bus)
        else:
            self._bus.write(BROADCAST_ID, Command.LOAD_OR_UNLOAD_WRITE, 0)
            self._load_sent = dict.fromkeys(self._status, False)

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
            t = self._clock()
            angle = joint.to_radians(units)
            prev = self._prev.get(sid)
            speed = (angle - prev[1]) / (t - prev[0]) if prev and t > prev[0] else 0.0
            self._prev[sid] = (t, angle)
            self._status[sid] = replace(self._status[sid], position=units)
            names.append(joint.name)
            positions.append(angle)
            velocities.append(speed)
        if not names:
            return None
        stamp = (start + self._clock()) / 2
        return JointStateSample(stamp, tuple(names), tuple(positions), tuple(velocities))

    def _read(self, sid: int, command: Command, now: float) -> int | None:
        """One register of one servo (a missing servo only every ``missing_retry``)."""
        status = self._status[sid]
        if status.missing and now < self._next_try[sid]:
            return None
        bus = self._bus
        assert bus is not None
        try:
            value = bus.read(sid, command, retries=0 if status.missing else None)[0]
        except PortError:
            raise
        except BusError as err:
            self._count_attempts(sid, bus.last_failures)
            self._failed(sid, err, now)
            return None
        self._count_attempts(sid, bus.last_failures)
        if status.missing:
            self._event(Level.OK, f'bus: servo {sid} ({status.joint}) answers again')
        self._status[sid] = replace(self._status[sid], last_reply=self._clock(),
                                    consecutive_failures=0, missing=False)
        return value

    def _count_attempts(self, sid: int, failures: tuple[BusError, ...]) -> None:
        """Failed attempts of one read, by cause: no (complete) reply, or bad replies."""
        if not failures:
            return
        timeouts = sum(isinstance(e, BusTimeoutError) for e in failures)
        s = self._status[sid]
        self._status[sid] = replace(s, timeouts=s.timeouts + timeouts,
                                    bad_replies=s.bad_replies + len(failures) - timeouts)

    def _failed(self, sid: int, err: BusError, now: float) -> None:
        s = self._status[sid]
        missing = s.consecutive_failures + 1 >= self.config.missing_after
        if missing and not s.missing:
            self._event(Level.ERROR, f'bus: servo {sid} ({s.joint}) stopped answering: {err}')
        self._status[sid] = replace(s, consecutive_failures=s.consecutive_failures + 1,
                                    failures=s.failures + 1, missing=missing, last_error=str(err))
        if missing:
            self._next_try[sid] = now + self.config.missing_retry

    def _read_telemetry(self) -> bool:
        now = self._clock()
        for sid in self.mapping.ids:
            temperature = self._read(sid, Command.TEMP_READ, now)
            voltage = self._read(sid, Command.VIN_READ, now) if temperature is not None else None
            loaded = self._read(sid, Command.LOAD_OR_UNLOAD_READ, now) if voltage is not None \
                else None
            if loaded is None:
                continue
            assert temperature is not None and voltage is not None
            self._status[sid] = replace(
                self._status[sid], temperature=float(temperature),
                voltage=millivolts_to_volts(voltage), loaded=loaded == 1, last_telemetry=now)
            self._check_safety(sid)
        return True

    def _check_safety(self, sid: int) -> None:
        s = self._status[sid]
        lim = self.limits
        assert s.temperature is not None and s.voltage is not None and self._bus is not None
        fault = s.temperature >= lim.temperature_error or not (
            lim.voltage_min <= s.voltage <= lim.voltage_max)
        if fault and not s.safe:
            Servo(self._bus, sid).set_loaded(False)
            self._load_sent[sid] = False
            self._status[sid] = replace(s, safe=True, loaded=False)
            self._event(Level.ERROR, f'bus: servo {sid} ({s.joint}) unloaded: temperature '
                                     f'{s.temperature:.0f} °C, voltage {s.voltage:.2f} V')
        elif s.safe and servo_health(replace(s, safe=False), lim, now=s.last_telemetry or 0.0
                                     ).level is Level.OK:
            self._status[sid] = replace(s, safe=False)
            self._event(Level.OK, f'bus: servo {sid} ({s.joint}) back in range; loads on the '
                                  'next command')
