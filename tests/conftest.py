"""
System-test fixtures: processes started with their own ROS domain and loopback-only DDS.

``ros_env`` gives each test a fresh ``ROS_DOMAIN_ID`` and a Cyclone DDS discovery tag, limited to
the loopback interface; ``procs`` starts processes in that environment, reads their output in the
background, lets a test wait for a line with a timeout, stops them at the end and prints each
process's output when the test fails.
"""

from __future__ import annotations

import itertools
import os
from pathlib import Path
import sys

import pytest

from tests.support import ProcessGroup, ros_environment


ROOT = Path(__file__).resolve().parent.parent
_domains = itertools.count(int(os.environ.get('WORM_TEST_DOMAIN_BASE', '20')) + os.getpid() % 40)


@pytest.fixture
def ros_env(tmp_path: Path) -> dict[str, str]:
    """Environment for one test: unique domain, loopback only, its own discovery tag."""
    return ros_environment(next(_domains) % 100 + 1, tmp_path)


@pytest.fixture
def procs(request: pytest.FixtureRequest, ros_env: dict[str, str]):
    """Start processes in ``ros_env``; they are stopped (and their output shown) afterwards."""
    group = ProcessGroup(ros_env)
    yield group
    failed = getattr(request.node, 'rep_call', None)
    group.stop_all()
    if failed is not None and failed.failed:
        sys.stderr.write(group.report())


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """
    A test with ROS processes (it uses ``ros_env``) is a system test; the leftover check last.

    ``./dev test`` runs the system tests a second time on the built-in runtime (``-m system``,
    ``WORM_RUNTIME=dds``) where the first pass ran them on rclpy; the interop tests pick each
    side's runtime themselves and run once.
    """
    for item in items:
        if 'ros_env' in getattr(item, 'fixturenames', ()):
            item.add_marker(pytest.mark.system)
    last = [i for i in items if i.name == 'test_no_process_of_the_suite_is_left_running']
    items[:] = [i for i in items if i not in last] + last


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item: pytest.Item, call: pytest.CallInfo):  # type: ignore[type-arg]
    outcome = yield
    report = outcome.get_result()
    if report.when == 'call':
        item.rep_call = report  # type: ignore[attr-defined]


@pytest.fixture
def probe_factory(procs: ProcessGroup, tmp_path: Path):
    """Start system probes (tests/nodes/system_probe.py) that are closed after the test."""
    from tests.system_support import Probe
    made: list[Probe] = []

    def make(*topics: str) -> Probe:
        made.append(Probe(procs, tmp_path, *topics))
        return made[-1]
    yield make
    for p in made:
        p.close()
