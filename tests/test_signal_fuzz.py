"""
The signal fuzz in the suite: each executable and waiting verb once, at a seeded moment.

tests/signal_fuzz.py has the rules; bench/signal_soak.py runs any count of trials.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.signal_fuzz import run_trial, schedule, Trial


SEED = 15
TRIALS = schedule(SEED, per_target=1)


def test_the_fuzz_covers_every_target_and_both_signals() -> None:
    assert {t.target for t in TRIALS} == {
        'bus', 'virtual_bus', 'twin', 'planner', 'controller', 'record', 'topic echo',
        'topic hz', 'param get', 'bag record', 'demo'}
    assert len({t.sig for t in TRIALS}) == 2
    assert all(0.0 <= t.delay <= 3.0 for t in TRIALS)


@pytest.mark.parametrize('trial', TRIALS, ids=str)
def test_a_signal_at_any_moment_ends_the_process_cleanly(
        trial: Trial, ros_env: dict[str, str], tmp_path: Path) -> None:
    result = run_trial(trial, int(ros_env['ROS_DOMAIN_ID']), tmp_path)
    assert not result.problems, f'{trial}: {result.problems}\n{result.output[-3000:]}'
