"""``worm bag record`` through the runtime: late topics, every message kept, clean close."""

from __future__ import annotations

from pathlib import Path
import signal

import pytest
from rosbags.highlevel import AnyReader

from tests.support import ProcessGroup
from tests.system_support import record_a_talker_without_gaps


@pytest.mark.parametrize('storage', ['mcap', 'sqlite3'])
def test_record_late_topic_keeps_every_message_and_closes_on_signal(
        procs: ProcessGroup, tmp_path: Path, storage: str) -> None:
    record_a_talker_without_gaps(procs, tmp_path / 'run', storage=storage)


def test_a_recording_stopped_before_any_message_says_so_and_exits_1(
        procs: ProcessGroup, tmp_path: Path) -> None:
    rec = procs.worm('record', 'bag', 'record', '-o', str(tmp_path / 'bag'), '/nobody_here')
    rec.wait_for('waiting for: /nobody_here')
    rec.signal(signal.SIGINT)
    assert rec.wait(30) == 1, rec.output
    assert ('nothing recorded: no publisher of /nobody_here appeared; '
            f'{tmp_path / "bag"} is an empty bag') in rec.output
    assert 'Traceback' not in rec.output
    with AnyReader([tmp_path / 'bag']) as reader:   # the empty bag still opens
        assert reader.message_count == 0


def test_recording_starts_within_0_3_s_of_the_publisher_being_discovered(
        procs: ProcessGroup, tmp_path: Path) -> None:
    """The recorder's own bound: first message − last look at the graph without the topic."""
    rec = procs.worm('record', 'bag', 'record', '-o', str(tmp_path / 'bag'), '/joint_states')
    rec.wait_for('waiting for: /joint_states')
    talker = procs.python('talker', Path(__file__).parent / 'nodes' / 'talker.py', '--ros-args',
                          '-p', 'rate:=100.0')
    rec.wait_for(r'\(/joint_states [1-9]\d+\)')
    talker.signal(signal.SIGINT)
    assert talker.wait() == 0
    rec.signal(signal.SIGINT)
    assert rec.wait(30) == 0, rec.output
    delay = float(rec.wait_for(r'/joint_states: recorded from ([\d.]+) s after its publisher '
                               r'was discovered, at most').group(1))
    assert delay <= 0.3, rec.output
