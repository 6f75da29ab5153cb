"""
The PyBullet client of a world: bound functions, and a connect that keeps stdout clean.

PyBullet's C code prints ``argv[0]=`` on stdout when it connects, which would corrupt the
output of a command such as ``worm sim steps --json``; :func:`connect` sends that line to
/dev/null. :class:`Client` binds each PyBullet function once instead of building a
``functools.partial`` on every call, as BulletClient does (~1 µs, ten calls per twin step).
"""

from __future__ import annotations

from collections.abc import Iterator
import contextlib
import ctypes
import os
import sys
from typing import Any

import pybullet
from pybullet_utils.bullet_client import BulletClient


__all__ = ['Client', 'connect']


class Client(BulletClient):  # type: ignore[misc]
    """A BulletClient that keeps each bound PyBullet function after its first use.

    ``disconnect`` is not kept: BulletClient marks itself disconnected when it is looked up.
    """

    def __getattr__(self, name: str) -> Any:
        attribute = super().__getattr__(name)
        if name != 'disconnect':
            self.__dict__[name] = attribute
        return attribute


@contextlib.contextmanager
def _stdout_to_devnull() -> Iterator[None]:
    """Send what C code writes to file descriptor 1 to /dev/null meanwhile."""
    sys.stdout.flush()
    libc = ctypes.CDLL(None)
    libc.fflush(None)
    saved = os.dup(1)
    try:
        with open(os.devnull, 'wb') as null:
            os.dup2(null.fileno(), 1)
        yield
    finally:
        libc.fflush(None)  # C's buffered stdout goes to /dev/null, not after the restore
        os.dup2(saved, 1)
        os.close(saved)


def connect(gui: bool = False) -> Client:
    """A new physics server, GUI or DIRECT, connected without printing on stdout."""
    with _stdout_to_devnull():
        return Client(pybullet.GUI if gui else pybullet.DIRECT)
