"""
The virtual LX-16A bus: a pseudo-terminal whose slave is linked at a path, servo models behind it.

``with VirtualBus('/tmp/worm-bus', ids=(1, 2, 3, 4, 5)) as vbus:`` opens a pty in raw mode,
symlinks its slave at the path and serves it from a thread; any LX-16A library opens the path as
a serial port. Options: ``echo`` (a one-wire adapter: the host hears its own bytes),
``wire_timing`` (bytes take 10 bits at ``baud`` on a half-duplex wire, replies come
``reply_latency`` after a request ends) and :class:`~worm_driver.virtual.faults.Faults`, which may
be changed at run time. :meth:`VirtualBus.unplug` / :meth:`VirtualBus.replug` close the pty and
bring up a new one at the same path, as an unplugged and replugged USB adapter does; from another
process, SIGUSR1 and SIGUSR2 do the same (see :func:`install_signal_handlers`).

The wire model works on absolute times: one busy-until time for the half-duplex wire, a request's
bytes starting when the server sees them or when the wire frees, whichever is later, so lateness
never accumulates over back-to-back frames. By default the server waits in the kernel (select)
until a reply is due: ~0.1 ms late on a loaded VM, and no CPU while it waits. With ``poll`` it
trades CPU for timing: it sleeps until 0.5 ms before a reply's time and polls for the rest (a few
microseconds late), and polls for ``poll`` s after each reply, so it sees the next request within
~10 µs instead of waking ~50 µs after it (and the host's write need not wake it).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
import heapq
import os
from pathlib import Path
import select
import signal
import threading
import time

from worm_description.robot import default_robot
from worm_driver.errors import EmulatorError
from worm_driver.protocol import BROADCAST_ID, Command, Frame, MAX_ID
from worm_driver.reader import FrameKind, FrameReader
from worm_driver.virtual.faults import collide, Faults
from worm_driver.virtual.model import VirtualServo
from worm_driver.virtual.pty_link import check_link, close_linked_pty, open_linked_pty


__all__ = ['VirtualBus', 'install_signal_handlers']

#: A write due within this is waited for by polling, not sleeping (select() oversleeps by
#: up to ~0.3 ms on a loaded VM, and time.sleep(0) takes ~0.1 ms).
_SPIN = 0.0005


def _home_positions() -> dict[int, int]:
    return {j.servo_id: j.home_units for j in default_robot().joints}


class VirtualBus:
    """Virtual servos served on a pty linked at ``link``; a context manager."""

    def __init__(self, link: str | Path, ids: Iterable[int] = (1, 2, 3, 4, 5), *,
                 echo: bool = False, wire_timing: bool = False, faults: Faults | None = None,
                 reply_latency: float = 0.0001, baud: int = 115200, poll: float = 0.0,
                 clock: Callable[[], float] = time.monotonic) -> None:
        self.link = Path(link)
        check_link(self.link)  # before any resource: a bad folder is a one-line error
        ids = tuple(ids)
        if not ids or len(set(ids)) != len(ids) or not all(0 <= i <= MAX_ID for i in ids):
            raise EmulatorError(f'virtual servo IDs {ids} must be unique and in 0..{MAX_ID}')
        if not 0.0 <= poll <= 1.0:
            raise EmulatorError(f'virtual bus poll {poll} s is outside 0..1 s')
        self.echo = echo
        self.wire_timing = wire_timing
        self.faults = faults or Faults()
        self.reply_latency = reply_latency
        self.byte_time = 10.0 / baud
        #: Seconds to keep polling for the next request after each reply (0: sleep in select).
        self.poll = poll
        self._poll_until = 0.0
        self.clock = clock
        homes, now = _home_positions(), clock()
        self.servos = [VirtualServo.create(i, homes.get(i, 500), now) for i in ids]
        self.lock = threading.RLock()
        self.requests = 0
        self.replugs = 0
        self.plugged = threading.Event()
        self._twins: dict[int, VirtualServo] = {}
        self._master: int | None = None
        self._slave: int | None = None
        self._reader = FrameReader(FrameKind.REQUEST)
        self._pending: list[tuple[float, int, bytes]] = []
        self._seq = 0
        self._wire_free = 0.0
        self._control: list[str] = []
        self._wake_r, self._wake_w = os.pipe()
        os.set_blocking(self._wake_w, False)
        self._stopping = False
        self._thread: threading.Thread | None = None
        #: Set to a list to log ('seen', wake-up, wire start) per chunk received and ('sent', due,
        #: write call) per reply, in clock seconds (bench/bus_rate.py --breakdown).
        self.timing: list[tuple[str, float, float]] | None = None

    def __enter__(self) -> VirtualBus:
        self.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()

    def servo(self, servo_id: int) -> VirtualServo:
        """The (first) virtual servo that has ID ``servo_id``."""
        for s in self.servos:
            if s.id == servo_id:
                return s
        raise EmulatorError(f'no virtual servo has ID {servo_id}')

    def start(self) -> None:
        """Open the pty, link it and start serving."""
        if self._thread is not None:
            raise EmulatorError('virtual bus already started')
        self._open_pty()
        self._thread = threading.Thread(target=self._serve, name='virtual-lx16a', daemon=True)
        self._thread.start()

    def stop(self) -> None:
        """Stop serving, close the pty, remove the link; idempotent."""
        self._stopping = True
        self._wake()
        if self._thread is not None:
            self._thread.join(timeout=5.0)
            self._thread = None
        self._close_pty()
        for fd in (self._wake_r, self._wake_w):
            try:
                os.close(fd)
            except OSError:
                pass
        self._wake_r = self._wake_w = -1

    def request_unplug(self) -> None:
        """Ask the server to hang up (safe from a signal handler)."""
        self._control.append('unplug')
        self._wake()

    def request_replug(self) -> None:
        """Ask the server to bring the port back (safe from a signal handler)."""
        self._control.append('replug')
        self._wake()

    def unplug(self, timeout: float = 2.0) -> None:
        """Hang up: close the pty and remove the link, as an unplugged adapter does."""
        self.request_unplug()
        self._wait(lambda: not self.plugged.is_set(), timeout, 'unplug')

    def replug(self, timeout: float = 2.0) -> None:
        """A new pty at the same link, as a replugged adapter does."""
        self.request_replug()
        self._wait(self.plugged.is_set, timeout, 'replug')

    def _wait(self, done: Callable[[], bool], timeout: float, what: str) -> None:
        deadline = time.monotonic() + timeout
        while not done():
            if time.monotonic() > deadline:
                raise EmulatorError(f'virtual bus did not {what} within {timeout} s')
            time.sleep(0.001)

    def _wake(self) -> None:
        try:
            os.write(self._wake_w, b'x')
        except OSError:
            pass

    def _open_pty(self) -> None:
        self._master, self._slave = open_linked_pty(self.link)
        self._reader.reset()
        self.plugged.set()

    def _close_pty(self) -> None:
        self.plugged.clear()
        if self._master is not None and self._slave is not None:
            close_linked_pty(self.link, self._master, self._slave)
        self._master = self._slave = None
        self._pending.clear()

    def _serve(self) -> None:
        while not self._stopping:
            while self._control:
                cmd = self._control.pop(0)
                if cmd == 'unplug' and self._master is not None:
                    self._close_pty()
                elif cmd == 'replug' and self._master is None:
                    self._open_pty()
                    self.replugs += 1
            fds = [self._wake_r] + ([self._master] if self._master is not None else [])
            timeout = self._select_timeout()
            if not timeout:
                os.sched_yield()  # polling: let the other threads and processes run
            ready, _, _ = select.select(fds, [], [], timeout)
            now = self.clock()
            if self._wake_r in ready:
                os.read(self._wake_r, 512)
            if self._master is not None and self._master in ready:
                self._receive(now)
            self._write_due()

    def _select_timeout(self) -> float:
        """Sleep until the next write is due; with ``poll``, until shortly before, then poll."""
        now = self.clock()
        spin = _SPIN if self.poll > 0 else 0.0
        due = self._pending[0][0] - now if self._pending else 0.1 + spin
        if due <= spin or now < self._poll_until:
            return 0.0
        return min(due - spin, 0.1)

    def _receive(self, now: float) -> None:
        """Take the bytes the host wrote, seen at ``now``; schedule the replies."""
        assert self._master is not None
        try:
            data = os.read(self._master, 4096)
        except OSError:  # BlockingIOError, InterruptedError, or the pty went away
            return
        start = max(now, self._wire_free) if self.wire_timing else now
        if self.timing is not None:
            self.timing.append(('seen', now, start))
        bt = self.byte_time if self.wire_timing else 0.0
        self._wire_free = start + len(data) * bt
        if self.echo:
            self._schedule(self._wire_free, data)
        held = self._reader.buffered
        self._reader.feed(data)
        frames, _ = self._reader.drain(final=True)  # the host writes whole frames
        consumed = 0
        for frame in frames:
            consumed += len(frame.params) + 6
            end = start + max(0, consumed - held) * bt
            self._answer(frame, end)

    def _answer(self, frame: Frame, end: float) -> None:
        self.requests += 1
        reply = self._dispatch(frame, self.clock())
        if reply is None:
            return
        reply = self.faults.mangle(reply)
        if reply is None:
            return
        at = end + self.faults.delay + (self.reply_latency if self.wire_timing else 0.0)
        if self.wire_timing:
            at = max(at, self._wire_free) + len(reply) * self.byte_time
            self._wire_free = at
        self._schedule(at, reply)

    def _dispatch(self, frame: Frame, now: float) -> bytes | None:
        broadcast = frame.servo_id == BROADCAST_ID
        replies: list[bytes] = []
        with self.lock:
            faults = self.faults
            for servo in self.servos:
                if servo.id in faults.missing or not (broadcast or servo.id == frame.servo_id):
                    continue
                targets = [servo]
                if servo.id in faults.duplicate:
                    targets.append(self._twin(servo))
                for target in targets:
                    target.stalled = target.id in faults.stall
                    target.limp_rate = faults.limp
                    reply = target.handle(frame, now)
                    if reply is not None and (not broadcast or frame.command is Command.ID_READ):
                        replies.append(reply)
        if not replies or frame.command in faults.silent:
            return None
        out = replies[0]
        for other in replies[1:]:
            out = collide(out, other)
        return out

    def _twin(self, servo: VirtualServo) -> VirtualServo:
        twin = self._twins.get(servo.id)
        if twin is None or twin.id != servo.id:
            twin = VirtualServo.create(servo.id, servo.position + 7, servo.now)
            twin.temperature = servo.temperature + 3
            self._twins[servo.id] = twin
        return twin

    def _schedule(self, at: float, data: bytes) -> None:
        self._seq += 1
        heapq.heappush(self._pending, (at, self._seq, data))
        if at <= self.clock():
            self._write_due()

    def _write_due(self) -> None:
        now = self.clock()
        while self._pending and self._pending[0][0] <= now:
            due, _, data = heapq.heappop(self._pending)
            if self._master is None:
                continue
            if self.timing is not None:
                self.timing.append(('sent', due, self.clock()))
            try:
                os.write(self._master, data)
            except OSError:
                pass
            self._poll_until = self.clock() + self.poll


def install_signal_handlers(vbus: VirtualBus) -> None:
    """SIGUSR1 unplugs, SIGUSR2 replugs ``vbus`` (call from the main thread)."""
    signal.signal(signal.SIGUSR1, lambda *_: vbus.request_unplug())
    signal.signal(signal.SIGUSR2, lambda *_: vbus.request_replug())
