"""
One LX-16A bus over an injected transport: request/response under a lock, echo handling, retries.

The transport is a pyserial port or anything with ``read(n)``, ``write(data)``, a ``timeout``
attribute and, optionally, ``reset_input_buffer()`` and ``close()``. Each read flushes the input,
writes the request and waits for the matching reply (a write reads nothing, so it flushes only
when it must wait for its echo: the next read flushes anyway); an attempt is bounded by
twice its timeout and the number of attempts by ``retries + 1``. Echo handling: ``off`` (the
Hiwonder USB board), ``on`` (one-wire adapters: the host hears its own request before the reply,
and writes wait for their echo) or ``auto`` (a received frame byte-identical to a request just sent
is dropped as an echo). Every failure is a typed :class:`BusError` and is counted.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Sequence
import threading
import time

from worm_driver.bus_types import BusCounters, BusSettings, Collected, EchoMode, Transport
from worm_driver.errors import (
    BusError,
    BusTimeoutError,
    ChecksumError,
    CorruptReplyError,
    FrameError,
    PortError,
    ProtocolError,
    ServoNotFoundError,
    UnexpectedReplyError,
)
from worm_driver.protocol import (
    BROADCAST_ID,
    Command,
    encode_frame,
    Frame,
    frame_length,
    is_read,
    pack_params,
    reply_length,
)
from worm_driver.reader import FrameKind, FrameReader


try:
    from termios import error as _TermiosError  # noqa: N812
except ImportError:  # not POSIX
    _TermiosError = OSError

#: What a failing port raises: pyserial's SerialException is an OSError, tcflush termios.error.
_PORT_ERRORS = (OSError, _TermiosError)

__all__ = ['Bus', 'BusCounters', 'BusSettings', 'Collected', 'EchoMode', 'Transport']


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
        #: The errors of the failed attempts of the last :meth:`transact` (empty if its first
        #: attempt succeeded), so a caller can tell timeouts from bad replies per servo.
        self.last_failures: tuple[BusError, ...] = ()

    def configure(self, settings: BusSettings) -> None:
        """Use new timeout, retries and echo settings from the next transaction on."""
        with self._lock:
            self.settings = settings
            self._reader = self._new_reader()

    def _new_reader(self) -> FrameReader:
        """Echo off accepts only reply-shaped frames; otherwise echoes must be recognised too."""
        off = self.settings.echo is EchoMode.OFF
        return FrameReader(FrameKind.REPLY if off else FrameKind.ANY)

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
        timeout = self.settings.timeout if timeout is None else timeout
        retries = self.settings.retries if retries is None else retries
        errors: list[BusError] = []
        with self._lock:
            self.last_failures = ()
            for attempt in range(retries + 1):
                if attempt:
                    self.counters.retries += 1
                try:
                    return self._attempt(request, servo_id, command, timeout)
                except (BusTimeoutError, CorruptReplyError, UnexpectedReplyError) as err:
                    errors.append(err)
                    self.last_failures = tuple(errors)
        if all(type(e) is ServoNotFoundError for e in errors):
            self.counters.not_found += 1
            raise ServoNotFoundError(
                f'servo {servo_id}: no reply to {command.name} in {len(errors)} attempt(s) '
                f'of {timeout * 1000:.0f} ms')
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
        self._send(request)
        self.counters.requests += 1
        want = frame_length(reply_length(command))
        if self.settings.echo is EchoMode.ON:
            want += len(request)
        seen = Collected()
        deadline = self._clock() + timeout
        unexpected = 0
        skipped = self._reader.skipped_bytes
        while (frame := self._next_frame(deadline, want, seen)) is not None:
            if self._is_echo(frame):
                continue
            if ((frame.servo_id == servo_id or servo_id == BROADCAST_ID)
                    and frame.command is command
                    and len(frame.params) + 3 == reply_length(command)):
                self.counters.replies += 1
                return frame
            unexpected += 1
            self.counters.unexpected += 1
        self.counters.timeouts += 1
        what = f'servo {servo_id} {command.name}'
        garbage = self._reader.skipped_bytes - skipped
        if seen.corrupt or garbage:
            raise CorruptReplyError(f'{what}: {seen.corrupt} corrupt frame(s) and {garbage} '
                                    'stray byte(s), no valid reply (two servos on one ID?)')
        if unexpected:
            raise UnexpectedReplyError(f'{what}: {unexpected} reply(ies) from another ID or '
                                       'command, none matching')
        if seen.received_bytes:
            raise BusTimeoutError(f'{what}: reply incomplete after {timeout * 1000:.0f} ms')
        raise ServoNotFoundError(f'{what}: no reply within {timeout * 1000:.0f} ms')

    def _next_frame(self, deadline: float, want: int, seen: Collected) -> Frame | None:
        """Next frame from the port before ``deadline``; protocol errors are counted."""
        while True:
            try:
                frame = self._reader.next_frame()
            except ChecksumError:
                self.counters.checksum_errors += 1
                seen.corrupt += 1
                continue
            except (FrameError, ProtocolError):
                self.counters.frame_errors += 1
                seen.corrupt += 1
                continue
            if frame is not None:
                return frame
            remaining = deadline - self._clock()
            if remaining <= 0:
                return None
            data = self._read(max(1, want - self._reader.buffered), remaining)
            seen.received_bytes += len(data)
            self._reader.feed(data)

    def _is_echo(self, frame: Frame) -> bool:
        if self.settings.echo is EchoMode.OFF or frame.encode() not in self._sent:
            return False
        self.counters.echoes += 1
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
        self._reader.reset()
        reset = getattr(self.transport, 'reset_input_buffer', None)
        try:
            if reset is not None:
                reset()
        except _PORT_ERRORS as err:
            self.counters.port_errors += 1
            raise PortError(f'flushing the port input failed: {err}') from err

    def _send(self, request: bytes) -> None:
        self._sent.append(request)
        try:
            self.transport.write(request)
        except _PORT_ERRORS as err:
            self.counters.port_errors += 1
            raise PortError(f'writing {request.hex(" ")} failed: {err}') from err

    def _read(self, size: int, timeout: float) -> bytes:
        try:
            if self._timeout_set is None or abs(self._timeout_set - timeout) > 0.002:
                self.transport.timeout = timeout
                self._timeout_set = timeout
            return bytes(self.transport.read(size))
        except _PORT_ERRORS as err:
            self.counters.port_errors += 1
            raise PortError(f'reading the port failed: {err}') from err
