"""
The recorder core: serialized messages in, a rosbag2 bag (Jazzy format) out.

No ROS here: a subscription source (``worm_bag.source``) feeds ``write`` from any thread. What
is guaranteed (see docs/bags.md):

- ``close()`` (the CLI calls it on SIGINT and SIGTERM): every message passed to ``write`` is in
  the bag, with final metadata.
- SIGKILL or a crash: every message written before the last completed flush is in the bag and
  the bag opens as it is (rosbags, ``ros2 bag info``). A message is flushed before it has been
  pending ``flush_period`` seconds of the injected clock (the flush is due ``FLUSH_MARGIN`` of
  the period early, checked on each write and by ``flush_if_due``, which the record loop calls
  at ``flush_due_in()``), and whenever ``chunk_bytes`` are pending: a SIGKILL loses less than
  ``flush_period`` seconds.
- A disk error: ``write`` or ``flush`` raises BagWriteError naming the path; the bag keeps the
  state of the last good flush and the recorder refuses further writes.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
import sqlite3
import threading
import time

from rosbags.interfaces import Connection
from rosbags.rosbag2 import WriterError

from worm_bag.errors import BagClosedError, BagTopicError, BagWriteError
from worm_bag.qos import QosProfile
from worm_bag.storage import DurableWriter, STORAGES
from worm_common.errors import InterfaceError
from worm_common.type_names import normalize_type_name
from worm_dds.typestore import typestore


__all__ = ['BagRecorder', 'FLUSH_MARGIN', 'RecorderStats', 'format_progress']

#: What a full disk or a vanished file raises below the recorder.
_IO_ERRORS = (OSError, WriterError, sqlite3.Error)


#: How early, as a share of ``flush_period``, pending messages are flushed: what a flush, and
#: the wake-up that starts it, may take without a SIGKILL losing more than the period.
FLUSH_MARGIN = 0.1


@dataclass(frozen=True)
class RecorderStats:
    """A snapshot for the progress line."""

    path: str
    storage: str
    counts: dict[str, int] = field(default_factory=dict)
    #: Bytes in the storage file plus what is pending in memory.
    size_bytes: int = 0
    #: Messages on disk as of the last flush (what survives a SIGKILL).
    durable_count: int = 0
    duration_s: float = 0.0
    closed: bool = False
    error: str = ''

    @property
    def total(self) -> int:
        """Messages written, all topics."""
        return sum(self.counts.values())


def format_progress(stats: RecorderStats) -> str:
    """One line: total, per-topic counts, size and duration."""
    per_topic = ', '.join(f'{t} {n}' for t, n in sorted(stats.counts.items()))
    return (f'{stats.total} msgs ({per_topic or "no topics yet"}), '
            f'{stats.size_bytes / 1e6:.2f} MB, {stats.duration_s:.1f} s')


class BagRecorder:
    """
    Thread-safe writer of one rosbag2 bag; topics may be added at any time.

    ``clock`` (seconds, monotonic) paces the flushes; inject a fake one in tests.
    """

    def __init__(self, path: str | Path, storage: str = 'mcap', *, flush_period: float = 1.0,
                 chunk_bytes: int = 1 << 20, fsync: bool = False,
                 clock: Callable[[], float] = time.monotonic) -> None:
        if storage not in STORAGES:
            raise ValueError(f'storage {storage!r} is not one of {", ".join(sorted(STORAGES))}')
        if not flush_period > 0:
            raise ValueError(f'flush_period {flush_period} must be > 0 s')
        self.path = Path(path)
        self.storage = storage
        self.flush_period = flush_period
        self.chunk_bytes = chunk_bytes
        self._clock = clock
        self._lock = threading.Lock()
        self._fsync = fsync
        self._writer: DurableWriter | None = None
        self._topics: dict[str, Connection] = {}
        self._state = 'new'
        self._error = ''
        self._durable = 0
        #: Clock at the first write since the last flush; None: nothing pending.
        self._pending_since: float | None = None

    def open(self) -> BagRecorder:
        """Create the bag directory (must not exist) with an empty, readable bag."""
        with self._lock:
            if self._state != 'new':
                raise BagClosedError(f'bag {self.path} was already opened')
            try:
                self._writer = DurableWriter(self.path, self.storage, fsync=self._fsync)
                self._writer.open()
            except _IO_ERRORS as err:
                raise BagWriteError(f'cannot create bag {self.path}: {err}', str(self.path)) \
                    from err
            self._state = 'open'
        return self

    def add_topic(self, name: str, type_name: str,
                  offered_qos: Sequence[QosProfile] = (), *,
                  msgdef: str | None = None, type_hash: str | None = None) -> None:
        """
        Register ``name`` with its type; again with the same type is a no-op.

        ``type_name`` may be ``pkg/msg/Name``, ``pkg/Name`` or the DDS name. Types outside the
        Jazzy + worm_msgs type store need ``msgdef`` (ros2msg text) and ``type_hash`` (RIHS01).
        """
        try:
            msgtype = normalize_type_name(type_name)
        except InterfaceError as err:
            raise BagTopicError(f'topic {name}: {err}') from err
        with self._lock:
            self._check_open()
            known = self._topics.get(name)
            if known is not None:
                if known.msgtype != msgtype:
                    raise BagTopicError(
                        f'topic {name} is recorded as {known.msgtype}, not {msgtype}')
                return
            store = typestore()
            if '/msg/' not in msgtype:   # an action's feedback, a service's request...
                raise BagTopicError(f'topic {name}: {msgtype} is part of an action or service; '
                                    'the bag records message types (pkg/msg/Name) only')
            if msgdef is None and msgtype not in store.fielddefs:
                raise BagTopicError(f'topic {name}: type {msgtype} is not in the type store '
                                    '(Jazzy + worm_msgs) and no definition was given')
            try:
                conn = self._w.add_connection(
                    name, msgtype, typestore=store, msgdef=msgdef, rihs01=type_hash,
                    offered_qos_profiles=[q.to_rosbags() for q in offered_qos])
            except (WriterError, KeyError, AssertionError) as err:  # rosbags' refusals
                raise BagTopicError(f'topic {name}: {err or type(err).__name__}') from err
            self._topics[name] = conn

    def write(self, topic: str, data: bytes | memoryview, receive_time_ns: int) -> None:
        """Append one CDR-serialized message; flushes when a period or chunk is due."""
        with self._lock:
            self._check_open()
            conn = self._topics.get(topic)
            if conn is None:
                raise BagTopicError(f'topic {topic} was not added; known: '
                                    f'{", ".join(sorted(self._topics)) or "none"}')
            try:
                self._w.write(conn, int(receive_time_ns), data)
            except _IO_ERRORS as err:
                self._fail_locked(err)
                raise BagWriteError(self._error, str(self.path)) from err
            if self._pending_since is None:
                self._pending_since = self._clock()
            if self._due_in_locked() <= 0 or self._w.pending_bytes() >= self.chunk_bytes:
                self._flush_locked()

    def flush(self) -> None:
        """Make everything written so far durable (survives SIGKILL) and readable."""
        with self._lock:
            self._check_open()
            self._flush_locked()

    def flush_if_due(self) -> None:
        """Flush if pending messages are due (see the module docstring); for a timer."""
        with self._lock:
            if self._state == 'open' and self._due_in_locked() <= 0:
                self._flush_locked()

    def flush_due_in(self) -> float:
        """Seconds until the pending messages are due for a flush (inf: none pending)."""
        with self._lock:
            return self._due_in_locked() if self._state == 'open' else float('inf')

    def _due_in_locked(self) -> float:
        if self._pending_since is None:
            return float('inf')
        early = self.flush_period * (1.0 - FLUSH_MARGIN)
        return self._pending_since + early - self._clock()

    def stats(self) -> RecorderStats:
        """Counts per topic, size and duration so far."""
        with self._lock:
            w = self._writer
            if w is None:
                return RecorderStats(str(self.path), self.storage, closed=self._state == 'closed')
            counts = {c.topic: w.counts.get(c.id, 0) for c in self._topics.values()}
            total = sum(counts.values())
            span = (w.max_timestamp - w.min_timestamp) / 1e9 if total else 0.0
            return RecorderStats(str(self.path), self.storage, counts,
                                 self._file_size() + w.pending_bytes(), self._durable, span,
                                 self._state == 'closed', self._error)

    def close(self) -> RecorderStats:
        """Write everything and the final metadata; idempotent. Returns the final stats."""
        with self._lock:
            if self._state == 'open':
                try:
                    self._w.close()
                    self._durable = sum(self._w.counts.values())
                except _IO_ERRORS as err:
                    self._fail_locked(err)
                    self._state = 'closed'
                    raise BagWriteError(self._error, str(self.path)) from err
                self._state = 'closed'
            elif self._state == 'failed':
                self._w.abort()
                self._state = 'closed'
            elif self._state == 'new':
                self._state = 'closed'
        return self.stats()

    def __enter__(self) -> BagRecorder:
        return self.open() if self._state == 'new' else self

    def __exit__(self, *exc: object) -> None:
        self.close()

    @property
    def _w(self) -> DurableWriter:
        assert self._writer is not None, 'recorder used before open'
        return self._writer

    def _check_open(self) -> None:
        if self._state == 'failed':
            raise BagWriteError(f'recording to {self.path} stopped after: {self._error}',
                                str(self.path))
        if self._state != 'open':
            raise BagClosedError(f'bag {self.path} is {self._state}, not open')

    def _flush_locked(self) -> None:
        try:
            self._w.flush()
        except _IO_ERRORS as err:
            self._fail_locked(err)
            raise BagWriteError(self._error, str(self.path)) from err
        self._durable = sum(self._w.counts.values())
        self._pending_since = None

    def _fail_locked(self, err: BaseException) -> None:
        self._error = (f'writing bag {self.path} failed: {err}; the bag keeps the '
                       f'{self._durable} messages of the last flush')
        self._state = 'failed'
        try:
            self._w.restore()
        except _IO_ERRORS:
            pass

    def _file_size(self) -> int:
        try:
            return sum(p.stat().st_size for p in self.path.iterdir() if p.is_file())
        except OSError:
            return 0
