"""The launcher's tests start processes, each marked with WORM_TEST_TMP (test_zz_...)."""

from __future__ import annotations

import os

import pytest


@pytest.fixture(scope='session', autouse=True)
def _mark_child_processes(tmp_path_factory: pytest.TempPathFactory) -> None:
    """Every process these tests start inherits WORM_TEST_TMP (test_zz_no_process_left.py)."""
    os.environ['WORM_TEST_TMP'] = str(tmp_path_factory.getbasetemp() / 'worm_cli')
