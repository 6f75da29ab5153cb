"""Helpers of the system tests: the probe node, scenario launch, process lookup, a recording."""

from __future__ import annotations

from collections.abc import Callable, Iterator
import json
import os
from pathlib import Path
import shlex
import signal
import subprocess
from typing import Any

from rosbags.highlevel import AnyReader

from tests.support import collect, json_records, Proc, ProcessGroup, WORM
from worm_dds.typestore import typestore
from worm_description.robot import default_robot


PROBE = Path(__file__).parent / 'nodes' / 'system_probe.py'
NAMES = list(default_robot().joint_names)
#: The scenario's flowing topics, each must carry a message within this time [s].
FLOW_TIMEOUT = 5.0
Record = dict[str, Any]
START, HALTED, IDLE, RUNNING = 1, 4, 0, 1


class Probe:
    """tests/nodes/system_probe.py: records out (``t`` on time.monotonic()), orders in."""

    def __init__(self, procs: ProcessGroup, tmp_path: Path, *topics: str) -> None:
        fifo = tmp_path / 'orders'
        os.mkfifo(fifo)
        self._fd = os.open(fifo, os.O_RDWR)     # never blocks; the probe reads when it is up
        params = ['-p', f'topics:={json.dumps(list(topics))}'] if topics else []
        self.proc: Proc = procs.python('probe', PROBE, str(fifo), '--ros-args',
                                       '-r', '__ns:=/worm', *params)

    def close(self) -> None:
        os.close(self._fd)

    def send(self, **order: Any) -> None:
        os.write(self._fd, (json.dumps(order) + '\n').encode())

    def gait(self, action: int = START, **fields: Any) -> None:
        self.send(gait={'action': action, **fields})

    def joints(self, topic: str, position: list[float], names: list[str] = NAMES,
               subscribers: int = 1) -> None:
        self.send(joints={'topic': topic, 'name': names, 'position': position},
                  subscribers=subscribers)

    def mark(self) -> int:
        """The index of the next output line."""
        return len(self.proc.lines)

    def records(self, topic: str, after: int = 0) -> Iterator[Record]:
        """The ``topic`` records printed from line ``after`` on, each with its ``line``."""
        for i, rec in json_records(self.proc, after, topic):
            rec['line'] = i
            yield rec

    def wait(self, topic: str, pred: Callable[[Record], object] = lambda r: True,
             after: int = 0, timeout: float = 10.0) -> Record:
        """The first ``topic`` record from line ``after`` on matching ``pred``, with its line."""
        found, following = collect(self.proc, topic, 1, pred, after, timeout)
        found[0]['line'] = following - 1
        return found[0]

    def flowing(self, topics: tuple[str, ...], after: int) -> None:
        """Each of ``topics`` carries a message after line ``after``."""
        for topic in topics:
            self.wait(topic, after=after, timeout=FLOW_TIMEOUT)


def diag(name: str, pred: Callable[[Record], bool] = lambda r: True) -> Callable[[Record], bool]:
    """A predicate on /diagnostics records of the status ``name``."""
    return lambda r: r['name'] == name and pred(r)


def launch(procs: ProcessGroup, tmp_path: Path, scenario: str, *args: str) -> Proc:
    """``worm launch worm_bringup <scenario>`` with ``args``; returns when it runs."""
    proc = procs.worm('launch', 'launch', 'worm_bringup', scenario, *args)
    proc.wait_for(r'\[twin-\d+\].*twin up', timeout=30)
    return proc


def pid_of(launch_proc: Proc, executable: str) -> int:
    """The pid the launch reports for ``executable``'s process."""
    m = launch_proc.wait_for(rf'\[{executable}-\d+\]: process started with pid \[(\d+)\]')
    return int(m.group(1))


def assert_alive(launch_proc: Proc) -> None:
    assert launch_proc.popen.poll() is None, 'the launch stopped'
    assert 'process has died' not in launch_proc.output


def emulated_commands(tmp_path: Path, *args: str) -> dict[str, list[str]]:
    """The processes of emulated.launch.yaml as `worm launch -p` plans them, by executable."""
    out = subprocess.run([WORM, 'launch', '-p', 'worm_bringup', 'emulated.launch.yaml',
                          f'port:={tmp_path / "ttyV0"}', *args], capture_output=True, text=True,
                         timeout=30, check=True).stdout
    plan = {}
    for line in out.splitlines():
        label, _, command = line.partition(': ')
        plan[label.rsplit('-', 1)[0]] = shlex.split(command)
    return plan


# --- 1. the bus node killed and restarted ------------------------------------------------------


def record_a_talker_without_gaps(procs: ProcessGroup, bag: Path, *,
                                 storage: str = 'mcap', recorder_env: dict[str, str] | None = None,
                                 talker_env: dict[str, str] | None = None) -> None:
    """
    ``worm bag record`` of /joint_states, then a 100 Hz talker that comes late; both stopped.

    Asserts that the bag holds every message from its first on, up to the talker's last, and a
    few hundred of them.
    """
    rec = procs.worm('record', 'bag', 'record', '-o', str(bag), '--storage', storage,
                     '/joint_states', **(recorder_env or {}))
    rec.wait_for('waiting for: /joint_states')
    talker = procs.python('talker', Path(__file__).parent / 'nodes' / 'talker.py', '--ros-args',
                          '-p', 'rate:=100.0', **(talker_env or {}))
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
