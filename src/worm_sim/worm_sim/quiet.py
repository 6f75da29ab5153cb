"""
What C code prints on the process's file descriptors, filtered for a moment.

PyBullet prints ``pybullet build time: …`` when it is imported and ``argv[0]=`` when it
connects, at C level, past ``sys.stdout``. :func:`filtered` sends a descriptor to a temporary
file for the duration of a ``with`` block, then restores it and writes back every line that is
not dropped, so nothing else printed meanwhile is lost (another thread's output arrives late, not
never). A descriptor is process-wide: one filter at a time (a lock), the window kept to the
import or the connect, and the descriptor restored whatever the block raises.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
import contextlib
import ctypes
import os
import sys
import tempfile
import threading


__all__ = ['BANNER', 'drop_all', 'drop_banner', 'filtered']

#: How PyBullet's import banner starts.
BANNER = b'pybullet build time:'
_lock = threading.RLock()


def drop_banner(line: bytes) -> bool:
    """Whether ``line`` is PyBullet's import banner."""
    return line.startswith(BANNER)


def drop_all(line: bytes) -> bool:
    """Every line: the descriptor's output meanwhile goes nowhere."""
    return True


def _flush_all() -> None:
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(Exception):
            stream.flush()
    with contextlib.suppress(OSError, AttributeError):
        ctypes.CDLL(None).fflush(None)   # C's buffered stdio, before the descriptor moves


def _write_all(fd: int, data: bytes) -> None:
    while data:
        data = data[os.write(fd, data):]


@contextlib.contextmanager
def filtered(fds: tuple[int, ...], drop: Callable[[bytes], bool]) -> Iterator[None]:
    """Hold what is written to ``fds`` meanwhile; after, write back the lines not dropped."""
    with _lock, contextlib.ExitStack() as stack:
        for fd in fds:
            stack.enter_context(_one(fd, drop))
        yield


@contextlib.contextmanager
def _one(fd: int, drop: Callable[[bytes], bool]) -> Iterator[None]:
    try:
        saved = os.dup(fd)
    except OSError:        # the descriptor is closed: nothing to keep clean
        yield
        return
    try:
        with tempfile.TemporaryFile() as held:
            _flush_all()
            os.dup2(held.fileno(), fd)
            try:
                yield
            finally:
                _flush_all()
                os.dup2(saved, fd)
                held.seek(0)
                kept = b''.join(line for line in held.read().splitlines(keepends=True)
                                if not drop(line))
                with contextlib.suppress(OSError):
                    _write_all(fd, kept)
    finally:
        os.close(saved)
