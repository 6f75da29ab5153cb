"""
The signal fuzz in the suite: each executable and waiting verb once, at a seeded moment.

tests/signal_fuzz.py has the rules; bench/signal_soak.py runs any count of trials.
"""

from __future__ import annotations

from pathlib import Path
import re
import signal
import time

import pytest

from tests.signal_fuzz import EXIT_LIMIT, run_trial, schedule, TARGETS, Trial
from tests.support import Proc, ros_environment


SEED = 15
TRIALS = schedule(SEED, per_target=1)


def test_the_fuzz_covers_every_target_and_both_signals() -> None:
    assert {t.target for t in TRIALS} == {
        'bus', 'virtual_bus', 'twin', 'planner', 'controller', 'record', 'topic echo',
        'topic hz', 'param get', 'bag record', 'launch', 'demo'}
    assert len({t.sig for t in TRIALS}) == 2
    assert all(0.0 <= t.delay <= 3.0 for t in TRIALS)


@pytest.mark.parametrize('trial', TRIALS, ids=str)
def test_a_signal_at_any_moment_ends_the_process_cleanly(
        trial: Trial, ros_env: dict[str, str], tmp_path: Path) -> None:
    result = run_trial(trial, int(ros_env['ROS_DOMAIN_ID']), tmp_path)
    assert not result.problems, f'{trial}: {result.problems}\n{result.output[-3000:]}'


def _volley(proc: Proc, limit: float = EXIT_LIMIT) -> int | None:
    """SIGINT every millisecond until ``proc`` exits (or ``limit`` s): its exit code."""
    end = time.monotonic() + limit
    while proc.popen.poll() is None and time.monotonic() < end:
        proc.signal(signal.SIGINT)
        time.sleep(0.001)   # the pace of the volley, not a synchronisation
    return proc.popen.poll()


@pytest.mark.parametrize('target', ['virtual_bus', 'planner'])
def test_a_volley_of_sigint_ends_the_process_cleanly(target: str, ros_env: dict[str, str],
                                                     tmp_path: Path) -> None:
    """
    Ctrl-C in a terminal and the launcher's SIGINT arrive together: each needs a handler.

    Also while the interpreter finalizes: it puts back SIGINT's default action, which killed
    virtual_bus under ros2 launch ('process has died [exit code -2]').
    """
    ready = {'virtual_bus': re.escape(str(tmp_path / 'ttyV1')), 'planner': 'planner up'}
    env = ros_environment(int(ros_env['ROS_DOMAIN_ID']), tmp_path)
    proc = Proc(target, TARGETS[target].argv(tmp_path, ''), env)
    try:
        proc.wait_for(ready[target], timeout=30)
        code = _volley(proc)
        assert code == 0, f'{target} ended with {code} under a volley of SIGINT\n{proc.output}'
        assert 'Traceback' not in proc.output
    finally:
        proc.stop()
