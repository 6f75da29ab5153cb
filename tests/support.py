"""Helpers of the system tests: isolated ROS environments and managed processes."""

from __future__ import annotations

import json
import os
from pathlib import Path
import queue
import re
import shutil
import signal
import subprocess
import sys
import threading
import time
from typing import Any, Callable, Iterator, Sequence


VENV_BIN = Path(sys.executable).parent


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


WORM = executable('worm', 'worm_common')


def processes_marked(base: str) -> list[tuple[int, str]]:
    """(pid, command line) of live processes whose ``WORM_TEST_TMP`` is under ``base``."""
    found = []
    for entry in Path('/proc').iterdir():
        if not entry.name.isdigit() or int(entry.name) == os.getpid():
            continue
        try:
            environ = (entry / 'environ').read_bytes().split(b'\0')
            state = (entry / 'stat').read_text().rsplit(')', 1)[1].split()[0]
            cmdline = (entry / 'cmdline').read_bytes().replace(b'\0', b' ')
        except OSError:  # gone meanwhile, or not ours to read
            continue
        if state != 'Z' and any(v.startswith(b'WORM_TEST_TMP=' + base.encode())
                                for v in environ):
            found.append((int(entry.name), cmdline.decode('utf-8', 'replace').strip()))
    return found


def ros_environment(domain_id: int, tmp_path: Path) -> dict[str, str]:
    """A copy of os.environ for one test: its own domain and tag, loopback-only discovery."""
    env = dict(os.environ)
    tag = f'worm-test-{os.getpid()}-{domain_id}-{tmp_path.name}'
    env.update({
        'ROS_DOMAIN_ID': str(domain_id),
        'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST',
        'CYCLONEDDS_URI': (
            '<CycloneDDS><Domain><General><Interfaces><NetworkInterface name="lo"/>'
            '</Interfaces></General><Discovery><Tag>' + tag + '</Tag></Discovery></Domain>'
            '</CycloneDDS>'),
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
        self._new: queue.Queue[str] = queue.Queue()
        self.popen = subprocess.Popen(
            self.argv, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
            bufsize=1, start_new_session=True)
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self) -> None:
        assert self.popen.stdout is not None
        for line in self.popen.stdout:
            line = line.rstrip('\n')
            self.lines.append(line)
            self._new.put(line)
        self._new.put('\0EOF')

    def wait_for(self, pattern: str, timeout: float = 20.0) -> re.Match[str]:
        """Wait until a line matches ``pattern`` (regex); AssertionError on timeout or exit."""
        rx = re.compile(pattern)
        for line in list(self.lines):
            m = rx.search(line)
            if m:
                return m
        deadline = time.monotonic() + timeout
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                raise AssertionError(f'{self.name}: no line matching {pattern!r} in {timeout} s')
            try:
                line = self._new.get(timeout=left)
            except queue.Empty:
                continue
            if line == '\0EOF':
                raise AssertionError(
                    f'{self.name} exited ({self.popen.poll()}) before printing {pattern!r}')
            m = rx.search(line)
            if m:
                return m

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


def json_records(proc: Proc, start: int = 0) -> Iterator[tuple[int, dict[str, Any]]]:
    """(line index, record) of every JSON line a probe printed, from line ``start`` on."""
    for i, line in enumerate(list(proc.lines[start:]), start):
        if line.startswith('{'):
            yield i, json.loads(line)


def collect(proc: Proc, topic: str, count: int, where: Callable[[dict], bool] = lambda r: True,
            after: int = 0, timeout: float = 10.0) -> tuple[list[dict[str, Any]], int]:
    """
    ``count`` records of ``topic`` after line ``after`` matching ``where``; the next line.

    A record names its topic in ``topic``; the virtual bus's state records, which have none,
    count as topic ``state``.
    """
    deadline = time.monotonic() + timeout
    found: list[dict[str, Any]] = []
    seen = after
    while time.monotonic() < deadline:
        for i, rec in json_records(proc, seen):
            seen = i + 1
            if rec.get('topic', 'state' if 'state' in rec else '') == topic and where(rec):
                found.append(rec)
                if len(found) == count:
                    return found, seen
        if proc.popen.poll() is not None:
            break
        time.sleep(0.01)  # a poll of the collected output, bounded by the deadline
    raise AssertionError(f'{proc.name}: {len(found)} of {count} {topic} records in {timeout} s')
