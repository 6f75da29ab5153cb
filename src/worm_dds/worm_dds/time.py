"""Time, Duration and clocks with rclpy's API (rclpy.time, rclpy.duration, rclpy.clock)."""

from __future__ import annotations

from enum import IntEnum
import threading
import time as _time
from typing import Any

from worm_dds.typesupport import message_class


__all__ = ['Clock', 'ClockType', 'Duration', 'ROSClock', 'Time']

_NS = 1_000_000_000


class ClockType(IntEnum):
    """rcl_clock_type_t."""

    UNINITIALIZED = 0
    ROS_TIME = 1
    SYSTEM_TIME = 2
    STEADY_TIME = 3


class Duration:
    """A signed span of time in nanoseconds."""

    __slots__ = ('_ns',)

    def __init__(self, *, seconds: float = 0, nanoseconds: int = 0) -> None:
        self._ns = int(seconds * _NS) + int(nanoseconds)

    @property
    def nanoseconds(self) -> int:
        """The duration in nanoseconds."""
        return self._ns

    def to_msg(self) -> Any:
        """builtin_interfaces/Duration."""
        sec, nsec = divmod(self._ns, _NS)
        return message_class('builtin_interfaces/msg/Duration')(sec=sec, nanosec=nsec)

    @classmethod
    def from_msg(cls, msg: Any) -> Duration:
        """From builtin_interfaces/Duration."""
        return cls(seconds=msg.sec, nanoseconds=msg.nanosec)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Duration) and self._ns == other._ns

    def __lt__(self, other: Duration) -> bool:
        return self._ns < other._ns

    def __le__(self, other: Duration) -> bool:
        return self._ns <= other._ns

    def __hash__(self) -> int:
        return hash(self._ns)

    def __repr__(self) -> str:
        return f'Duration(nanoseconds={self._ns})'


class Time:
    """A point in time of a clock type, in nanoseconds."""

    __slots__ = ('_ns', '_clock_type')

    def __init__(self, *, seconds: float = 0, nanoseconds: int = 0,
                 clock_type: ClockType = ClockType.SYSTEM_TIME) -> None:
        ns = int(seconds * _NS) + int(nanoseconds)
        if ns < 0:
            raise ValueError('Seconds value must not be negative')
        self._ns = ns
        self._clock_type = ClockType(clock_type)

    @property
    def nanoseconds(self) -> int:
        """Nanoseconds since the clock's epoch."""
        return self._ns

    @property
    def clock_type(self) -> ClockType:
        """The type of clock this time belongs to."""
        return self._clock_type

    def seconds_nanoseconds(self) -> tuple[int, int]:
        """(seconds, nanoseconds) with 0 <= nanoseconds < 1e9."""
        sec, nsec = divmod(self._ns, _NS)
        return int(sec), int(nsec)

    def to_msg(self) -> Any:
        """builtin_interfaces/Time."""
        sec, nsec = self.seconds_nanoseconds()
        return message_class('builtin_interfaces/msg/Time')(sec=sec, nanosec=nsec)

    @classmethod
    def from_msg(cls, msg: Any, clock_type: ClockType = ClockType.ROS_TIME) -> Time:
        """From builtin_interfaces/Time."""
        return cls(seconds=msg.sec, nanoseconds=msg.nanosec, clock_type=clock_type)

    def __add__(self, other: Duration) -> Time:
        if not isinstance(other, Duration):
            return NotImplemented
        return Time(nanoseconds=self._ns + other.nanoseconds, clock_type=self._clock_type)

    __radd__ = __add__

    def __sub__(self, other: Any) -> Any:
        if isinstance(other, Time):
            if other.clock_type != self._clock_type:
                raise TypeError("Can't subtract times with different clock types")
            return Duration(nanoseconds=self._ns - other.nanoseconds)
        if isinstance(other, Duration):
            return Time(nanoseconds=self._ns - other.nanoseconds, clock_type=self._clock_type)
        return NotImplemented

    def _check(self, other: Time) -> int:
        if not isinstance(other, Time):
            raise TypeError('Can only compare with Time')
        if other.clock_type != self._clock_type:
            raise TypeError("Can't compare times with different clock types")
        return other.nanoseconds

    def __eq__(self, other: object) -> bool:
        return (isinstance(other, Time) and self._ns == other._ns
                and self._clock_type == other._clock_type)

    def __lt__(self, other: Time) -> bool:
        return self._ns < self._check(other)

    def __le__(self, other: Time) -> bool:
        return self._ns <= self._check(other)

    def __gt__(self, other: Time) -> bool:
        return self._ns > self._check(other)

    def __ge__(self, other: Time) -> bool:
        return self._ns >= self._check(other)

    def __hash__(self) -> int:
        return hash((self._ns, self._clock_type))

    def __repr__(self) -> str:
        return f'Time(nanoseconds={self._ns}, clock_type={self._clock_type.name})'


class Clock:
    """A clock of the given type; ``now()`` reads it."""

    def __init__(self, *, clock_type: ClockType = ClockType.SYSTEM_TIME) -> None:
        self._clock_type = ClockType(clock_type)

    @property
    def clock_type(self) -> ClockType:
        """The clock's type."""
        return self._clock_type

    def now(self) -> Time:
        """The current time of this clock."""
        if self._clock_type == ClockType.STEADY_TIME:
            return Time(nanoseconds=_time.monotonic_ns(), clock_type=self._clock_type)
        return Time(nanoseconds=_time.time_ns(), clock_type=self._clock_type)


class ROSClock(Clock):
    """ROS time: system time, or the last /clock value while ROS time is active."""

    def __init__(self) -> None:
        super().__init__(clock_type=ClockType.ROS_TIME)
        self._lock = threading.Lock()
        self._active = False
        self._override_ns = 0

    @property
    def ros_time_is_active(self) -> bool:
        """True while the clock follows /clock (use_sim_time)."""
        return self._active

    def _set_ros_time_is_active(self, enabled: bool) -> None:
        with self._lock:
            self._active = enabled

    def set_ros_time_override(self, time: Time) -> None:
        """Set the simulated time."""
        with self._lock:
            self._override_ns = time.nanoseconds

    def now(self) -> Time:
        """Simulated time if active, else system time."""
        with self._lock:
            if self._active:
                return Time(nanoseconds=self._override_ns, clock_type=ClockType.ROS_TIME)
        return Time(nanoseconds=_time.time_ns(), clock_type=ClockType.ROS_TIME)
