"""``worm bag record`` through the runtime: late topics, every message kept, clean close."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.support import ProcessGroup
from tests.system_support import record_a_talker_without_gaps


@pytest.mark.parametrize('storage', ['mcap', 'sqlite3'])
def test_record_late_topic_keeps_every_message_and_closes_on_signal(
        procs: ProcessGroup, tmp_path: Path, storage: str) -> None:
    record_a_talker_without_gaps(procs, tmp_path / 'run', storage=storage)
