"""``worm bag record`` through the runtime: late topics, every message kept, clean close."""

from __future__ import annotations

from pathlib import Path
import signal

import pytest
from rosbags.highlevel import AnyReader

from tests.support import ProcessGroup
from worm_common.typestore import typestore


NODES = Path(__file__).parent / 'nodes'


@pytest.mark.parametrize('storage', ['mcap', 'sqlite3'])
def test_record_late_topic_keeps_every_message_and_closes_on_signal(
        procs: ProcessGroup, tmp_path: Path, storage: str) -> None:
    bag = tmp_path / 'run'
    rec = procs.worm('record', 'bag', 'record', '-o', str(bag), '--storage', storage,
                     '/joint_states')
    rec.wait_for('waiting for: /joint_states')
    talker = procs.python('talker', NODES / 'talker.py', '--ros-args', '-p', 'rate:=100.0')
    rec.wait_for(r'recording /joint_states \[sensor_msgs/msg/JointState\]')
    rec.wait_for(r'\(/joint_states [1-9]\d{2,}\)')  # a few hundred messages in
    talker.signal(signal.SIGINT)
    total = int(talker.wait_for(r'shutting down after (\d+) messages').group(1))
    assert talker.wait() == 0
    rec.signal(signal.SIGTERM)
    assert rec.wait(30) == 0
    with AnyReader([bag], default_typestore=typestore()) as reader:
        seqs = [int(reader.deserialize(raw, conn.msgtype).position[0])
                for conn, _t, raw in reader.messages()]
    assert seqs == list(range(seqs[0], seqs[-1] + 1)), 'a message in between is missing'
    # The talker counts a message once published; a signal inside its tick may come in between.
    assert seqs[-1] in (total - 1, total)
    assert len(seqs) > 100
