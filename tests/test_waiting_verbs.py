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

from tests.support import Proc, ProcessGroup


#: CPU time allowed while waiting, as a share of one core.
CPU_LIMIT = 0.01
WINDOW = 4.0
_TICK = os.sysconf('SC_CLK_TCK')


def cpu_seconds(pid: int) -> float:
    """User + system CPU time of ``pid`` (all its threads) from /proc/<pid>/stat."""
    fields = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / _TICK


def assert_stops_cleanly(proc: Proc, sig: int, code: int = 0) -> None:
    proc.signal(sig)
    t0 = time.monotonic()
    got = proc.wait(timeout=10)
    assert time.monotonic() - t0 < 2.0, f'{proc.name} took {time.monotonic() - t0:.2f} s'
    assert got == code, proc.output
    assert 'Traceback' not in proc.output, proc.output


WAITS = {
    'topic echo': (('topic', 'echo', '/nothing', '--once'), 'does not appear to be published',
                   signal.SIGTERM),
    'topic hz': (('topic', 'hz', '/nothing'), 'does not appear to be published', signal.SIGINT),
    'topic pub': (('topic', 'pub', '--once', '--max-wait-time-secs', '60', '/nobody_listens',
                   'std_msgs/msg/String', '{data: x}'),
                  'Waiting for at least 1 matching subscription', signal.SIGTERM),
    'param get': (('param', 'get', '/nobody', 'rate', '--timeout', '60'), 'waiting for node',
                  signal.SIGTERM),
    'bag record': (('bag', 'record', '-o', '{tmp}/bag', '/nothing'), 'waiting for: /nothing',
                   signal.SIGINT),
}
#: Exit status on the signal: a recording that got nothing says so and exits 1 (docs/bags.md).
STOPPED_CODE = {'bag record': 1}


def test_waiting_verbs_sleep_and_end_on_a_signal(procs: ProcessGroup, tmp_path: Path) -> None:
    # All at once (one measurement window for all of them keeps the suite short).
    # Our own waits: under rclpy `worm param` hands over to `ros2 param`, so the DDS backend.
    started = {verb: procs.worm(verb, *(a.replace('{tmp}', str(tmp_path)) for a in argv),
                                WORM_RUNTIME='dds')
               for verb, (argv, _, _) in WAITS.items()}
    for verb, proc in started.items():
        proc.wait_for(WAITS[verb][1], timeout=30)
    time.sleep(1.0)  # the end of their start-up (imports, discovery) is not their wait
    before = {verb: cpu_seconds(proc.popen.pid) for verb, proc in started.items()}
    t0 = time.monotonic()
    time.sleep(WINDOW)  # the measurement window itself, not a synchronisation
    span = time.monotonic() - t0
    shares = {verb: (cpu_seconds(proc.popen.pid) - before[verb]) / span
              for verb, proc in started.items()}
    report = 'CPU while waiting: ' + ', '.join(f'{v} {s:.2%}' for v, s in shares.items())
    print('\n' + report)
    assert all(share < CPU_LIMIT for share in shares.values()), report
    for verb, proc in started.items():
        assert_stops_cleanly(proc, WAITS[verb][2], STOPPED_CODE.get(verb, 0))
