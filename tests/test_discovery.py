"""Discovery between processes started apart: a later process finds a running node at once."""

from __future__ import annotations

from pathlib import Path
import time

from tests.support import ProcessGroup


NODES = Path(__file__).parent / 'nodes'

#: Fast DDS's own defaults announce a participant 5 times in its first 0.5 s, then every 3 s:
#: a process started 1 s after a node met it only at that node's 3 s announcement (2.5 s
#: after its own start, in 4 of 6 probes). Under worm_common's profile (worm_common.fastdds)
#: and under Cyclone DDS (which answers a new participant at once) it is well inside this.
FOUND_WITHIN_S = 1.2


def test_a_process_started_later_finds_a_running_node_quickly(procs: ProcessGroup) -> None:
    talker = procs.python('talker', NODES / 'talker.py')
    talker.wait_for('talker up')
    up = time.monotonic()
    # The condition under test, not a synchronisation: past Fast DDS's default burst (0.5 s).
    time.sleep(max(0.0, 1.0 - (time.monotonic() - up)))
    watcher = procs.python('watcher', NODES / 'graph_watcher.py', '/joint_states', '10')
    m = watcher.wait_for(r'saw /joint_states ([\d.]+) s after start|no publisher', timeout=30)
    assert m.group(1) is not None, watcher.output
    assert float(m.group(1)) <= FOUND_WITHIN_S, watcher.output
    assert 'XMLPARSER' not in watcher.output + talker.output   # Fast DDS read our profile
