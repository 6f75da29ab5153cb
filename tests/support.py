"""
Helpers of the system tests: isolated ROS environments, managed processes, their JSON records.

A probe prints each message it receives as one JSON line; ``collect`` and ``wait_record`` wait
for such records (by topic and predicate) as the process prints them.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator, Sequence
from importlib import metadata
import importlib.util
import json
import os
from pathlib import Path
import re
import shutil
import signal
import subprocess
import sys
import threading
import time
from typing import Any


VENV_BIN = Path(sys.executable).parent
#: How long a wait for output lasts by default [s] (a probe's start-up on a loaded machine).
TIMEOUT = 15.0
#: How often a wait calls its ``every`` [s].
EVERY = 0.05
#: How many of the last lines a failed wait shows.
TAIL = 20
Record = dict[str, Any]


def install_closure(dist: str) -> set[str]:
    """The distributions ``dist`` installs, itself included (extras left out), transitively."""
    seen: set[str] = set()
    todo = [dist]
    while todo:
        name = re.split(r'[<>=!~;\[ ]', todo.pop(), maxsplit=1)[0].strip().lower()
        name = name.replace('-', '_')
        if name in seen:
            continue
        seen.add(name)
        try:
            requirements = metadata.requires(name) or []
        except metadata.PackageNotFoundError:
            continue
        todo += [r for r in requirements if 'extra ==' not in r]
    return seen


def executable(name: str, package: str | None = None) -> str:
    """
    A console script, found as ``ros2 run`` finds it.

    Beside the interpreter (the .venv), else ``<prefix>/lib/<package>/<name>`` for each prefix
    of ``AMENT_PREFIX_PATH`` (a colcon install puts console scripts there, not on PATH; any
    package when none is given), else on PATH.
    """
    beside = VENV_BIN / name
    if beside.exists():
        return str(beside)
    for prefix in filter(None, os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep)):
        lib = Path(prefix) / 'lib'
        for path in sorted(lib.glob(f'{package or "*"}/{name}')):
            if path.is_file() and os.access(path, os.X_OK):
                return str(path)
    return shutil.which(name) or name


WORM = executable('worm', 'worm_cli')


def _src_test_module(name: str) -> Any:
    """A module of src/worm_cli/test, loaded by path (that test tree stands alone)."""
    path = Path(__file__).resolve().parent.parent / 'src' / 'worm_cli' / 'test' / f'{name}.py'
    spec = importlib.util.spec_from_file_location(f'worm_common_test_{name}', path)
    assert spec is not None and spec.loader is not None, path
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


_LEFT = _src_test_module('test_zz_no_process_left')
#: (pid, command line) of the live processes whose ``WORM_TEST_TMP`` is under a base directory.
processes_marked: Callable[[str], list[tuple[int, str]]] = _LEFT.processes_marked
#: ``processes_marked(base)`` once each has exited or a timeout [s] has passed.
left_running: Callable[..., list[tuple[int, str]]] = _LEFT.left_running


def ros_environment(domain_id: int, tmp_path: Path) -> dict[str, str]:
    """
    A copy of os.environ for one test: its own domain, loopback-only discovery.

    The domain alone keeps tests apart: a Cyclone discovery ``<Tag>`` would too, but it is a
    Cyclone extension that Fast DDS (rclpy's default RMW) does not carry, so a tagged Cyclone
    participant ignores every rclpy peer.
    """
    env = dict(os.environ)
    env.update({
        'ROS_DOMAIN_ID': str(domain_id),
        'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST',
        'CYCLONEDDS_URI': (
            '<CycloneDDS><Domain><General><Interfaces><NetworkInterface name="lo"/>'
            '</Interfaces></General></Domain></CycloneDDS>'),
        'PYTHONUNBUFFERED': '1',
        'WORM_TEST_TMP': str(tmp_path),
    })
    env.pop('ROS_LOCALHOST_ONLY', None)
    return env


class Proc:
    """A started process whose merged output is collected line by line."""

    def __init__(self, name: str, argv: Sequence[str], env: dict[str, str]) -> None:
        self.name = name
        self.argv = list(argv)
        self.lines: list[str] = []
        self._grown = threading.Condition()     # notified on each new line and at the end
        self._eof = False
        self.popen = subprocess.Popen(
            self.argv, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
            bufsize=1, start_new_session=True)
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self) -> None:
        assert self.popen.stdout is not None
        for line in self.popen.stdout:
            with self._grown:
                self.lines.append(line.rstrip('\n'))
                self._grown.notify_all()
        with self._grown:
            self._eof = True
            self._grown.notify_all()

    def _ended(self) -> bool:
        """Whether all output is in: read to its end, or the process exited (reader drained)."""
        if self._eof:
            return True
        if self.popen.poll() is None:
            return False
        self._reader.join(timeout=1.0)  # what it printed before it exited; a child may hold on
        return True

    def follow(self, start: int = 0, timeout: float = TIMEOUT,
               every: Callable[[], object] | None = None) -> Iterator[tuple[int, str]]:
        """
        (index, line) of each output line from line ``start`` on, waiting for new ones.

        Ends when ``timeout`` has passed or the output has ended. ``every``, if given, is called
        at once and then every ``EVERY`` seconds while it waits (to repeat an order, say).
        """
        deadline = time.monotonic() + timeout
        seen, call_at = start, time.monotonic()
        while True:
            ended = self._ended()     # first: the lines read next hold all there will be
            new = self.lines[seen:]
            yield from enumerate(new, seen)
            seen += len(new)
            now = time.monotonic()
            if ended or now >= deadline:
                return
            if every is not None and now >= call_at:
                every()
                call_at = now + EVERY
            wake = min(deadline, call_at) if every is not None else deadline
            self._wait_past(seen, wake - now)

    def _wait_past(self, seen: int, timeout: float) -> None:
        """Return once there are more than ``seen`` lines or the output ended, or at timeout."""
        with self._grown:
            self._grown.wait_for(lambda: len(self.lines) > seen or self._eof, timeout)

    def failure(self, missing: str, timeout: float) -> AssertionError:
        """The error of a wait that did not see ``missing``: why, and the last lines printed."""
        code = self.popen.poll()
        why = (f'exited ({code})' if code is not None else 'its output ended' if self._eof
               else f'not within {timeout} s')
        tail = '\n'.join(f'  | {line}' for line in self.lines[-TAIL:])
        return AssertionError(f'{self.name}: {missing}: {why}; its last lines:\n{tail}')

    def wait_for(self, pattern: str, timeout: float = 20.0) -> re.Match[str]:
        """Wait until a line matches ``pattern`` (regex); AssertionError on timeout or exit."""
        rx = re.compile(pattern)
        for _, line in self.follow(0, timeout):
            if m := rx.search(line):
                return m
        raise self.failure(f'no line matching {pattern!r}', timeout)

    def signal(self, sig: int = signal.SIGINT) -> None:
        """Send ``sig`` to the process."""
        if self.popen.poll() is None:
            self.popen.send_signal(sig)

    def wait(self, timeout: float = 20.0) -> int:
        """Wait for exit and the end of its output; the exit code."""
        code = self.popen.wait(timeout=timeout)
        self._reader.join(timeout=timeout)
        return code

    def stop(self) -> None:
        """SIGINT, then SIGKILL of the whole session if it does not exit."""
        if self.popen.poll() is None:
            self.popen.send_signal(signal.SIGINT)
            try:
                self.popen.wait(timeout=10)
            except subprocess.TimeoutExpired:
                os.killpg(self.popen.pid, signal.SIGKILL)
                self.popen.wait(timeout=10)
        self._reader.join(timeout=5)

    @property
    def output(self) -> str:
        """Everything printed so far."""
        return '\n'.join(self.lines)


class ProcessGroup:
    """The processes of one test."""

    def __init__(self, env: dict[str, str]) -> None:
        self.env = env
        self.procs: list[Proc] = []

    def start(self, name: str, argv: Sequence[str], **extra_env: str) -> Proc:
        """Start ``argv`` in the test's environment (plus ``extra_env``)."""
        env = dict(self.env, **extra_env)
        proc = Proc(name, argv, env)
        self.procs.append(proc)
        return proc

    def python(self, name: str, script: str | Path, *args: str, **extra_env: str) -> Proc:
        """Start a Python script with the test interpreter."""
        return self.start(name, [sys.executable, str(script), *args], **extra_env)

    def worm(self, name: str, *args: str, **extra_env: str) -> Proc:
        """Start ``worm <args>``."""
        return self.start(name, [WORM, *args], **extra_env)

    def stop_all(self) -> None:
        """Stop every process still running."""
        for proc in reversed(self.procs):
            proc.stop()

    def report(self) -> str:
        """Each process's command line and output, for a failed test."""
        out = []
        for proc in self.procs:
            out.append(f'\n===== {proc.name}: {" ".join(proc.argv)} (exit {proc.popen.poll()})\n')
            out.append(proc.output + '\n')
        return ''.join(out)


def topic_of(record: Record) -> str:
    """A record's topic; the virtual bus's state records, which name none, are ``state``."""
    return str(record.get('topic', 'state' if 'state' in record else ''))


def _json(lines: Iterable[tuple[int, str]]) -> Iterator[tuple[int, Record]]:
    for i, line in lines:
        if line.startswith('{'):
            yield i, json.loads(line)


def json_records(proc: Proc, start: int = 0, topic: str | None = None
                 ) -> Iterator[tuple[int, Record]]:
    """(line index, record) of each JSON line ``proc`` has printed from line ``start`` on."""
    for i, rec in _json(enumerate(list(proc.lines[start:]), start)):
        if topic is None or topic_of(rec) == topic:
            yield i, rec


def collect(proc: Proc, topic: str, count: int, where: Callable[[Record], object] = lambda r: True,
            after: int = 0, timeout: float = TIMEOUT,
            every: Callable[[], object] | None = None) -> tuple[list[Record], int]:
    """
    ``count`` records of ``topic`` from line ``after`` on matching ``where``; the next line.

    Waits for them as ``proc`` prints them (``Proc.follow``, which calls ``every`` meanwhile);
    AssertionError with the last lines printed if they do not come within ``timeout``.
    """
    found: list[Record] = []
    for i, rec in _json(proc.follow(after, timeout, every)):
        if topic_of(rec) == topic and where(rec):
            found.append(rec)
            if len(found) == count:
                return found, i + 1
    raise proc.failure(f'{len(found)} of {count} {topic} records as expected', timeout)


def wait_record(proc: Proc, topic: str, where: Callable[[Record], object] = lambda r: True,
                after: int = 0, timeout: float = TIMEOUT) -> Record:
    """The first record of ``topic`` from line ``after`` on matching ``where`` (``collect``)."""
    return collect(proc, topic, 1, where, after, timeout)[0][0]
