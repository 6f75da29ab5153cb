"""
Verbs that wait for a topic, a node or the system: asleep while they wait, stopped by a signal.

Each verb is started with nothing to wait for; once it says it waits (and a second more for the
end of its start-up), its CPU time is read from /proc over a window, then SIGINT or SIGTERM must
end it within 2 s with exit 0 and no traceback.
"""

from __future__ import annotations

import os
from pathlib import Path
import signal
import time

import pytest

from tests.support import Proc, ProcessGroup


#: CPU time allowed while waiting, as a share of one core.
CPU_LIMIT = 0.01
WINDOW = 3.0
_TICK = os.sysconf('SC_CLK_TCK')


def cpu_seconds(pid: int) -> float:
    """User + system CPU time of ``pid`` (all its threads) from /proc/<pid>/stat."""
    fields = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / _TICK


def cpu_share_over(proc: Proc, window: float, settle: float = 1.0) -> float:
    """The share of a core ``proc`` used in ``window`` seconds, from ``settle`` s on."""
    time.sleep(settle)  # the end of its start-up (imports, discovery) is not its wait
    start, t0 = cpu_seconds(proc.popen.pid), time.monotonic()
    time.sleep(window)  # the measurement window itself, not a synchronisation
    return (cpu_seconds(proc.popen.pid) - start) / (time.monotonic() - t0)


def assert_stops_cleanly(proc: Proc, sig: int) -> None:
    proc.signal(sig)
    t0 = time.monotonic()
    code = proc.wait(timeout=10)
    assert time.monotonic() - t0 < 2.0, f'{proc.name} took {time.monotonic() - t0:.2f} s'
    assert code == 0, proc.output
    assert 'Traceback' not in proc.output, proc.output


WAITS = {
    'topic echo': (('topic', 'echo', '/nothing', '--once'), 'does not appear to be published',
                   signal.SIGTERM),
    'topic hz': (('topic', 'hz', '/nothing'), 'does not appear to be published', signal.SIGINT),
    'param get': (('param', 'get', '/nobody', 'rate', '--timeout', '60'), 'waiting for node',
                  signal.SIGTERM),
    'bag record': (('bag', 'record', '-o', '{tmp}/bag', '/nothing'), 'waiting for: /nothing',
                   signal.SIGINT),
}


@pytest.mark.parametrize('verb', list(WAITS))
def test_a_waiting_verb_sleeps_and_ends_on_a_signal(procs: ProcessGroup, tmp_path: Path,
                                                     verb: str) -> None:
    argv, waiting, sig = WAITS[verb]
    proc = procs.worm(verb, *(a.format(tmp=tmp_path) for a in argv))
    proc.wait_for(waiting)
    share = cpu_share_over(proc, WINDOW)
    assert share < CPU_LIMIT, f'{verb} used {share:.1%} of a core while waiting'
    assert_stops_cleanly(proc, sig)


def test_topic_pub_waiting_for_a_subscriber_ends_on_sigterm(procs: ProcessGroup) -> None:
    proc = procs.worm('pub', 'topic', 'pub', '--once', '--max-wait-time-secs', '60', '/nothing',
                      'std_msgs/msg/String', '{data: x}')
    proc.wait_for('Waiting for at least 1 matching subscription')
    share = cpu_share_over(proc, WINDOW)
    assert share < CPU_LIMIT, f'topic pub used {share:.1%} of a core while waiting'
    assert_stops_cleanly(proc, signal.SIGTERM)
