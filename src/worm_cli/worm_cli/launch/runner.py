"""
Run the processes of a launch plan: prefixed output, signal forwarding, orderly shutdown.

Each process gets a label ``<exec_name or executable>-<n>`` as ros2 launch gives it, and every
line it prints is shown as ``[label] line``. SIGINT or SIGTERM to the runner sends SIGINT to
every process, then SIGTERM after ``sigint_timeout`` and SIGKILL after ``sigterm_timeout``
more, as launch escalates. As in ros2 launch, a process that exits (even non-zero) leaves the
others running; a process with ``on_exit: shutdown`` stops the others whenever it exits (the
shipped launch files put it on the nodes the graph cannot run without). ``respawn`` restarts a
process after ``respawn_delay``.

While the runner stops the launch, a process that ends by a signal the runner sent it (or
with 0) is *stopped* (INFO); any other non-zero end is a *failure* (ERROR, naming the exit
code and the signal). The runner returns 1 if any process failed or could not be started,
else 0 (where ros2 launch returns 0 either way).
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

from worm_cli.errors import LaunchError
from worm_cli.launch.actions import (
    ExecuteAction,
    LaunchPlan,
    NodeAction,
    ParamFileArg,
    ParamValueArg,
)


__all__ = ['ProcessSpec', 'node_command', 'plan_processes', 'LaunchRunner']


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
    #: Working directory (the launcher's when None).
    cwd: str | None = None
    #: Start it with SIGINT held: a command that releases it once it can take it
    #: (``worm_cli.verbs.run.releases_sigint``), so no SIGINT lands in Python's own start-up.
    hold_sigint: bool = False


def node_command(node: NodeAction) -> list[str]:
    """
    The command of ``node``: its executable, found as ``worm run`` finds it, run directly.

    Found here, once, instead of by a ``worm run`` process per node that then executes it: that
    hop cost each node a second interpreter and an entry-point scan (0.2 s of CPU) at start-up.
    One not found here (a package of another machine, in ``--print``) is left to ``worm run``
    (``python -m worm_cli run``), which says what is missing when it runs, as ros2 launch does.
    """
    from worm_cli.verbs.run import exec_command, find_executable
    try:
        found = find_executable(node.package, node.executable)
    except LaunchError:
        return [sys.executable, '-m', 'worm_cli', 'run', node.package, node.executable,
                *node.node_argv()]
    return exec_command(found, node.node_argv())


def plan_processes(plan: LaunchPlan,
                   command: Callable[[NodeAction], list[str]] = node_command,
                   warn: Callable[[str], None] | None = None) -> list[ProcessSpec]:
    """
    Processes for the nodes and executables of ``plan``; nodes' commands built by ``command``.

    A relative parameter file is the one below the current directory, as for ros2 launch (whose
    nodes run there): it is passed as that absolute path. One that is not a file is dropped
    with a warning naming both paths, as launch_ros drops it.
    """
    from worm_cli.verbs.run import releases_sigint
    specs = []
    for number, action in enumerate(plan.ordered(), start=1):
        if isinstance(action, ExecuteAction):
            label = f'{action.name or os.path.basename(action.cmd[0])}-{number}'
            specs.append(ProcessSpec(label, action.cmd, action.respawn, action.respawn_delay,
                                     action.shutdown_on_exit, action.env, action.cwd))
            continue
        node = action
        label = f'{node.exec_name or os.path.basename(node.executable)}-{number}'
        kept: list[ParamValueArg | ParamFileArg] = []
        for param in node.parameters:
            if isinstance(param, ParamFileArg):
                path = os.path.abspath(param.path)
                if not os.path.isfile(path):
                    if warn is not None:
                        shown = param.path if path == param.path else f'{param.path} ({path})'
                        warn(f'[WARNING] [{label}]: Parameter file path is not a file: {shown}')
                    continue
                param = ParamFileArg(path)
            kept.append(param)
        argv = command(replace(node, parameters=tuple(kept)))
        specs.append(ProcessSpec(label, tuple(argv), node.respawn, node.respawn_delay,
                                 node.shutdown_on_exit, node.env,
                                 hold_sigint=releases_sigint(argv)))
    return specs


class _Child:
    def __init__(self, spec: ProcessSpec) -> None:
        self.spec = spec
        self.proc: subprocess.Popen[bytes] | None = None
        self.readers: list[threading.Thread] = []
        self.restart_at: float | None = None
        self.done = False


def describe_exit(code: int) -> str:
    """``exit code <n>``, with the signal's name when a signal ended the process."""
    if code < 0:
        try:
            return f'exit code {code}, killed by {signal.Signals(-code).name}'
        except ValueError:
            pass
    return f'exit code {code}'


class LaunchRunner:
    """Start ``specs``, relay their output, stop them together; :meth:`run` returns the code."""

    def __init__(self, specs: Sequence[ProcessSpec], out: TextIO | None = None,
                 err: TextIO | None = None, *, sigint_timeout: float = 5.0,
                 sigterm_timeout: float = 5.0, env: dict[str, str] | None = None,
                 clock: Callable[[], float] = time.monotonic,
                 ignore_signals_after: bool = False) -> None:
        """
        Runner of ``specs``, printing to ``out`` and ``err`` (stdout and stderr by default).

        ``ignore_signals_after``: once :meth:`run` is over, SIGINT and SIGTERM are ignored
        instead of getting their previous handlers back (a command that is about to exit with
        the launch's code: a late Ctrl-C must not change it).
        """
        self._children = [_Child(s) for s in specs]
        self._out = out or sys.stdout
        self._err = err or sys.stderr
        self._timeouts = (sigint_timeout, sigterm_timeout)
        self._env = {**os.environ, 'PYTHONUNBUFFERED': '1', **(env or {})}
        self._clock = clock
        self._ignore_after = ignore_signals_after
        self._lock = threading.Lock()
        #: Exits of children, and (None, signal) from the signal handler: a SimpleQueue, whose
        #: put is reentrant (safe in a handler that interrupts a get of the same thread).
        self._exits: queue.SimpleQueue[tuple[_Child | None, int]] = queue.SimpleQueue()
        self._signal: int | None = None
        self._stop = False
        #: The signals the runner has sent while stopping the launch.
        self._sent: set[int] = set()
        #: Labels of the processes that failed (or could not start).
        self.failed: list[str] = []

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
        # The child inherits this thread's signal mask; a SIGINT to the launcher meanwhile
        # waits for the mask's restoration below.
        held = signal.pthread_sigmask(signal.SIG_BLOCK, [signal.SIGINT]) \
            if child.spec.hold_sigint else None
        try:
            proc = subprocess.Popen(child.spec.argv, stdout=subprocess.PIPE,
                                    stderr=subprocess.PIPE, stdin=subprocess.DEVNULL,
                                    env={**self._env, **dict(child.spec.env)},
                                    cwd=child.spec.cwd, start_new_session=True)
        except OSError as err:
            self._print(self._err, f'[ERROR] [{child.spec.label}]: cannot start: {err}')
            child.done = True
            self.failed.append(child.spec.label)
            self._stop = True
            return
        finally:
            if held is not None:
                signal.pthread_sigmask(signal.SIG_SETMASK, held)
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

    def _report(self, child: _Child, code: int, stopping: bool) -> None:
        """Log an exit: finished, stopped (by the runner's own signal) or died (a failure)."""
        assert child.proc is not None
        label, pid = child.spec.label, child.proc.pid
        if code == 0:
            self._print(self._out, f'[INFO] [{label}]: process has finished cleanly [pid {pid}]')
        elif stopping and -code in self._sent:
            name = signal.Signals(-code).name
            self._print(self._out, f'[INFO] [{label}]: process has been stopped [pid {pid}, '
                                   f'by {name}]')
        else:
            self.failed.append(label)
            cmd = shlex.join(child.spec.argv)
            self._print(self._err, f'[ERROR] [{label}]: process has died [pid {pid}, '
                                   f"{describe_exit(code)}, cmd '{cmd}'].")

    def _handle_exit(self, child: _Child, code: int, stopping: bool) -> bool:
        """Record an exit; return whether the launch must now stop."""
        self._report(child, code, stopping)
        if not stopping and child.spec.respawn and not child.spec.shutdown_on_exit:
            child.restart_at = self._clock() + child.spec.respawn_delay
            return False
        child.done = True
        if stopping or not child.spec.shutdown_on_exit:
            return False
        if any(not c.done for c in self._children):
            self._print(self._out, f'[INFO] [launch]: {child.spec.label} has on_exit: shutdown; '
                                   'stopping the others')
        return True

    def _running(self) -> list[_Child]:
        return [c for c in self._children if not c.done and c.restart_at is None]

    def _send(self, sig: int) -> None:
        self._sent.add(sig)
        for child in self._running():
            assert child.proc is not None   # _shutdown marked the unstarted ones done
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
            # One waiting to respawn, or not started yet (a signal while the launch starts
            # its children), has nothing to stop and is not waited for.
            if child.restart_at is not None or child.proc is None:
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
        """
        Run until every process has exited, an ``on_exit: shutdown`` or a signal; stop the rest.

        Returns 1 if a process failed (see the module's docstring), else 0.
        """
        installed = threading.current_thread() is threading.main_thread()
        previous = {}
        try:
            if installed:
                for sig in (signal.SIGINT, signal.SIGTERM):
                    previous[sig] = signal.signal(sig, self._on_signal)
            for child in self._children:
                if self._signal is not None or self._stop:
                    break
                self._start(child)
            self._loop()
            self._shutdown()
        finally:
            for sig, handler in previous.items():
                signal.signal(sig, signal.SIG_IGN if self._ignore_after else handler)
        return 1 if self.failed else 0
