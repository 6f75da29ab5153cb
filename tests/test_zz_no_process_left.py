"""
The suite cleans up after itself: no process it started is still running at its end.

Every process a system test starts carries ``WORM_TEST_TMP`` (tests/support.py) under this
run's base temporary directory, and so do their children (a ``ros2`` daemon included). This
test runs last (tests/conftest.py orders it so) and looks for any such process in /proc, with
the lookup of src/worm_cli/test/test_zz_no_process_left.py (colcon test runs that one alone).
Executables are found as ``ros2 run`` finds them (tests/support.executable).
"""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.support import executable, left_running


def test_executables_are_found_in_a_colcon_install_as_ros2_run_finds_them(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    script = tmp_path / 'install' / 'worm_fake' / 'lib' / 'worm_fake' / 'fake_exe_for_lookup'
    script.parent.mkdir(parents=True)
    script.write_text('#!/bin/sh\n')
    script.chmod(0o755)
    monkeypatch.setenv('AMENT_PREFIX_PATH', str(tmp_path / 'install' / 'worm_fake'))
    assert executable('fake_exe_for_lookup') == str(script)
    assert executable('fake_exe_for_lookup', 'worm_fake') == str(script)


@pytest.mark.system     # the check closes each pass of the system tests (./dev test)
def test_no_process_of_the_suite_is_left_running(tmp_path_factory: pytest.TempPathFactory
                                                 ) -> None:
    left = left_running(str(tmp_path_factory.getbasetemp()))
    assert not left, 'left running:\n' + '\n'.join(f'{pid}: {cmd}' for pid, cmd in left)
