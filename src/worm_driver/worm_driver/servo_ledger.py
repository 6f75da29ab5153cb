"""
The bus driver's status ledger: what it knows of each servo, how a read's outcome changes it.

No I/O.

:class:`ServoLedger` holds one :class:`~worm_driver.health.ServoStatus` per servo and the rules:
failed attempts counted by cause (no or incomplete reply → ``timeouts``, corrupt or foreign
frames → ``bad_replies``), a servo missing after ``missing_after`` failed reads in a row and then
tried every ``missing_retry`` s, velocity from successive positions, telemetry, and when a servo
must be made safe or may be loaded again. Methods that change what the node reports return the
event to log (or None); the driver does the bus I/O.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import replace

from worm_driver.config import BusConfig
from worm_driver.errors import BusError, BusTimeoutError
from worm_driver.health import HealthLimits, Level, servo_health, servo_unsafe, ServoStatus
from worm_driver.mapping import JointMap, JointMapping
from worm_driver.protocol import millivolts_to_volts


__all__ = ['Event', 'ServoLedger']

#: A level and a message for the log and ``/diagnostics``.
Event = tuple[Level, str]


class ServoLedger:
    """Every servo's status by ID; see the module docstring."""

    def __init__(self, mapping: JointMapping) -> None:
        self.status = {j.servo_id: ServoStatus(j.servo_id, j.name) for j in mapping.joints}
        self._next_try = dict.fromkeys(self.status, 0.0)
        self._prev: dict[int, tuple[float, float]] = {}

    def snapshot(self, ids: Iterable[int]) -> tuple[ServoStatus, ...]:
        """The statuses of ``ids``, in that order."""
        return tuple(self.status[i] for i in ids)

    def skips(self, sid: int, now: float) -> bool:
        """True if ``sid`` is missing and its next single-attempt retry is not due yet."""
        return self.status[sid].missing and now < self._next_try[sid]

    def retry_by(self, deadline: float) -> None:
        """Bring every missing servo's next retry forward to ``deadline`` at the latest."""
        self._next_try = {i: min(t, deadline) for i, t in self._next_try.items()}

    def replied(self, sid: int, now: float, failures: tuple[BusError, ...]) -> Event | None:
        """A read of ``sid`` succeeded at ``now`` after the failed attempts ``failures``."""
        s = self._count(self.status[sid], failures)
        self.status[sid] = replace(s, last_reply=now, consecutive_failures=0, missing=False)
        return (Level.OK, f'bus: servo {sid} ({s.joint}) answers again') if s.missing else None

    def failed(self, sid: int, err: BusError, failures: tuple[BusError, ...], now: float,
               config: BusConfig) -> Event | None:
        """Every attempt of a read of ``sid`` failed, the last with ``err``."""
        s = self._count(self.status[sid], failures)
        missing = s.consecutive_failures + 1 >= config.missing_after
        self.status[sid] = replace(s, consecutive_failures=s.consecutive_failures + 1,
                                   failures=s.failures + 1, missing=missing, last_error=str(err))
        if missing:
            self._next_try[sid] = now + config.missing_retry
        if missing and not s.missing:
            return Level.ERROR, f'bus: servo {sid} ({s.joint}) stopped answering: {err}'
        return None

    def position(self, joint: JointMap, units: int, now: float) -> tuple[float, float]:
        """Record a position read at ``now``; the joint angle [rad] and velocity [rad/s]."""
        sid = joint.servo_id
        angle = joint.to_radians(units)
        prev = self._prev.get(sid)
        speed = (angle - prev[1]) / (now - prev[0]) if prev and now > prev[0] else 0.0
        self._prev[sid] = (now, angle)
        self.status[sid] = replace(self.status[sid], position=units)
        return angle, speed

    def forget_motion(self) -> None:
        """Drop the previous positions (new calibration or port): the next velocities are 0."""
        self._prev.clear()

    def telemetry(self, sid: int, temperature: int, millivolts: int, loaded: int,
                  now: float) -> None:
        """Record a TEMP_READ, VIN_READ and LOAD_OR_UNLOAD_READ of ``sid``."""
        self.status[sid] = replace(self.status[sid], temperature=float(temperature),
                                   voltage=millivolts_to_volts(millivolts), loaded=loaded == 1,
                                   last_telemetry=now)

    def safety(self, sid: int, limits: HealthLimits) -> bool | None:
        """
        After telemetry: True if ``sid`` must be made safe now, False if it may be released.

        Made safe (unloaded) when too hot or outside the voltage range; a servo made safe is
        released (it loads on the next command) once its health is OK. None: nothing to do.
        """
        s = self.status[sid]
        assert s.temperature is not None and s.voltage is not None
        if servo_unsafe(s, limits) and not s.safe:
            return True
        if s.safe and servo_health(replace(s, safe=False), limits,
                                   now=s.last_telemetry or 0.0).level is Level.OK:
            return False
        return None

    def set_safe(self, sid: int, safe: bool) -> Event:
        """Record that ``sid`` was unloaded for safety (or released); the event to report."""
        s = self.status[sid]
        if safe:
            self.status[sid] = replace(s, safe=True, loaded=False)
            return Level.ERROR, (f'bus: servo {sid} ({s.joint}) unloaded: temperature '
                                 f'{s.temperature:.0f} °C, voltage {s.voltage:.2f} V')
        self.status[sid] = replace(s, safe=False)
        return Level.OK, f'bus: servo {sid} ({s.joint}) back in range; loads on the next command'

    @staticmethod
    def _count(s: ServoStatus, failures: tuple[BusError, ...]) -> ServoStatus:
        """``s`` with the failed attempts of one read counted by cause."""
        if not failures:
            return s
        timeouts = sum(isinstance(e, BusTimeoutError) for e in failures)
        return replace(s, timeouts=s.timeouts + timeouts,
                       bad_replies=s.bad_replies + len(failures) - timeouts)
