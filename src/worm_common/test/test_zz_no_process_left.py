"""Under colcon test too: no process these tests started is left running at their end."""

from __future__ import annotations

import os
from pathlib import Path
import time

import pytest


def _marked(base: str) -> list[str]:
    """Command lines of live processes whose WORM_TEST_TMP is under ``base``."""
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
            found.append(cmdline.decode('utf-8', 'replace').strip())
    return found


def test_zz_no_process_of_these_tests_is_left_running(
        tmp_path_factory: pytest.TempPathFactory) -> None:
    base = str(tmp_path_factory.getbasetemp())
    deadline = time.monotonic() + 10.0
    while (left := _marked(base)) and time.monotonic() < deadline:
        time.sleep(0.2)  # a bounded poll: processes stopped by the last teardown may be exiting
    assert not left, 'left running:\n' + '\n'.join(left)
