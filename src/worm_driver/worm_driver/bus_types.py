"""
The values of the LX-16A bus: its transport protocol, echo modes, settings and counters.

Re-exported by :mod:`worm_driver.bus`, which uses them.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from enum import Enum
from typing import Protocol

from worm_driver.errors import (
    BusError,
    BusTimeoutError,
    CorruptReplyError,
    DriverConfigError,
    ServoNotFoundError,
    UnexpectedReplyError,
)
from worm_driver.protocol import Frame


__all__ = ['BusCounters', 'BusSettings', 'Collected', 'EchoMode', 'ReplyTimer', 'Transport',
           'ECHO_NOTE', 'attempt_failure']


class Transport(Protocol):
    """What the bus needs of a port (pyserial's ``Serial`` is one)."""

    timeout: float | None

    def read(self, size: int = 1) -> bytes:
        """Up to ``size`` bytes, fewer after ``timeout`` seconds."""

    def write(self, data: bytes) -> int | None:
        """Queue ``data`` for sending."""


class EchoMode(str, Enum):
    """How the bus treats its own bytes coming back on a one-wire line."""

    OFF = 'off'
    ON = 'on'
    AUTO = 'auto'


@dataclass(frozen=True)
class BusSettings:
    """Timing and echo settings; defaults suit the Hiwonder USB/TTL board."""

    #: Seconds to wait for a reply on one attempt (libraries need >= 20 ms through USB).
    timeout: float = 0.05
    #: Extra attempts after a failed one.
    retries: int = 2
    echo: EchoMode = EchoMode.AUTO
    #: Shortest attempt once replies have been timed: a first attempt lasts twice the smoothed
    #: reply time, within [min_timeout, timeout], and each retry twice as long as the one
    #: before. None (or ``>= timeout``): every attempt lasts ``timeout``.
    min_timeout: float | None = None

    def __post_init__(self) -> None:
        if not 0.001 <= self.timeout <= 5.0:
            raise DriverConfigError(f'bus timeout {self.timeout} s is outside 0.001..5 s')
        if self.min_timeout is not None and not 0.001 <= self.min_timeout <= 5.0:
            raise DriverConfigError(f'bus min_timeout {self.min_timeout} s is outside 0.001..5 s')
        if not 0 <= self.retries <= 10:
            raise DriverConfigError(f'bus retries {self.retries} is outside 0..10')
        object.__setattr__(self, 'echo', EchoMode(self.echo))


@dataclass
class BusCounters:
    """What happened on the bus since it was created (for diagnostics)."""

    requests: int = 0
    writes: int = 0
    replies: int = 0
    retries: int = 0
    timeouts: int = 0
    not_found: int = 0
    checksum_errors: int = 0
    frame_errors: int = 0
    unexpected: int = 0
    #: Well-formed replies with a value no servo reports (phantom or corrupt frames).
    implausible: int = 0
    echoes: int = 0
    #: Echoes heard in echo off (the adapter echoes: echo off is the wrong setting for it).
    stray_echoes: int = 0
    missing_echoes: int = 0
    port_errors: int = 0

    def as_dict(self) -> dict[str, int]:
        """A copy as a plain dict."""
        return asdict(self)


@dataclass
class Collected:
    """Every reply heard within a listening window, and how many bad frames came with them."""

    frames: list[Frame] = field(default_factory=list)
    corrupt: int = 0
    implausible: int = 0
    unexpected: int = 0
    received_bytes: int = 0
    #: Bytes of our own requests heard back (echoes).
    echo_bytes: int = 0
    #: Bytes that were not part of any valid frame (garbage, collisions).
    stray_bytes: int = 0


class ReplyTimer:
    """
    How long replies take, smoothed as TCP does (RFC 6298): the attempt timeout it allows.

    ``srtt`` (and ``rttvar``, reported) follow each measured reply time; the timeout of a first
    attempt is ``2 * srtt`` within ``[settings.min_timeout, settings.timeout]``, doubled for each
    retry, and the full ``settings.timeout`` until a reply has been timed. Not TCP's
    ``srtt + 4 * rttvar``: on a loaded host the deviation made every lost reply cost 15-25 ms.
    A lost reply and a late one look the same when the timeout expires; a late one shows itself
    afterwards, as a second reply to a request already answered (as TCP's Eifel detection).
    :meth:`late` then doubles ``stretch`` (at most 4), which multiplies the timeout, and each
    reply timed decays it by 3 % towards 1: lost replies cost the short timeout, late ones
    lengthen it while the host is slow.
    """

    def __init__(self) -> None:
        self.srtt: float | None = None
        self.rttvar = 0.0
        self.stretch = 1.0

    def late(self) -> None:
        """A reply came after its attempt had timed out: the timeout was too short."""
        self.stretch = min(2.0 * self.stretch, 4.0)

    def record(self, rtt: float) -> None:
        """One reply took ``rtt`` seconds from the request's write to its last byte."""
        self.stretch = max(1.0, 0.97 * self.stretch)
        if self.srtt is None:
            self.srtt, self.rttvar = rtt, rtt / 2
        else:
            self.rttvar = 0.75 * self.rttvar + 0.25 * abs(self.srtt - rtt)
            self.srtt = 0.875 * self.srtt + 0.125 * rtt

    def timeout(self, settings: BusSettings, attempt: int = 0) -> float:
        """The timeout of attempt ``attempt`` (0: the first) under ``settings``."""
        floor = settings.min_timeout
        if self.srtt is None or floor is None or floor >= settings.timeout:
            return settings.timeout
        first = max(2 * self.srtt * self.stretch, floor)
        return min(first * RETRY_GROWTH ** attempt, settings.timeout)


#: Each retry's timeout over the one before (a slow reply gets a longer second chance).
RETRY_GROWTH = 2.0

#: Added to a "no reply" error in echo off when only our own request came back.
ECHO_NOTE = ' (only our request came back: the adapter echoes; set echo on or auto)'


def attempt_failure(what: str, seen: Collected, timeout: float, garbage: int,
                    echo_off: bool) -> BusError:
    """The typed error of a read attempt that heard ``seen`` (and ``garbage``), no valid reply."""
    if seen.corrupt or garbage or seen.implausible:
        return CorruptReplyError(
            f'{what}: {seen.corrupt} corrupt frame(s), {seen.implausible} implausible '
            f'and {garbage} stray byte(s), no valid reply (two servos on one ID?)')
    if seen.unexpected:
        return UnexpectedReplyError(f'{what}: {seen.unexpected} reply(ies) from another ID '
                                    'or command, none matching')
    if seen.received_bytes > seen.echo_bytes:
        return BusTimeoutError(f'{what}: reply incomplete after {timeout * 1000:.1f} ms')
    note = ECHO_NOTE if seen.echo_bytes and echo_off else ''
    return ServoNotFoundError(f'{what}: no reply within {timeout * 1000:.1f} ms{note}')
