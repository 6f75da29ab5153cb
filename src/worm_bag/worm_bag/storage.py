"""
Durable rosbag2 storage: rosbags' writers with a ``flush`` that leaves a complete, readable bag.

rosbags' own writers keep everything until ``close``: the sqlite3 writer commits once at the end
and the mcap writer keeps schemas, channels and the open chunk in memory and writes the summary
last. A process that is killed leaves nothing readable. The subclasses here add ``flush()``:

- sqlite3: ``COMMIT``; the rollback journal keeps the database consistent if a kill or a disk
  error happens later (``PRAGMA synchronous`` OFF, or FULL with ``fsync``).
- mcap: close the open chunk, write its message indexes, then an interim summary (schemas,
  channels, chunk indexes, statistics, the rosbag2 metadata record) and the footer. The next
  flush overwrites that summary in place. Between flushes nothing on disk changes, so the file
  is a complete indexed MCAP at every moment except during the flush's own write.

After each flush ``metadata.yaml`` (rosbag2 version 9, ROS 2 Jazzy) is replaced atomically, so
the bag directory can be opened by ``ros2 bag info`` and rosbags at any time.
"""

from __future__ import annotations

from io import BytesIO
import os
from pathlib import Path
import sqlite3
from typing import Any, cast, Final

from rosbags.interfaces import Connection, ConnectionExtRosbag2
from rosbags.rosbag2 import CompressionMode, StoragePlugin, Writer, WriterError
from rosbags.rosbag2.metadata import dump_qos_v9
from rosbags.rosbag2.storage_mcap import (
    Channel,
    McapWriter,
    write_channel,
    write_record,
    write_string,
    write_uint16,
    write_uint32,
    write_uint64,
)
from rosbags.rosbag2.storage_sqlite3 import Sqlite3Writer
import yaml


__all__ = ['METADATA_VERSION', 'DurableWriter', 'StagedFile', 'STORAGES']

#: libyaml's emitter where PyYAML has it: the same YAML, at a fraction of the pure-Python cost
#: (the metadata is written on every flush).
_DUMPER = getattr(yaml, 'CSafeDumper', yaml.SafeDumper)


def _dump(data: dict[str, Any]) -> str:
    return yaml.dump(data, Dumper=_DUMPER, sort_keys=False)

#: rosbag2 metadata version written by ROS 2 Jazzy (rosbag2_storage/bag_metadata.hpp).
METADATA_VERSION: Final = 9
#: Storage identifiers accepted by ``ros2 bag record --storage``.
STORAGES = {'mcap': StoragePlugin.MCAP, 'sqlite3': StoragePlugin.SQLITE3}


class StagedFile:
    """
    A file whose writes are staged in memory and reach the disk only in ``commit``.

    ``rewind(pos)`` discards everything from ``pos`` on (the interim summary); the next commit
    writes the staged bytes at ``pos`` and truncates what follows. Short writes are completed
    or raise OSError, so a full disk is never silent.
    """

    def __init__(self, path: Path, position: int) -> None:
        self.path = path
        self._fd = os.open(path, os.O_WRONLY)
        self._base = position
        self._buf = bytearray()

    def write(self, data: bytes | bytearray | memoryview) -> int:
        """Stage ``data``."""
        self._buf += data
        return len(data)

    def tell(self) -> int:
        """Logical position: committed bytes plus staged ones."""
        return self._base + len(self._buf)

    def staged(self, since: int) -> bytes:
        """Staged bytes from logical position ``since`` on."""
        return bytes(self._buf[since - self._base:])

    def rewind(self, position: int) -> None:
        """Drop staged bytes and make ``position`` the start of the next commit."""
        if position < self._base and self._buf:
            raise ValueError(f'cannot rewind to {position} before staged data at {self._base}')
        self._buf.clear()
        self._base = position

    def commit(self, fsync: bool) -> None:
        """Write the staged bytes at their position, cut the file there, optionally fsync."""
        view = memoryview(bytes(self._buf))  # a copy: the buffer stays resizable on error
        offset = self._base
        while view:
            n = os.pwrite(self._fd, view, offset)
            if n <= 0:
                raise OSError(f'write to {self.path} made no progress')
            view, offset = view[n:], offset + n
        os.ftruncate(self._fd, offset)
        if fsync:
            os.fsync(self._fd)
        self._base, self._buf = offset, bytearray()

    def close(self) -> None:
        """No-op: rosbags' writer calls it at the end of its summary; see ``release``."""

    def release(self) -> None:
        """Close the file descriptor (staged bytes are dropped)."""
        if self._fd >= 0:
            os.close(self._fd)
            self._fd = -1


class DurableMcapWriter(McapWriter):
    """rosbags' MCAP writer that only touches the disk in ``flush`` and ``close``."""

    fsync = False

    def __init__(self, path: Path, compression: Any) -> None:
        super().__init__(path, compression)
        self.bio.flush()
        header_end = self.bio.tell()
        self.bio.close()
        self.bio = cast(Any, StagedFile(self.path, header_end))
        self._tail = header_end
        self._tail_bytes = b''

    def add_connection(self, connection: Connection, offered_qos_profiles: str) -> None:
        """Add the channel with Jazzy's metadata keys (QoS and type hash)."""
        metadata = BytesIO()
        for key, value in (('offered_qos_profiles', offered_qos_profiles),
                           ('topic_type_hash', connection.digest)):
            write_string(metadata, key)
            write_string(metadata, value)
        ext = cast(ConnectionExtRosbag2, connection.ext)
        self.channels.append(Channel(connection.id, connection.msgtype, connection.topic,
                                     ext.serialization_format, metadata.getvalue()))
        self.channel_stats[connection.id] = 0
        write_channel(self.chunk.bio, self.channels[-1], self.schemas)

    def write(self, connection: Connection, timestamp: int, data: bytes | memoryview) -> None:
        """Append a message to the open chunk (in memory; chunks close only in ``flush``)."""
        self.message_start_time = min(timestamp, self.message_start_time)
        self.message_end_time = max(timestamp, self.message_end_time)
        self.channel_stats[connection.id] += 1
        chunk = self.chunk
        chunk.message_start_time = min(timestamp, chunk.message_start_time)
        chunk.message_end_time = max(timestamp, chunk.message_end_time)
        chunk.msgs[connection.id].append((timestamp, chunk.bio.tell()))
        rec = BytesIO()
        write_uint16(rec, connection.id)
        write_uint32(rec, 0)
        write_uint64(rec, timestamp)
        write_uint64(rec, timestamp)
        rec.write(data)
        write_record(chunk.bio, 0x05, rec)

    def pending_bytes(self) -> int:
        """Bytes held in memory that the next flush writes."""
        return self.chunk.bio.tell()

    def flush(self, version: int, metadata: str) -> None:
        """Write the open chunk, an interim summary and the footer; keep the file open."""
        staged = cast(StagedFile, self.bio)
        staged.rewind(self._tail)
        if self.chunk.bio.tell():
            self.close_chunk()
        tail = staged.tell()
        McapWriter.close(self, version, metadata)
        tail_bytes = staged.staged(tail)
        try:
            staged.commit(self.fsync)
        except OSError:
            self.restore()
            raise
        self._tail, self._tail_bytes = tail, tail_bytes

    def restore(self) -> None:
        """After a failed write, put back the summary of the last good flush."""
        staged = cast(StagedFile, self.bio)
        staged.rewind(self._tail)
        staged.write(self._tail_bytes)
        staged.commit(self.fsync)

    def close(self, version: int, metadata: str) -> None:
        """Final flush and close."""
        self.flush(version, metadata)
        cast(StagedFile, self.bio).release()

    def abort(self) -> None:
        """Close without writing: the file keeps the last flush's complete state."""
        cast(StagedFile, self.bio).release()


class DurableSqlite3Writer(Sqlite3Writer):
    """rosbags' sqlite3 writer that commits in ``flush``."""

    fsync = False

    def __init__(self, path: Path, compression: Any) -> None:
        # rosbags' constructor, with the connection usable from every thread: the recorder
        # serialises all calls with its lock.
        if compression == CompressionMode.STORAGE:
            raise WriterError('SQLITE3 writer does not support storage-side compression.')
        self.path = path / f'{path.name}.db3'
        self.conn = sqlite3.connect(f'file:{self.path}', uri=True, check_same_thread=False)
        self.conn.executescript(self.SQLITE_SCHEMA)
        self.cursor = self.conn.cursor()

    def pending_bytes(self) -> int:
        """Unknown for sqlite3 (the database buffers); 0."""
        return 0

    def set_fsync(self, fsync: bool) -> None:
        """FULL synchronous commits with ``fsync``, else OFF (safe against process kills)."""
        self.fsync = fsync
        self.conn.execute(f'PRAGMA synchronous={"FULL" if fsync else "OFF"}')

    def flush(self, version: int, metadata: str) -> None:
        """Commit every message written so far."""
        _ = (version, metadata)
        self.conn.commit()


class DurableWriter(Writer):
    """rosbags Writer (rosbag2 version 9) with ``flush`` and Jazzy metadata."""

    STORAGE_PLUGINS = {StoragePlugin.SQLITE3: DurableSqlite3Writer,
                       StoragePlugin.MCAP: DurableMcapWriter}

    def __init__(self, path: Path, storage: str, *, fsync: bool = False) -> None:
        super().__init__(path, version=METADATA_VERSION, storage_plugin=STORAGES[storage])
        self.fsync = fsync
        self.custom_data = {'recorder': 'worm_bag'}

    def open(self) -> None:
        """Create the bag directory and storage file and write an empty metadata.yaml."""
        super().open()
        storage = cast(Any, self.storage)
        if isinstance(storage, DurableSqlite3Writer):
            storage.set_fsync(self.fsync)
        storage.fsync = self.fsync
        self.flush()

    def pending_bytes(self) -> int:
        """Bytes in memory not yet in the file (mcap's open chunk)."""
        return int(cast(Any, self.storage).pending_bytes()) if self.storage else 0

    def info(self) -> dict[str, Any]:
        """The ``rosbag2_bagfile_information`` mapping for the messages written so far."""
        count = sum(self.counts.values())
        start = self.min_timestamp if count else 0
        duration = max(0, self.max_timestamp - self.min_timestamp) if count else 0
        name = cast(Any, self.storage).path.name
        return {
            'version': self.version,
            'storage_identifier': self.storage_plugin.name.lower(),
            'duration': {'nanoseconds': duration},
            'starting_time': {'nanoseconds_since_epoch': start},
            'message_count': count,
            'topics_with_message_count': [
                {'topic_metadata': {
                    'name': c.topic, 'type': c.msgtype,
                    'serialization_format': cast(ConnectionExtRosbag2, c.ext).serialization_format,
                    'offered_qos_profiles': dump_qos_v9(
                        cast(ConnectionExtRosbag2, c.ext).offered_qos_profiles),
                    'type_description_hash': c.digest},
                 'message_count': self.counts[c.id]}
                for c in self.connections],
            'compression_format': '',
            'compression_mode': '',
            'relative_file_paths': [name],
            'files': [{'path': name, 'starting_time': {'nanoseconds_since_epoch': start},
                       'duration': {'nanoseconds': duration}, 'message_count': count}],
            'custom_data': dict(self.custom_data),
            'ros_distro': 'jazzy',
        }

    def flush(self) -> None:
        """Make every message written so far durable and readable; then metadata.yaml."""
        storage = cast(Any, self.storage)
        info = self.info()
        storage.flush(self.version, _dump(info).strip())
        self._write_metadata(info)

    def restore(self) -> None:
        """After a failed flush, leave the last good state on disk (mcap only needs it)."""
        storage = self.storage
        if isinstance(storage, DurableMcapWriter):
            storage.restore()

    def close(self) -> None:
        """Flush, close the storage and write the final metadata.yaml."""
        storage = cast(Any, self.storage)
        info = self.info()
        storage.close(self.version, _dump(info).strip())
        self.storage = None
        self._write_metadata(info)

    def _write_metadata(self, info: dict[str, Any]) -> None:
        tmp = self.metapath.with_suffix('.yaml.tmp')
        with tmp.open('w', encoding='utf-8') as out:
            out.write(_dump({'rosbag2_bagfile_information': info}))
            if self.fsync:
                out.flush()
                os.fsync(out.fileno())
        tmp.replace(self.metapath)
