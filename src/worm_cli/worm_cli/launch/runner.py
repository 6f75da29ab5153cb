"""
Run the processes of a launch plan: prefixed output, signal forwarding, orderly shutdown.

Each process gets a label ``<exec_name or executable>-<n>`` as ros2 launch gives it, and every
line it prints is shown as ``[label] line``. SIGINT or SIGTERM to the runner sends SIGINT to
every process, then SIGTERM after ``sigint_timeout`` and SIGKILL after ``sigterm_timeout``
more, as launch escalates. As in ros2 launch, a process that exits (even non-zero) leaves the
others running, and the runner exits 0 once all have ended; a node with ``on_exit: shutdown``
stops the others whenever it exits (the shipped launch files put it where safety needs it).
``respawn`` restarts a node after ``respawn_delay``. A process that cannot be started at all
stops the launch with exit 1, as an error in ros2 launch's event loop does.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
import os
import queue
import shlex
import signal
import subprocess
import sys
import threading
import time
from typing import IO, TextIO

from worm_cli.launch.actions import LaunchPlan, NodeAction, ParamFileArg


__all__ = ['ProcessSpec', 'worm_run_command', 'plan_processes', 'LaunchRunner']


@dataclass(frozen=True)
class ProcessSpec:
    """One process to run and how to treat its exit."""

    label: str
    argv: tuple[str, ...]
    respawn: bool = False
    respawn_delay: float = 0.0
    shutdown_on_exit: bool = False
    #: Extra environment, over the launcher's.
    env: tuple[tuple[str, str], ...] = ()


def worm_run_command(node: NodeAction) -> list[str]:
    """``worm run <pkg> <exec> <node argv>`` for ``node``, as ``python -m`` of the run verb."""
    return [sys.executable, '-m', 'worm_cli', 'run', node.package, node.executable,
            *node.node_argv()]


def plan_processes(plan: LaunchPlan,
                   command: Callable[[NodeAction], list[str]] = worm_run_command,
                   warn: Callable[[str], None] | None = None) -> list[ProcessSpec]:
    """
    Processes for the nodes of ``plan``, built by ``command``.

    Parameter files that are not files are dropped with a warning, as launch_ros does.
    """
    specs = []
    for number, node in enumerate(plan.nodes, start=1):
        label = f'{node.exec_name or os.path.basename(node.executable)}-{number}'
        missing = [p for p in node.parameters
                   if isinstance(p, ParamFileArg) and not os.path.isfile(p.path)]
        for param in missing:
            if warn is not None:
                warn(f'[WARNING] [{label}]: Parameter file path is not a file: {param.path}')
        kept = tuple(p for p in node.parameters if p not in missing)
        argv = command(replace(node, parameters=kept))
        specs.append(ProcessSpec(label, tuple(argv), node.respawn, node.respawn_delay,
                                 node.shutdown_on_exit, node.env))
    return specs


class _Child:
    def __init__(self, spec: ProcessSpec) -> None:
        self.spec = spec
        self.proc: subprocess.Popen[bytes] | None = None
        self.readers: list[threading.Thread] = []
        self.restart_at: float | None = None
        self.done = False


class LaunchRunner:
    """Start ``specs``, relay their output, stop them together; :meth:`run` returns the code."""

    def __init__(self, specs: Sequence[ProcessSpec], out: TextIO | None = None,
                 err: TextIO | None = None, *, sigint_timeout: float = 5.0,
                 sigterm_timeout: float = 5.0, env: dict[str, str] | None = None,
                 clock: Callable[[], float] = time.monotonic) -> None:
        self._children = [_Child(s) for s in specs]
        self._out = out or sys.stdout
        self._err = err or sys.stderr
        self._timeouts = (sigint_timeout, sigterm_timeout)
        self._env = {**os.environ, 'PYTHONUNBUFFERED': '1', **(env or {})}
        self._clock = clock
        self._lock = threading.Lock()
        #: Exits of children, and (None, signal) from the signal handler: a SimpleQueue, whose
        #: put is reentrant (safe in a handler that interrupts a get of the same thread).
        self._exits: queue.SimpleQueue[tuple[_Child | None, int]] = queue.SimpleQueue()
        self._signal: int | None = None
        self._stop = False
        self._code = 0

    def _print(self, stream: TextIO, text: str) -> None:
        with self._lock:
            stream.write(text + '\n')
            stream.flush()

    def _relay(self, child: _Child, pipe: IO[bytes], stream: TextIO) -> None:
        for raw in iter(pipe.readline, b''):
            line = raw.decode('utf-8', errors='replace').rstrip('\r\n')
            self._print(stream, f'[{child.spec.label}] {line}')
        pipe.close()

    def _wait(self, child: _Child) -> None:
        assert child.proc is not None
        code = child.proc.wait()
        for reader in child.readers:
            reader.join()
        self._exits.put((child, code))

    def _start(self, child: _Child) -> None:
        try:
            proc = subprocess.Popen(child.spec.argv, stdout=subprocess.PIPE,
                                    stderr=subprocess.PIPE, stdin=subprocess.DEVNULL,
                                    env={**self._env, **dict(child.spec.env)},
                                    start_new_session=True)
        except OSError as err:
            self._print(self._err, f'[ERROR] [{child.spec.label}]: cannot start: {err}')
            child.done = True
            self._code, self._stop = 1, True
            return
        child.proc, child.restart_at = proc, None
        assert proc.stdout is not None and proc.stderr is not None
        child.readers = [threading.Thread(target=self._relay, args=(child, pipe, stream),
                                          daemon=True)
                         for pipe, stream in ((proc.stdout, self._out), (proc.stderr, self._err))]
        for reader in child.readers:
            reader.start()
        threading.Thread(target=self._wait, args=(child,), daemon=True).start()
        self._print(self._out, f'[INFO] [{child.spec.label}]: process started with pid '
                               f'[{proc.pid}]')

    def _on_signal(self, signum: int, frame: object) -> None:
        self._signal = signum
        self._exits.put((None, signum))  # wakes the loop's wait at once

    def _report(self, child: _Child, code: int) -> None:
        assert child.proc is not None
        label, pid = child.spec.label, child.proc.pid
        if code == 0:
            self._print(self._out, f'[INFO] [{label}]: process has finished cleanly [pid {pid}]')
        else:
            cmd = shlex.join(child.spec.argv)
            self._print(self._err, f'[ERROR] [{label}]: process has died [pid {pid}, exit code '
                                   f"{code}, cmd '{cmd}'].")

    def _handle_exit(self, child: _Child, code: int, stopping: bool) -> bool:
        """Record an exit; return whether the launch must now stop."""
        self._report(child, code)
        if not stopping and child.spec.respawn and not child.spec.shutdown_on_exit:
            child.restart_at = self._clock() + child.spec.respawn_delay
            return False
        child.done = True
        return not stopping and child.spec.shutdown_on_exit

    def _running(self) -> list[_Child]:
        return [c for c in self._children if not c.done and c.restart_at is None]

    def _send(self, sig: int) -> None:
        for child in self._running():
            assert child.proc is not None
            try:
                os.killpg(child.proc.pid, sig)
            except ProcessLookupError:
                pass

    def _drain(self, deadline: float) -> None:
        while self._running() and self._clock() < deadline:
            try:
                child, code = self._exits.get(timeout=max(0.0, deadline - self._clock()))
            except queue.Empty:
                continue
            if child is not None:
                self._handle_exit(child, code, stopping=True)

    def _next_wait(self) -> float:
        """Seconds until the next respawn is due (at most one, to look at the clock)."""
        due = [c.restart_at - self._clock() for c in self._children if c.restart_at is not None]
        return max(0.0, min([1.0, *due]))

    def _shutdown(self) -> None:
        for child in self._children:
            if child.restart_at is not None:
                child.restart_at, child.done = None, True
        for sig, timeout in ((signal.SIGINT, self._timeouts[0]),
                             (signal.SIGTERM, self._timeouts[1]), (signal.SIGKILL, 5.0)):
            if not self._running():
                return
            if sig != signal.SIGINT:
                self._print(self._err, f'[WARNING] [launch]: escalating to {sig.name}')
            self._send(sig)
            self._drain(self._clock() + timeout)

    def _loop(self) -> None:
        while any(not c.done for c in self._children) and not self._stop:
            if self._signal is not None:
                name = signal.Signals(self._signal).name
                self._print(self._out, f'[WARNING] [launch]: user interrupted with {name}')
                return
            now = self._clock()
            for child in self._children:
                if child.restart_at is not None and now >= child.restart_at:
                    self._start(child)
            try:
                exited, code = self._exits.get(timeout=self._next_wait())
            except queue.Empty:
                continue
            if exited is not None and self._handle_exit(exited, code, stopping=False):
                return

    def run(self) -> int:
        """Run until every process has exited, a failure or a signal; return the exit code."""
        installed = threading.current_thread() is threading.main_thread()
        previous = {}
        if installed:
            for sig in (signal.SIGINT, signal.SIGTERM):
                previous[sig] = signal.signal(sig, self._on_signal)
        try:
            for child in self._children:
                self._start(child)
            self._loop()
            self._shutdown()
        finally:
            for sig, handler in previous.items():
                signal.signal(sig, handler)
        return self._code
