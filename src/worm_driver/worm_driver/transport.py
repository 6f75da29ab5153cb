"""
The LX-16A transport: one bus over an injected port, request/response under a lock, retries.

The port is a pyserial ``Serial`` or anything with ``read(n)``, ``write(data)``, a ``timeout``
attribute and, optionally, ``reset_input_buffer()`` and ``close()`` (:class:`Transport`). A read
flushes the input, writes the request and waits for the matching reply (writes flush only when
they wait for their echo); an attempt lasts what the measured reply times allow
(:class:`ReplyTimer`, at most ``timeout``) and ends at once when a complete reply came bad; at
most ``retries + 1`` attempts (:class:`BusSettings`). A reply no servo could send
(:data:`~worm_driver.protocol.PLAUSIBLE`) is refused. Echo (:class:`EchoMode`): ``off``
(Hiwonder USB board: an echo heard anyway is named in errors), ``on`` (one-wire adapters; writes
wait for their echo) or ``auto`` (a frame byte-identical to a request just sent is an echo).
Every failure is a typed :class:`BusError` and is counted (:class:`BusCounters`); a failing port
call is a :class:`PortError`.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from enum import Enum
import sys
import threading
import time
from typing import Protocol

from worm_driver.errors import (
    BusError,
    BusTimeoutError,
    ChecksumError,
    CorruptReplyError,
    DriverConfigError,
    FrameError,
    ImplausibleReplyError,
    PortError,
    ProtocolError,
    ServoNotFoundError,
    UnexpectedReplyError,
)
from worm_driver.protocol import (
    BROADCAST_ID,
    check_plausible,
    Command,
    encode_frame,
    Frame,
    frame_length,
    is_read,
    pack_params,
    reply_length,
)
from worm_driver.reader import FrameKind, FrameReader


__all__ = ['ECHO_NOTE', 'PORT_ERRORS', 'Bus', 'BusCounters', 'BusSettings', 'Collected',
           'EchoMode', 'ReplyTimer', 'Transport']

#: What a failing port raises: pyserial's SerialException is an OSError, tcflush termios.error.
PORT_ERRORS: tuple[type[Exception], ...] = (OSError,)
if sys.platform != 'win32':  # termios is POSIX
    from termios import error as _TermiosError  # noqa: N812
    PORT_ERRORS = (OSError, _TermiosError)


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


class Bus:
    """Request/response access to the servos behind one port; thread-safe."""

    def __init__(self, transport: Transport, settings: BusSettings | None = None,
                 clock: Callable[[], float] = time.monotonic) -> None:
        self.transport = transport
        self.settings = settings or BusSettings()
        self.counters = BusCounters()
        self._clock = clock
        self._lock = threading.RLock()
        self._reader = self._new_reader()
        self._sent: deque[bytes] = deque(maxlen=16)
        self._timeout_set: float | None = None
        self._timer = ReplyTimer()
        #: (ID, command) of the last read if it needed a retry: a reply to it that comes later
        #: proves the timeout too short (ReplyTimer.late).
        self._timed_out: set[tuple[int, Command]] = set()
        #: The errors of the failed attempts of the last :meth:`transact` (empty if its first
        #: attempt succeeded), so a caller can tell timeouts from bad replies per servo.
        self.last_failures: tuple[BusError, ...] = ()

    def clock(self) -> float:
        """Now on the bus's clock [s] (the one its timeouts run on)."""
        return self._clock()

    @property
    def reply_timeout(self) -> float:
        """The timeout the next read attempt gets (see :class:`ReplyTimer`)."""
        return self._timer.timeout(self.settings)

    def configure(self, settings: BusSettings) -> None:
        """Use new timeout, retries and echo settings from the next transaction on."""
        with self._lock:
            self.settings = settings
            self._reader = self._new_reader()

    def _new_reader(self) -> FrameReader:
        """Request-shaped frames are read too, so an echo is recognised (even in echo off)."""
        return FrameReader(FrameKind.ANY)

    def write(self, servo_id: int, command: Command, *values: int) -> None:
        """Send a command that gets no reply (a write, or anything to the broadcast ID)."""
        request = encode_frame(servo_id, command, pack_params(command, values))
        with self._lock:
            self._flush_for_echo()
            self._send(request)
            self.counters.writes += 1
            if self.settings.echo is EchoMode.ON:
                self._await_echo(request)

    def write_many(self, commands: Sequence[tuple[int, Command, tuple[int, ...]]]) -> None:
        """Send several no-reply commands ``(id, command, values)`` back to back in one write."""
        frames = [encode_frame(i, c, pack_params(c, v)) for i, c, v in commands]
        with self._lock:
            self._flush_for_echo()
            self._sent.extend(frames)
            self._send(b''.join(frames))
            self.counters.writes += len(frames)
            if self.settings.echo is EchoMode.ON:
                for frame in frames:
                    self._await_echo(frame)

    def read(self, servo_id: int, command: Command, *, timeout: float | None = None,
             retries: int | None = None) -> tuple[int, ...]:
        """Send a read command to one servo and return its reply's fields."""
        return self.transact(servo_id, command, timeout=timeout, retries=retries).values()

    def transact(self, servo_id: int, command: Command, *, timeout: float | None = None,
                 retries: int | None = None) -> Frame:
        """Send read ``command`` to ``servo_id``; the reply frame, after retries if needed."""
        if not is_read(command):
            raise BusError(f'{command.name} gets no reply; use write()')
        if servo_id == BROADCAST_ID and command is not Command.ID_READ:
            raise BusError(f'{command.name} to the broadcast ID gets no reply')
        request = encode_frame(servo_id, command)
        retries = self.settings.retries if retries is None else retries
        errors: list[BusError] = []
        waits: list[float] = []
        with self._lock:
            self.last_failures = ()
            for attempt in range(retries + 1):
                if attempt:
                    self.counters.retries += 1
                lost = sum(isinstance(e, BusTimeoutError) for e in errors)
                waits.append(self._timer.timeout(self.settings, lost) if timeout is None
                             else timeout)
                try:
                    frame = self._attempt(request, servo_id, command, waits[-1])
                except (BusTimeoutError, CorruptReplyError, UnexpectedReplyError) as err:
                    errors.append(err)
                    self.last_failures = tuple(errors)
                    continue
                # a reply to this request that still comes is late, not a stranger
                self._timed_out = {(servo_id, command)} if errors else set()
                return frame
            self._timed_out = {(servo_id, command)}
        if all(type(e) is ServoNotFoundError for e in errors):
            self.counters.not_found += 1
            note = ECHO_NOTE if ECHO_NOTE in str(errors[-1]) else ''
            raise ServoNotFoundError(
                f'servo {servo_id}: no reply to {command.name} in {len(errors)} attempt(s) '
                f'of {", ".join(dict.fromkeys(f"{w * 1000:.0f}" for w in waits))} ms{note}')
        raise errors[-1]

    def collect(self, servo_id: int, command: Command, window: float) -> Collected:
        """Send a read and gather every reply for ``window`` seconds (scans, duplicate checks)."""
        request = encode_frame(servo_id, command)
        result = Collected()
        with self._lock:
            self._flush()
            self._send(request)
            self.counters.requests += 1
            deadline = self._clock() + window
            skipped = self._reader.skipped_bytes
            while (frame := self._next_frame(deadline, 10, result)) is not None:
                if self._is_echo(frame):
                    continue
                if frame.command is command and len(frame.params) + 3 == reply_length(command):
                    self.counters.replies += 1
                    result.frames.append(frame)
                else:
                    self.counters.unexpected += 1
            result.stray_bytes = self._reader.skipped_bytes - skipped + self._reader.buffered
        return result

    def close(self) -> None:
        """Close the transport if it can be closed; never raises."""
        close = getattr(self.transport, 'close', None)
        if close is not None:
            try:
                close()
            except OSError:
                pass

    def _attempt(self, request: bytes, servo_id: int, command: Command, timeout: float) -> Frame:
        self._flush()
        sent = self._clock()
        self._send(request)
        self.counters.requests += 1
        want = frame_length(reply_length(command))
        if self.settings.echo is EchoMode.ON:
            want += len(request)
        seen = Collected()
        skipped = self._reader.skipped_bytes
        while (frame := self._next_frame(sent + timeout, want, seen, skipped)) is not None:
            if self._is_echo(frame, seen):
                continue
            if ((frame.servo_id == servo_id or servo_id == BROADCAST_ID)
                    and frame.command is command
                    and len(frame.params) + 3 == reply_length(command)):
                try:
                    check_plausible(frame)
                except ImplausibleReplyError:
                    self.counters.implausible += 1
                    seen.implausible += 1
                    continue
                self.counters.replies += 1
                self._timer.record(self._clock() - sent)
                return frame
            if (frame.servo_id, frame.command) in self._timed_out:
                self._timer.late()  # a late reply to a request that timed out: not lost
                self._timed_out.clear()
            seen.unexpected += 1
            self.counters.unexpected += 1
        self.counters.timeouts += 1
        raise _attempt_failure(f'servo {servo_id} {command.name}', seen, timeout,
                               self._reader.skipped_bytes - skipped,
                               self.settings.echo is EchoMode.OFF)

    def _next_frame(self, deadline: float, want: int, seen: Collected,
                    skipped: int | None = None) -> Frame | None:
        """
        Next frame from the port before ``deadline``; protocol errors are counted.

        With ``skipped`` (the reader's skipped bytes when the request went out), it gives up as
        soon as ``want`` bytes came and were bad (corrupt, stray or implausible) with nothing
        left pending: a complete reply with a bad checksum is retried at once.
        """
        final = False
        while True:
            try:
                frame = self._reader.next_frame(final)
            except ChecksumError:
                self.counters.checksum_errors += 1
                seen.corrupt += 1
                continue
            except (FrameError, ProtocolError):
                self.counters.frame_errors += 1
                seen.corrupt += 1
                continue
            if frame is not None or final:
                return frame
            if skipped is not None and self._spoilt(want, seen, skipped):
                return None
            remaining = deadline - self._clock()
            if remaining <= 0:
                final = True  # nothing more will come: a held frame is accepted
                continue
            data = self._read(max(1, want - self._reader.buffered), remaining)
            seen.received_bytes += len(data)
            self._reader.feed(data)

    def _spoilt(self, want: int, seen: Collected, skipped: int) -> bool:
        """A reply's worth of bytes came, something was bad, and nothing may still complete."""
        bad = seen.corrupt or seen.implausible or self._reader.skipped_bytes > skipped
        return bool(bad) and seen.received_bytes >= want and self._reader.buffered <= 1 \
            and not self._reader.holding

    def _is_echo(self, frame: Frame, seen: Collected | None = None) -> bool:
        """A frame byte-identical to one just sent (in echo off too: it is named in errors)."""
        wire = frame.encode()
        off = self.settings.echo is EchoMode.OFF
        if wire not in (list(self._sent)[-1:] if off else self._sent):
            return False
        if off:
            self.counters.stray_echoes += 1
        else:
            self.counters.echoes += 1
        if seen is not None:
            seen.echo_bytes += len(wire)
        return True

    def _await_echo(self, request: bytes) -> None:
        seen = Collected()
        deadline = self._clock() + self.settings.timeout
        while (frame := self._next_frame(deadline, len(request), seen)) is not None:
            if frame.encode() == request:
                self.counters.echoes += 1
                return
            self.counters.unexpected += 1
        self.counters.missing_echoes += 1

    def _flush_for_echo(self) -> None:
        """Before a write: only a write that waits for its echo reads, so only it flushes."""
        if self.settings.echo is EchoMode.ON:
            self._flush()

    def _flush(self) -> None:
        """Drop what the reader holds and the port's pending input (if it can)."""
        self._reader.reset()
        reset = getattr(self.transport, 'reset_input_buffer', None)
        try:
            if reset is not None:
                reset()
        except PORT_ERRORS as err:
            self.counters.port_errors += 1
            raise PortError(f'flushing the port input failed: {err}') from err

    def _send(self, request: bytes) -> None:
        self._sent.append(request)
        try:
            self.transport.write(request)
        except PORT_ERRORS as err:
            self.counters.port_errors += 1
            raise PortError(f'writing {request.hex(" ")} failed: {err}') from err

    def _read(self, size: int, timeout: float) -> bytes:
        """Up to ``size`` bytes within ``timeout`` [s] (set on the port only when it changes)."""
        if self._timeout_set is None or abs(self._timeout_set - timeout) > 0.002:
            try:
                self.transport.timeout = timeout
            except PORT_ERRORS as err:
                self.counters.port_errors += 1
                raise PortError(f'setting the port timeout failed: {err}') from err
            self._timeout_set = timeout
        try:
            return bytes(self.transport.read(size))
        except PORT_ERRORS as err:
            self.counters.port_errors += 1
            raise PortError(f'reading the port failed: {err}') from err


def _attempt_failure(what: str, seen: Collected, timeout: float, garbage: int,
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
