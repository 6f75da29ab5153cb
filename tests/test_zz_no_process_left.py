"""
The suite cleans up after itself: no process it started is still running at its end.

Every process a system test starts carries ``WORM_TEST_TMP`` (tests/support.py) under this
run's base temporary directory, and so do their children (a ``ros2`` daemon included). This
test runs last (tests/conftest.py orders it so) and looks for any such process in /proc.
Executables are found as ``ros2 run`` finds them (tests/support.executable).
"""

from __future__ import annotations

from pathlib import Path
import time

import pytest

from tests.support import executable, processes_marked


def test_executables_are_found_in_a_colcon_install_as_ros2_run_finds_them(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    script = tmp_path / 'install' / 'worm_fake' / 'lib' / 'worm_fake' / 'fake_exe_for_lookup'
    script.parent.mkdir(parents=True)
    script.write_text('#!/bin/sh\n')
    script.chmod(0o755)
    monkeypatch.setenv('AMENT_PREFIX_PATH', str(tmp_path / 'install' / 'worm_fake'))
    assert executable('fake_exe_for_lookup') == str(script)
    assert executable('fake_exe_for_lookup', 'worm_fake') == str(script)


def test_no_process_of_the_suite_is_left_running(tmp_path_factory: pytest.TempPathFactory
                                                 ) -> None:
    base = str(tmp_path_factory.getbasetemp())
    deadline = time.monotonic() + 10.0
    while (left := processes_marked(base)) and time.monotonic() < deadline:
        time.sleep(0.2)  # a poll, bounded: processes stopped by the last teardown may be exiting
    assert not left, 'left running:\n' + '\n'.join(f'{pid}: {cmd}' for pid, cmd in left)
