"""
Every parameter of the bus node, as one frozen dataclass validated in ``__post_init__``.

Per-joint defaults (names, servo IDs, homes, directions, limits) come from
``worm_description.robot``; temperature and voltage thresholds from its ``ServoSpec``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from enum import Enum
import math
from typing import Any

from worm_description.errors import ParameterError
from worm_description.robot import default_robot, RobotParameters, ServoSpec
from worm_driver.errors import DriverConfigError, ReconfigureError
from worm_driver.health import HealthLimits
from worm_driver.mapping import JointMapping
from worm_driver.transport import BusSettings, EchoMode


__all__ = ['FIXED_WHILE_RUNNING', 'BusConfig', 'MoveTimePolicy', 'SafeAction']

_ROBOT = default_robot()
_SPEC = ServoSpec()

#: Fields a running driver cannot change: they fix the joint set the node reports.
FIXED_WHILE_RUNNING = frozenset({'ids', 'joint_names'})


class MoveTimePolicy(str, Enum):
    """How long each commanded move takes."""

    #: The time since the previous command, clamped to [move_time_min_ms, move_time_max_ms].
    ELAPSED = 'elapsed'
    #: Always ``move_time_ms``.
    FIXED = 'fixed'


class SafeAction(str, Enum):
    """What the servos do on a watchdog timeout or at shutdown."""

    HOLD = 'hold'
    UNLOAD = 'unload'


def _joint_default(attr: str) -> Any:
    return field(default_factory=lambda: tuple(getattr(j, attr) for j in _ROBOT.joints))


@dataclass(frozen=True)
class BusConfig:
    """Parameters of the bus node (names match the ROS parameters)."""

    port: str = '/dev/ttyUSB0'
    baud: int = 115200
    ids: tuple[int, ...] = _joint_default('servo_id')
    joint_names: tuple[str, ...] = _joint_default('name')
    homes: tuple[int, ...] = _joint_default('home_units')
    directions: tuple[int, ...] = _joint_default('direction')
    lower_limits: tuple[float, ...] = _joint_default('lower')
    upper_limits: tuple[float, ...] = _joint_default('upper')
    #: Clamp out-of-range commands to the limits (with a warning) instead of refusing them.
    clamp: bool = False
    read_rate: float = 50.0
    telemetry_rate: float = 2.0
    move_time: MoveTimePolicy = MoveTimePolicy.ELAPSED
    move_time_ms: int = 100
    move_time_min_ms: int = 20
    move_time_max_ms: int = 1000
    #: Fastest first move after idle (start, watchdog, reconnect) [rad/s]: its move time is at
    #: least the farthest joint's distance over this speed (the rated speed is 5.5 rad/s).
    first_move_speed: float = 2.0
    watchdog_timeout: float = 0.5
    on_timeout: SafeAction = SafeAction.HOLD
    on_shutdown: SafeAction = SafeAction.HOLD
    echo: EchoMode = EchoMode.AUTO
    timeout: float = 0.05
    #: Shortest attempt once replies are timed (see ``BusSettings.min_timeout``) [s].
    min_timeout: float = 0.0025
    retries: int = 2
    temperature_warn: float = _SPEC.temperature_max - 20.0
    temperature_error: float = _SPEC.temperature_max - 10.0
    voltage_min: float = _SPEC.voltage_min
    voltage_max: float = _SPEC.voltage_max
    voltage_warn_margin: float = 0.3
    stale_after: float = 2.0
    #: Consecutive failed reads after which a servo is reported missing.
    missing_after: int = 3
    #: Seconds between single-attempt retries of a missing servo.
    missing_retry: float = 0.5
    reconnect_min: float = 0.05
    reconnect_max: float = 0.4
    #: Fastest motor-mode speed ``motor_speeds`` may ask for [rad/s].
    motor_speed_max: float = _SPEC.max_speed
    #: Seconds a ``motor_speeds`` setting lasts unless set again; then the motors stop.
    motor_timeout: float = 1.0

    def __post_init__(self) -> None:
        for name in ('move_time', 'on_timeout', 'on_shutdown', 'echo'):
            self._coerce(name)
        for name in ('ids', 'joint_names', 'homes', 'directions', 'lower_limits', 'upper_limits'):
            object.__setattr__(self, name, tuple(getattr(self, name)))
        n = len(self.ids)
        for name in ('joint_names', 'homes', 'directions', 'lower_limits', 'upper_limits'):
            if len(getattr(self, name)) != n:
                raise DriverConfigError(
                    f'{name} has {len(getattr(self, name))} values for {n} servo ids: '
                    f'{list(getattr(self, name))}')
        try:
            self.robot()
        except ParameterError as err:
            raise DriverConfigError(str(err)) from err
        self._check_numbers()

    def _coerce(self, name: str) -> None:
        kind = {f.name: f.type for f in fields(self)}[name]
        enums: dict[str, type[Enum]] = {'move_time': MoveTimePolicy, 'echo': EchoMode}
        enum = enums.get(name, SafeAction)
        try:
            object.__setattr__(self, name, enum(getattr(self, name)))
        except ValueError:
            choices = '|'.join(e.value for e in enum)
            raise DriverConfigError(
                f'{name} {getattr(self, name)!r} must be one of {choices} ({kind})') from None

    def _check_numbers(self) -> None:
        checks = [
            ('baud', self.baud > 0), ('read_rate', 0 < self.read_rate <= 1000),
            ('telemetry_rate', 0 < self.telemetry_rate <= self.read_rate),
            ('move_time_ms', 0 <= self.move_time_ms <= _SPEC.move_time_max_ms),
            ('move_time_min_ms', 0 <= self.move_time_min_ms <= self.move_time_max_ms),
            ('move_time_max_ms', self.move_time_max_ms <= _SPEC.move_time_max_ms),
            ('first_move_speed', 0 < self.first_move_speed <= _SPEC.max_speed),
            ('watchdog_timeout', 0 < self.watchdog_timeout <= 60),
            ('temperature_warn', self.temperature_warn < self.temperature_error),
            ('voltage_min', 0 < self.voltage_min < self.voltage_max),
            ('voltage_warn_margin', self.voltage_warn_margin >= 0),
            ('stale_after', self.stale_after > 0), ('missing_after', self.missing_after >= 1),
            ('missing_retry', self.missing_retry > 0),
            ('reconnect_min', 0 < self.reconnect_min <= self.reconnect_max <= 10),
            ('motor_speed_max', 0 < self.motor_speed_max <= _SPEC.max_speed),
            ('motor_timeout', 0 < self.motor_timeout <= 60),
        ]
        for name, ok in checks:
            value = getattr(self, name)
            if not ok or (isinstance(value, float) and not math.isfinite(value)):
                raise DriverConfigError(f'{name} = {value!r} is out of range')
        self.bus_settings()

    @classmethod
    def from_parameters(cls, values: Mapping[str, Any]) -> BusConfig:
        """Build from a parameter mapping (ROS parameters or YAML); unknown names are refused."""
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(values) - known)
        if unknown:
            raise DriverConfigError(f'unknown bus parameter(s): {", ".join(unknown)}')
        return cls(**dict(values))

    def move_time_for(self, elapsed: float | None) -> int:
        """Move time [ms] of a command ``elapsed`` s after the previous one (None: first one)."""
        if self.move_time is MoveTimePolicy.FIXED or elapsed is None:
            return self.move_time_ms
        return min(max(int(round(elapsed * 1000)), self.move_time_min_ms), self.move_time_max_ms)

    def changes_to(self, new: BusConfig) -> tuple[str, ...]:
        """
        The fields ``new`` changes, in field order, if a running driver may apply them.

        ReconfigureError names a change of :data:`FIXED_WHILE_RUNNING` (the joint set).
        """
        changed = tuple(f.name for f in fields(self)
                        if getattr(self, f.name) != getattr(new, f.name))
        fixed = [f'{n} {list(getattr(self, n))} -> {list(getattr(new, n))}'
                 for n in changed if n in FIXED_WHILE_RUNNING]
        if fixed:
            raise ReconfigureError(f'{"; ".join(fixed)}: the joint set cannot change while the '
                                   'driver runs (restart it)')
        return changed

    def robot(self) -> RobotParameters:
        """The robot parameters with this config's per-joint values."""
        return _ROBOT.with_overrides({
            'servo_ids': self.ids, 'joint_names': self.joint_names, 'homes': self.homes,
            'directions': self.directions, 'lower_limits': self.lower_limits,
            'upper_limits': self.upper_limits})

    def mapping(self) -> JointMapping:
        """Units ↔ radians for every joint."""
        return JointMapping.from_robot(self.robot(), clamp=self.clamp)

    def bus_settings(self) -> BusSettings:
        """Timeout, retries and echo mode of the bus."""
        return BusSettings(self.timeout, self.retries, self.echo, self.min_timeout)

    def health_limits(self) -> HealthLimits:
        """Thresholds of the health rules."""
        return HealthLimits(self.temperature_warn, self.temperature_error, self.voltage_min,
                            self.voltage_max, self.voltage_warn_margin, self.stale_after)
