"""
Health rules of the bus and its servos, as pure functions (the diagnostic_updater pattern).

Each rule takes a status snapshot and thresholds and returns a :class:`Health`: a level (the
``diagnostic_msgs/DiagnosticStatus`` levels OK, WARN, ERROR, STALE), a message and key/values.
Two rules derive from them: :func:`servo_unsafe` (the readings for which the driver unloads a
servo) and :func:`servo_fault` (the fault text a servo reports on ``servo_states``).
"""

from __future__ import annotations

from dataclasses import dataclass

from worm_description.health import Health, Level


__all__ = ['BusStatus', 'Health', 'HealthLimits', 'Level', 'ServoStatus', 'bus_health',
           'servo_fault', 'servo_health', 'servo_unsafe']


@dataclass(frozen=True)
class HealthLimits:
    """Thresholds: temperature [°C], voltage [V], staleness [s]."""

    temperature_warn: float
    temperature_error: float
    voltage_min: float
    voltage_max: float
    voltage_warn_margin: float
    stale_after: float


@dataclass(frozen=True)
class ServoStatus:
    """What the driver knows of one servo (a snapshot)."""

    servo_id: int
    joint: str
    position: int | None = None
    temperature: float | None = None
    voltage: float | None = None
    loaded: bool | None = None
    #: Clock time of the last valid reply.
    last_reply: float | None = None
    #: Clock time of the last telemetry (temperature, voltage, load) read.
    last_telemetry: float | None = None
    consecutive_failures: int = 0
    #: Failed reads (every attempt failed).
    failures: int = 0
    #: Attempts that got no reply or an incomplete one.
    timeouts: int = 0
    #: Attempts that got bad frames (checksum, framing, stray bytes) or frames from another ID or
    #: command, and no valid reply.
    bad_replies: int = 0
    missing: bool = False
    #: Unloaded by the driver for a temperature or voltage fault.
    safe: bool = False
    last_error: str = ''
    #: Turning in motor mode (the bus node's ``motor_speeds``).
    motor: bool = False


@dataclass(frozen=True)
class BusStatus:
    """What the driver knows of the bus (a snapshot)."""

    port: str
    state: str
    connected: bool
    reconnects: int = 0
    #: Failed transactions over all transactions since the previous report (0..1).
    failure_ratio: float = 0.0
    last_error: str = ''
    counters: tuple[tuple[str, int], ...] = ()
    #: Read cycles (over the same window) in which telemetry was due and none fitted.
    telemetry_skipped: int = 0
    #: Seconds since the last complete telemetry sweep (None before the first).
    telemetry_age: float | None = None
    #: Read cycles over the same window (telemetry is behind when over 20 % were skipped).
    read_cycles: int = 0
    #: The attempt timeout the measured reply times give now [s] (None while disconnected).
    reply_timeout: float | None = None
    #: The watchdog's action (``on_timeout``: hold or unload), named while it is in force.
    on_timeout: str = ''


def _fmt(value: object) -> str:
    if value is None:
        return 'unknown'
    if isinstance(value, float):
        return f'{value:.3f}'
    return str(value)


def servo_health(status: ServoStatus, limits: HealthLimits, now: float,
                 offline: str = '') -> Health:
    """
    Level by thresholds: missing or out-of-range ERROR, near limits WARN, old data STALE.

    ``offline`` (why the port is closed, e.g. 'port lost'): STALE with that reason, whatever the
    last readings said: nothing of it is current.
    """
    values = tuple((k, _fmt(getattr(status, k))) for k in (
        'position', 'temperature', 'voltage', 'loaded', 'consecutive_failures', 'failures',
        'timeouts', 'bad_replies', 'missing', 'safe', 'last_error'))
    name = f'bus: servo {status.servo_id} ({status.joint})'
    if offline:
        age = 'never' if status.last_reply is None else f'{now - status.last_reply:.1f} s ago'
        return Health(name, Level.STALE, f'{offline} (last reply {age})', values)
    problems: list[tuple[Level, str]] = []
    if status.missing:
        problems.append((Level.ERROR, f'not answering ({status.consecutive_failures} failed '
                                      'reads in a row)'))
    t, v = status.temperature, status.voltage
    if t is not None and t >= limits.temperature_error:
        problems.append((Level.ERROR, f'temperature {t:.0f} °C >= {limits.temperature_error:.0f}'))
    elif t is not None and t >= limits.temperature_warn:
        problems.append((Level.WARN, f'temperature {t:.0f} °C >= {limits.temperature_warn:.0f}'))
    if v is not None and not limits.voltage_min <= v <= limits.voltage_max:
        problems.append((Level.ERROR, f'voltage {v:.2f} V outside '
                                      f'[{limits.voltage_min:.2f}, {limits.voltage_max:.2f}] V'))
    elif v is not None and v < limits.voltage_min + limits.voltage_warn_margin:
        problems.append((Level.WARN, f'voltage {v:.2f} V is low'))
    if status.safe:
        problems.append((Level.ERROR, 'unloaded for safety'))
    if status.consecutive_failures and not status.missing:
        problems.append((Level.WARN, f'{status.consecutive_failures} failed read(s) in a row'))
    if not problems and (status.last_reply is None
                         or now - status.last_reply > limits.stale_after):
        age = 'never' if status.last_reply is None else f'{now - status.last_reply:.1f} s ago'
        problems.append((Level.STALE, f'last reply {age}'))
    if not problems:
        return Health(name, Level.OK, 'OK', values)
    level = max(p[0] for p in problems if p[0] is not Level.STALE) if any(
        p[0] is not Level.STALE for p in problems) else Level.STALE
    return Health(name, level, '; '.join(p[1] for p in problems), values)


def servo_unsafe(status: ServoStatus, limits: HealthLimits) -> bool:
    """Too hot or outside the voltage range (an ERROR of :func:`servo_health`): unload it."""
    t, v = status.temperature, status.voltage
    return (t is not None and t >= limits.temperature_error) or (
        v is not None and not limits.voltage_min <= v <= limits.voltage_max)


def servo_fault(status: ServoStatus, limits: HealthLimits, now: float) -> str:
    """The servo's fault: its health message when that is an ERROR, else ''."""
    health = servo_health(status, limits, now)
    return health.message if health.level is Level.ERROR else ''


def bus_health(status: BusStatus) -> Health:
    """
    Disconnected ERROR; watchdog, > 5 % failed transactions or much skipped telemetry WARN.

    Telemetry skipped in over 20 % of the read cycles is a WARN; any skipped is named. The
    watchdog's WARN names the action applied (``...: unload applied``) if ``on_timeout`` is set.
    """
    values = (('port', status.port), ('state', status.state),
              ('reconnects', str(status.reconnects)),
              ('failure_ratio', f'{status.failure_ratio:.3f}'),
              ('telemetry_skipped', str(status.telemetry_skipped)),
              ('telemetry_age', _fmt(status.telemetry_age)),
              ('read_cycles', str(status.read_cycles)),
              ('reply_timeout', _fmt(status.reply_timeout)),
              ('last_error', status.last_error)) + tuple(
                  (k, str(v)) for k, v in status.counters)
    if not status.connected:
        return Health('bus', Level.ERROR, f'port {status.port} unavailable: '
                                          f'{status.last_error or "not connected"}', values)
    skipped = ''
    if status.telemetry_skipped:
        age = 'none yet' if status.telemetry_age is None else f'{status.telemetry_age:.1f} s ago'
        skipped = (f'telemetry skipped in {status.telemetry_skipped} of {status.read_cycles} '
                   f'read cycles, positions first (last full sweep {age})')
    if status.state == 'torque_off':
        return Health('bus', Level.WARN, 'torque off (enable_torque false): every servo unloaded, '
                                         'joint commands refused', values)
    if status.state == 'watchdog':
        applied = f': {status.on_timeout} applied' if status.on_timeout else ''
        return Health('bus', Level.WARN,
                      f'no joint command within the watchdog timeout{applied}', values)
    failed = status.failure_ratio > 0.05
    if failed or status.telemetry_skipped > 0.2 * status.read_cycles:
        failures = f'{status.failure_ratio:.0%} of transactions failed' if failed else ''
        return Health('bus', Level.WARN, '; '.join(filter(None, (failures, skipped))), values)
    return Health('bus', Level.OK, '; '.join(filter(None, (status.state, skipped))), values)
