"""
A streaming LX-16A frame reader that resyncs on ``55 55``.

Bytes go in with :meth:`FrameReader.feed`; :meth:`FrameReader.next_frame` returns the next valid
frame, ``None`` when it needs more bytes, or raises a typed :class:`ProtocolError` for a rejected
candidate after stepping past it, so the caller may simply call again. Rules:

- a candidate starts at ``55 55``; bytes before it are garbage and skipped;
- its ID, Length and command are checked as soon as they arrive (Length must be the one the
  command has in the accepted direction: request, reply or both); a bad one drops one byte;
- a complete candidate with a bad checksum drops one byte (resync on the next ``55 55``);
- a candidate is rejected if a complete valid frame starts inside it (a truncated frame followed
  by a good one, or garbage that happens to check out): no LX-16A frame contains another one, so
  a valid frame that follows garbage or a truncated frame is never lost;
- a complete valid candidate inside which another candidate starts that is not decided yet (its
  bytes have not all arrived: ``55 55 1a`` in ``55 55 1a 05 1c 55 55 1a``) is held until that
  one is decided, so the output is the same for every chunking of the same bytes. When no more
  bytes will come (a reply deadline passed), ``next_frame(final=True)`` or ``drain(final=True)``
  accept a held candidate: an inner candidate cut off by the end of the stream is no frame.
"""

from __future__ import annotations

from enum import Flag

from worm_driver.errors import ChecksumError, FrameError, ProtocolError, TruncatedFrameError
from worm_driver.protocol import (
    BROADCAST_ID,
    checksum,
    Command,
    Frame,
    frame_length,
    HEADER,
    is_read,
    MAX_ID,
    reply_length,
    request_length,
)


__all__ = ['FrameKind', 'FrameReader']

_MAX_FRAME = 10


class FrameKind(Flag):
    """Which direction's frames a reader accepts."""

    REQUEST = 1
    REPLY = 2
    ANY = 3


def _lengths(kind: FrameKind) -> dict[int, frozenset[int]]:
    table: dict[int, set[int]] = {}
    for command in Command:
        allowed = table.setdefault(int(command), set())
        if FrameKind.REQUEST in kind:
            allowed.add(request_length(command))
        if FrameKind.REPLY in kind and is_read(command):
            allowed.add(reply_length(command))
    return {k: frozenset(v) for k, v in table.items() if v}


class FrameReader:
    """Incremental frame decoder; keeps counters of what it rejected."""

    def __init__(self, kind: FrameKind = FrameKind.REPLY) -> None:
        self.kind = kind
        self._lengths = _lengths(kind)
        self._max_id = BROADCAST_ID if FrameKind.REQUEST in kind else MAX_ID
        self._buf = bytearray()
        self._held = False
        self.frames = 0
        self.rejected = 0
        self.skipped_bytes = 0

    @property
    def buffered(self) -> int:
        """Bytes held, waiting for the rest of a frame."""
        return len(self._buf)

    def feed(self, data: bytes) -> None:
        """Append received bytes."""
        self._buf += data

    def reset(self) -> None:
        """Forget every buffered byte (after flushing the port's input)."""
        self.skipped_bytes += len(self._buf)
        self._buf.clear()
        self._held = False

    @property
    def holding(self) -> bool:
        """True if a complete valid frame waits for the bytes that decide a frame inside it."""
        return self._held

    def drain(self, final: bool = False) -> tuple[list[Frame], list[ProtocolError]]:
        """Every frame decodable now, and the errors raised on the way (``final``: see above)."""
        frames: list[Frame] = []
        errors: list[ProtocolError] = []
        while True:
            try:
                frame = self.next_frame(final)
            except ProtocolError as err:
                errors.append(err)
                continue
            if frame is None:
                return frames, errors
            frames.append(frame)

    def next_frame(self, final: bool = False) -> Frame | None:
        """
        The next valid frame, or None if more bytes are needed; raises on a rejected one.

        ``final``: no more bytes are coming, so a held frame (see :attr:`holding`) is accepted.
        """
        self._held = False
        self._skip_to_header()
        if len(self._buf) < 3:
            return None
        status = self._check(0)
        if isinstance(status, ProtocolError):
            self._drop(1)
            raise status
        if status is None:
            inner, _ = self._inner_frame(len(self._buf))
            if inner:
                self._drop(inner)
                raise TruncatedFrameError(f'frame cut short after {inner} bytes')
            return None
        size = frame_length(self._buf[3])
        inner, undecided = self._inner_frame(size)
        if inner:
            self._drop(inner)
            raise TruncatedFrameError(f'frame overlaps a valid frame {inner} bytes in')
        if undecided and not final:
            self._held = True
            return None
        frame = Frame(self._buf[2], Command(self._buf[4]), bytes(self._buf[5:size - 1]))
        del self._buf[:size]
        self.frames += 1
        return frame

    def _skip_to_header(self) -> None:
        start = self._buf.find(HEADER)
        if start < 0:
            start = len(self._buf) - 1 if self._buf.endswith(HEADER[:1]) else len(self._buf)
        if start > 0:
            self.skipped_bytes += start
            del self._buf[:start]

    def _drop(self, n: int) -> None:
        self.rejected += 1
        self.skipped_bytes += n
        del self._buf[:n]

    def _check(self, at: int) -> ProtocolError | bool | None:
        """Candidate at ``at``: an error if bad, None if incomplete, True if valid and complete."""
        buf = self._buf
        have = len(buf) - at
        if have >= 3 and buf[at + 2] > self._max_id:
            return FrameError(f'servo ID {buf[at + 2]} out of range')
        if have >= 5:
            allowed = self._lengths.get(buf[at + 4])
            if allowed is None:
                return FrameError(f'command {buf[at + 4]} unknown or not accepted here')
            if buf[at + 3] not in allowed:
                return FrameError(
                    f'Length {buf[at + 3]} is wrong for {Command(buf[at + 4]).name}')
        elif have >= 4 and not 3 <= buf[at + 3] <= 7:
            return FrameError(f'Length {buf[at + 3]} is outside 3..7')
        if have < 5:
            return None
        size = frame_length(buf[at + 3])
        if have < size:
            return None
        body = bytes(buf[at + 2:at + size - 1])
        if checksum(body) != buf[at + size - 1]:
            return ChecksumError(
                f'checksum {buf[at + size - 1]:#04x} should be {checksum(body):#04x} in '
                f'{bytes(buf[at:at + size]).hex(" ")}')
        return True

    def _inner_frame(self, span: int) -> tuple[int, bool]:
        """
        The first complete valid frame starting within ``1..span-1``, and any undecided one.

        Returns its offset (0 if none) and whether a candidate starting there is still
        undecided (its bytes are not all here yet).
        """
        buf = self._buf
        end = min(span, len(buf), _MAX_FRAME)
        undecided = False
        for at in range(1, end):
            if buf[at] != HEADER[0]:
                continue
            if at + 1 == len(buf):  # a lone 0x55 at the end may start a header
                return 0, True
            if buf[at + 1] != HEADER[1]:
                continue
            status = self._check(at)
            if status is True:
                return at, False
            undecided = undecided or status is None
        return 0, undecided
