"""A raw-mode pseudo-terminal whose slave is symlinked at a path (the virtual bus's port)."""

from __future__ import annotations

import os
from pathlib import Path
import tty

from worm_driver.errors import EmulatorError


__all__ = ['check_link', 'close_linked_pty', 'open_linked_pty']


def check_link(link: Path) -> None:
    """EmulatorError naming the problem if a link cannot be made at ``link``."""
    folder = link.parent
    if not folder.is_dir():
        what = 'is not a folder' if folder.exists() else 'does not exist'
        raise EmulatorError(f'cannot link the virtual bus at {link}: folder {folder} {what}')
    if not os.access(folder, os.W_OK | os.X_OK):
        raise EmulatorError(f'cannot link the virtual bus at {link}: folder {folder} is not '
                            'writable')
    if link.exists() and not link.is_symlink():
        raise EmulatorError(f'{link} exists and is not a symlink; refusing to replace it')


def open_linked_pty(link: Path) -> tuple[int, int]:
    """A new pty (master non-blocking, slave raw) with ``link`` pointing at its slave."""
    check_link(link)
    master, slave = os.openpty()
    try:
        tty.setraw(slave)
        os.set_blocking(master, False)
        tmp = link.with_name(f'.{link.name}.{os.getpid()}.tmp')
        tmp.unlink(missing_ok=True)
        os.symlink(os.ttyname(slave), tmp)
        os.replace(tmp, link)  # atomic: a client never sees the link missing or half made
    except OSError as err:
        os.close(master)
        os.close(slave)
        raise EmulatorError(f'cannot link the virtual bus at {link}: {err}') from err
    return master, slave


def close_linked_pty(link: Path, master: int, slave: int) -> None:
    """Close the pty (clients' next I/O fails) and remove ``link`` if it still points at it."""
    name = os.ttyname(slave)
    if link.is_symlink() and os.readlink(link) == name:
        link.unlink()
    os.close(master)
    os.close(slave)
