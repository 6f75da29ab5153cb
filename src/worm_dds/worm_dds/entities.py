"""Publisher, Subscription and Timer with rclpy's API, over Cyclone DDS readers and writers."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from cyclonedds.core import InstanceState, ReadCondition, SampleState, ViewState
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader

from worm_dds.cdr import codec
from worm_dds.private import RawReader, RawWriter
from worm_dds.qos import QoSProfile, to_cyclone
from worm_dds.time import Clock, Duration, Time
from worm_dds.typesupport import ros_type_name, type_hash


__all__ = ['Publisher', 'Subscription', 'Timer']

_NEW = SampleState.NotRead | ViewState.Any | InstanceState.Any
_ANY = SampleState.Any | ViewState.Any | InstanceState.Any


class Publisher:
    """Writes messages of one type to one topic."""

    def __init__(self, context: Any, msg_type: type, topic: str, qos: QoSProfile) -> None:
        self.msg_type = msg_type
        self.topic_name = topic
        self.qos_profile = qos
        dds_topic = context.topic(topic, msg_type)
        self._context = context
        self._writer = DataWriter(context.participant, dds_topic,
                                  qos=to_cyclone(qos, type_hash(ros_type_name(msg_type)),
                                                 writer=True))
        self._raw: RawWriter | None = RawWriter(self._writer)
        self.guid = self._writer.get_guid().bytes
        self._serialize = codec(msg_type).serialize

    @property
    def topic(self) -> str:
        """The fully qualified topic name."""
        return self.topic_name

    def publish(self, msg: Any) -> None:
        """Publish a message of this publisher's type, or its serialized CDR bytes."""
        if not self._context.ok():  # as rcl: publishing needs a live context
            raise RuntimeError("Failed to publish: publisher's context is invalid")
        if isinstance(msg, (bytes, bytearray, memoryview)):
            data = bytes(msg)
            data = data.ljust((len(data) + 3) & ~3, b'\0')
        elif isinstance(msg, self.msg_type):
            data = self._serialize(msg)
        else:
            raise TypeError(f'Expected {self.msg_type.__name__}, got {type(msg).__name__}')
        if self._raw is None:
            raise RuntimeError(f'failed to publish on {self.topic_name}: publisher destroyed')
        ret = self._raw.write(data)
        if ret < 0:
            raise RuntimeError(f'failed to publish on {self.topic_name}: DDS error {ret}')

    def get_subscription_count(self) -> int:
        """Number of matched subscriptions."""
        return len(self._writer.get_matched_subscriptions())

    def wait_for_all_acked(self, timeout: Duration | None = None) -> bool:
        """Block until every matched reliable reader acknowledged all data, or the timeout."""
        ns = -1 if timeout is None else timeout.nanoseconds
        return bool(self._writer.wait_for_acks(ns if ns >= 0 else 2**63 - 1))

    def destroy(self) -> None:
        """Delete the writer."""
        self._writer = None  # type: ignore[assignment]
        self._raw = None


class Subscription:
    """Delivers messages of one topic to a callback, from the executor."""

    def __init__(self, context: Any, msg_type: type, topic: str,
                 callback: Callable[[Any], None], qos: QoSProfile, raw: bool = False) -> None:
        self.msg_type = msg_type
        self.topic_name = topic
        self.callback = callback
        self.qos_profile = qos
        self.raw = raw
        dds_topic = context.topic(topic, msg_type)
        self._reader = DataReader(context.participant, dds_topic,
                                  qos=to_cyclone(qos, type_hash(ros_type_name(msg_type))))
        self._raw: RawReader | None = RawReader(self._reader)
        self.condition = ReadCondition(self._reader, _NEW)
        self.guid = self._reader.get_guid().bytes
        self._deserialize = codec(msg_type).deserialize

    @property
    def topic(self) -> str:
        """The fully qualified topic name."""
        return self.topic_name

    def take(self, limit: int = 64) -> list[Any]:
        """Take up to ``limit`` samples with data (messages, or bytes if raw)."""
        if self._raw is None:
            raise RuntimeError(f'failed to take from {self.topic_name}: subscription destroyed')
        taken = self._raw.take(_ANY, limit)
        if isinstance(taken, int):
            raise RuntimeError(f'failed to take from {self.topic_name}: DDS error {taken}')
        out = []
        for data, info in taken:
            if not info.valid_data:  # writer gone (NOT_ALIVE_NO_WRITERS) or disposed
                continue
            out.append(bytes(data) if self.raw else self._deserialize(data))
        return out

    def get_publisher_count(self) -> int:
        """Number of matched publishers."""
        return len(self._reader.get_matched_publications())

    def destroy(self) -> None:
        """Delete the reader."""
        self._reader = None  # type: ignore[assignment]
        self._raw = None


class Timer:
    """Calls ``callback`` every ``timer_period_ns`` of ``clock``'s time."""

    def __init__(self, callback: Callable[[], Any], period_ns: int, clock: Clock,
                 autostart: bool = True) -> None:
        if period_ns < 0:
            raise ValueError(f'timer period must not be negative: {period_ns} ns')
        self.callback = callback
        self._period = int(period_ns)
        self.clock = clock
        self._canceled = not autostart
        self._next = clock.now().nanoseconds + self._period

    @property
    def timer_period_ns(self) -> int:
        """The period in nanoseconds."""
        return self._period

    @timer_period_ns.setter
    def timer_period_ns(self, value: int) -> None:
        self._period = int(value)
        self.reset()

    def is_canceled(self) -> bool:
        """True after cancel()."""
        return self._canceled

    def cancel(self) -> None:
        """Stop calling back until reset()."""
        self._canceled = True

    def reset(self) -> None:
        """Restart the period from now."""
        self._canceled = False
        self._next = self.clock.now().nanoseconds + self._period

    def is_ready(self) -> bool:
        """True if the next call is due."""
        return not self._canceled and self.clock.now().nanoseconds >= self._next

    def time_until_next_call(self) -> int | None:
        """Nanoseconds until the next call (negative if overdue), None if canceled."""
        if self._canceled:
            return None
        return self._next - self.clock.now().nanoseconds

    def call(self) -> None:
        """Advance the schedule (skipping missed periods, as rcl does) and call back."""
        now = self.clock.now().nanoseconds
        if now < self._next - self._period:  # time jumped back (sim time restarted)
            self._next = now
        self._next += self._period
        if self._period and self._next <= now:
            self._next = now + self._period - (now - self._next) % self._period
        self.callback()

    def destroy(self) -> None:
        """Cancel the timer for good."""
        self._canceled = True


def period_from_seconds(timer_period_sec: float) -> int:
    """Rclpy's conversion of a period in seconds to nanoseconds."""
    return Duration(seconds=timer_period_sec).nanoseconds


def stamp(time: Time) -> Any:
    """A builtin_interfaces/Time of ``time``."""
    return time.to_msg()
