"""In-process runtime tests share one DDS participant: keep it on loopback, in its own domain."""

from __future__ import annotations

import os

import pytest


os.environ.setdefault('ROS_DOMAIN_ID', str(150 + os.getpid() % 50))
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ['CYCLONEDDS_URI'] = (
    '<CycloneDDS><Domain><General><Interfaces><NetworkInterface name="lo"/></Interfaces>'
    f'</General><Discovery><Tag>worm-unit-{os.getpid()}</Tag></Discovery></Domain></CycloneDDS>')


@pytest.fixture(scope='session', autouse=True)
def _mark_child_processes(tmp_path_factory: pytest.TempPathFactory) -> None:
    """Every process these tests start inherits WORM_TEST_TMP (test_zz_no_process_left.py)."""
    os.environ['WORM_TEST_TMP'] = str(tmp_path_factory.getbasetemp() / 'worm_common')
