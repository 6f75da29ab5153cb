"""
The reads of :class:`~worm_driver.driver.BusDriver`'s cycle: positions, then telemetry.

A mixin, so that the driver module stays short: it uses the driver's bus, servo ledger, mapping,
config, telemetry schedule, clock and targets, and does not stand alone.
"""

from __future__ import annotations

from collections.abc import Callable
import logging

from worm_driver.bus import Bus
from worm_driver.config import DriverConfig
from worm_driver.driver_types import JointStateSample
from worm_driver.errors import BusError, PortError
from worm_driver.health import HealthLimits, Level, ServoStatus
from worm_driver.mapping import JointMapping
from worm_driver.protocol import Command
from worm_driver.servo import Servo
from worm_driver.servo_ledger import Event, ServoLedger
from worm_driver.telemetry import TelemetrySchedule


__all__ = ['ReadCycle']


class ReadCycle:
    """Position and telemetry reads of one driver cycle (a mixin of ``BusDriver``)."""

    config: DriverConfig
    mapping: JointMapping
    limits: HealthLimits
    _ledger: ServoLedger
    _status: dict[int, ServoStatus]
    _telemetry: TelemetrySchedule
    _clock: Callable[[], float]
    _log: logging.Logger

    @property
    def _bus(self) -> Bus | None:
        raise NotImplementedError

    def _event(self, level: Level, message: str) -> None:
        raise NotImplementedError

    def _forget_targets(self, *ids: int) -> None:
        raise NotImplementedError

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
