"""
Under colcon test too: no process these tests started is left running at their end.

``processes_marked`` and ``left_running`` serve the system tests as well (tests/support.py loads
this file by path): this test tree stands alone, so the one copy lives here.
"""

from __future__ import annotations

import os
from pathlib import Path
import select
import time

import pytest


def processes_marked(base: str) -> list[tuple[int, str]]:
    """(pid, command line) of live processes whose ``WORM_TEST_TMP`` is under ``base``."""
    found = []
    for entry in Path('/proc').iterdir():
        if not entry.name.isdigit() or int(entry.name) == os.getpid():
            continue
        try:
            environ = (entry / 'environ').read_bytes().split(b'\0')
            state = (entry / 'stat').read_text().rsplit(')', 1)[1].split()[0]
            cmdline = (entry / 'cmdline').read_bytes().replace(b'\0', b' ')
        except OSError:  # gone meanwhile, or not ours to read
            continue
        if state != 'Z' and any(v.startswith(b'WORM_TEST_TMP=' + base.encode())
                                for v in environ):
            found.append((int(entry.name), cmdline.decode('utf-8', 'replace').strip()))
    return found


def _wait_exit(pid: int, timeout: float) -> None:
    """Return when process ``pid`` has exited, or after ``timeout`` [s]."""
    try:
        fd = os.pidfd_open(pid)
    except ProcessLookupError:
        return
    except OSError:             # no pidfd here (kernel < 5.3, a seccomp filter): poll, bounded
        time.sleep(min(timeout, 0.2))
        return
    try:
        select.select([fd], [], [], timeout)    # a pidfd turns readable when its process exits
    finally:
        os.close(fd)


def left_running(base: str, timeout: float = 10.0) -> list[tuple[int, str]]:
    """``processes_marked(base)`` once each has exited or ``timeout`` [s] has passed."""
    deadline = time.monotonic() + timeout
    while (left := processes_marked(base)) and (rest := deadline - time.monotonic()) > 0:
        _wait_exit(left[0][0], rest)   # stopped by the last teardown, it may still be exiting
    return left


def test_zz_no_process_of_these_tests_is_left_running(
        tmp_path_factory: pytest.TempPathFactory) -> None:
    left = left_running(str(tmp_path_factory.getbasetemp()))
    assert not left, 'left running:\n' + '\n'.join(f'{pid}: {cmd}' for pid, cmd in left)
