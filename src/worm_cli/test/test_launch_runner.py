"""The launch runner with tiny Python processes: output, signals, failures, respawn."""

from __future__ import annotations

import io
import os
from pathlib import Path
import queue
import signal
import subprocess
import sys
import textwrap
import threading
import time

import pytest

from worm_cli.launch.description import parse_launch
from worm_cli.launch.runner import LaunchRunner, plan_processes, ProcessSpec


# Waits until interrupted, then says goodbye; a stand-in for a spinning node.
SPIN = textwrap.dedent('''
    import pathlib, signal, sys, threading
    done = threading.Event()
    signal.signal(signal.SIGINT, lambda *a: done.set())
    if len(sys.argv) > 1:
        pathlib.Path(sys.argv[1]).touch()
    print('ready', flush=True)
    done.wait(60)
    print('bye', flush=True)
''')


def python(code: str, *args: str) -> tuple[str, ...]:
    return (sys.executable, '-c', code, *args)


def after(flag: Path, code: str) -> str:
    """``code`` run once ``flag`` exists: a process that acts only when a spinner is up."""
    return (f'import pathlib, time\nflag = pathlib.Path({str(flag)!r})\n'
            'deadline = time.monotonic() + 20\n'
            'while not flag.exists() and time.monotonic() < deadline:\n'
            '    time.sleep(0.01)\n' + code)


class LineStream(io.TextIOBase):
    """Text stream that queues complete lines for waiting on them with a timeout."""

    def __init__(self) -> None:
        self.lines: queue.Queue[str] = queue.Queue()
        self.seen: list[str] = []

    def write(self, text: str) -> int:
        for line in text.splitlines():
            self.lines.put(line)
        return len(text)

    def wait_for(self, wanted: str, count: int = 1, timeout: float = 20.0) -> str:
        """First line holding ``wanted`` once ``count`` such lines have arrived, in any order."""
        deadline = time.monotonic() + timeout
        while True:
            matching = [line for line in self.seen if wanted in line]
            if len(matching) >= count:
                return matching[0]
            try:
                self.seen.append(self.lines.get(timeout=max(0.0, deadline - time.monotonic())))
            except queue.Empty:
                raise AssertionError(f'{count} line(s) with {wanted!r} not in {self.seen}'
                                     ) from None


def run_in_thread(runner: LaunchRunner) -> tuple[threading.Thread, list[int]]:
    result: list[int] = []
    thread = threading.Thread(target=lambda: result.append(runner.run()), daemon=True)
    thread.start()
    return thread, result


def test_output_lines_are_prefixed_with_the_process_label() -> None:
    out, err = LineStream(), LineStream()
    specs = [ProcessSpec('talker-1', python('print("hello"); print("world")')),
             ProcessSpec('listener-2', python('import sys; print("oops", file=sys.stderr)'))]
    assert LaunchRunner(specs, out, err).run() == 0
    assert out.wait_for('[talker-1] hello') == '[talker-1] hello'
    out.wait_for('[talker-1] world')
    assert err.wait_for('[listener-2] oops') == '[listener-2] oops'
    out.wait_for('[INFO] [listener-2]: process has finished cleanly')


def test_a_failing_process_is_reported_and_the_others_keep_running(tmp_path: Path) -> None:
    # As ros2 launch: a death is reported, the rest go on; on_exit: shutdown is what stops all.
    out, err = LineStream(), LineStream()
    flag = tmp_path / 'ready'
    specs = [ProcessSpec('spin-1', python(SPIN, str(flag))),
             ProcessSpec('crash-2', python(after(flag, 'raise SystemExit(3)'))),
             ProcessSpec('after-3', python(after(flag, 'print("still here")')))]
    runner = LaunchRunner(specs, out, err, sigint_timeout=5.0)
    thread, result = run_in_thread(runner)
    err.wait_for('[ERROR] [crash-2]: process has died')
    out.wait_for('[after-3] still here')
    assert thread.is_alive() and not any('[spin-1] bye' in line for line in out.seen)
    runner._on_signal(signal.SIGINT, None)
    out.wait_for('[spin-1] bye')
    thread.join(timeout=20)
    assert result == [0]


def test_on_exit_shutdown_stops_the_rest_with_success(tmp_path: Path) -> None:
    out, err = LineStream(), LineStream()
    flag = tmp_path / 'ready'
    specs = [ProcessSpec('spin-1', python(SPIN, str(flag))),
             ProcessSpec('once-2', python(after(flag, 'print("done")')), shutdown_on_exit=True)]
    thread, result = run_in_thread(LaunchRunner(specs, out, err))
    out.wait_for('[spin-1] bye')
    thread.join(timeout=20)
    assert result == [0]


def test_sigterm_escalates_when_a_process_ignores_sigint() -> None:
    stubborn = ('import signal, time; signal.signal(signal.SIGINT, signal.SIG_IGN); '
                'print("ready", flush=True); time.sleep(60)')
    out, err = LineStream(), LineStream()
    runner = LaunchRunner([ProcessSpec('stubborn-1', python(stubborn))], out, err,
                          sigint_timeout=0.5)
    thread, result = run_in_thread(runner)
    out.wait_for('[stubborn-1] ready')
    started = time.monotonic()
    runner._on_signal(signal.SIGINT, None)
    err.wait_for('escalating to SIGTERM')
    thread.join(timeout=20)
    assert result == [0]
    assert time.monotonic() - started < 9  # 0.5 s of SIGINT grace, then SIGTERM


def test_respawn_restarts_a_process_until_shutdown() -> None:
    out, err = LineStream(), LineStream()
    specs = [ProcessSpec('flaky-1', python('print("run")'), respawn=True, respawn_delay=0.0),
             ProcessSpec('spin-2', python(SPIN))]
    runner = LaunchRunner(specs, out, err)
    thread, result = run_in_thread(runner)
    out.wait_for('[spin-2] ready')
    out.wait_for('[flaky-1] run', count=3)
    runner._on_signal(signal.SIGINT, None)  # what the SIGINT handler does in the main thread
    out.wait_for('[spin-2] bye')
    thread.join(timeout=20)
    assert result == [0]


def test_processes_that_cannot_start_fail_the_launch() -> None:
    out, err = LineStream(), LineStream()
    specs = [ProcessSpec('ghost-1', ('/nonexistent/worm-binary',))]
    assert LaunchRunner(specs, out, err).run() == 1
    err.wait_for('[ERROR] [ghost-1]: cannot start')


RUNNER_SCRIPT = textwrap.dedent('''
    import sys
    from worm_cli.launch.runner import LaunchRunner, ProcessSpec
    spin = sys.argv[1]
    specs = [ProcessSpec(f'spin-{i}', (sys.executable, '-c', spin)) for i in (1, 2)]
    sys.exit(LaunchRunner(specs, sigint_timeout=5.0).run())
''')


def test_sigint_to_the_runner_reaches_children_and_exits_zero() -> None:
    proc = subprocess.Popen([sys.executable, '-c', RUNNER_SCRIPT, SPIN], stdout=subprocess.PIPE,
                            text=True, env={**os.environ, 'PYTHONUNBUFFERED': '1'})
    assert proc.stdout is not None
    lines: queue.Queue[str] = queue.Queue()
    threading.Thread(target=lambda: [lines.put(x) for x in proc.stdout], daemon=True).start()
    ready = set()
    deadline = time.monotonic() + 20
    while len(ready) < 2:
        line = lines.get(timeout=max(0.1, deadline - time.monotonic()))
        if line.endswith('] ready\n'):
            ready.add(line.split(']')[0])
    proc.send_signal(signal.SIGINT)
    assert proc.wait(timeout=20) == 0
    rest = []
    while not lines.empty():
        rest.append(lines.get())
    assert any('[spin-1] bye' in line for line in rest)
    assert any('[spin-2] bye' in line for line in rest)


def test_plan_processes_labels_and_builds_worm_run_commands(tmp_path: Path) -> None:
    params = tmp_path / 'p.yaml'
    params.write_text('/**:\n  ros__parameters: {a: 1}\n')
    text = (f'launch:\n- node: {{pkg: worm_sim, exec: twin, name: twin, param: [{{from: '
            f'{params}}}, {{from: {tmp_path}/missing.yaml}}]}}\n'
            '- node: {pkg: worm_gait, exec: planner, exec_name: gait}\n')
    warnings: list[str] = []
    specs = plan_processes(parse_launch(text, {}), warn=warnings.append)
    assert [s.label for s in specs] == ['twin-1', 'gait-2']
    assert specs[0].argv[1:7] == ('-m', 'worm_cli', 'run', 'worm_sim', 'twin',
                                  '--ros-args')
    assert '--params-file' in specs[0].argv and str(params) in specs[0].argv
    assert not any('missing.yaml' in a for a in specs[0].argv)
    assert 'Parameter file path is not a file' in warnings[0]


def test_plan_processes_accepts_a_command_hook() -> None:
    plan = parse_launch('launch:\n- node: {pkg: p, exec: x, name: n}\n', {})
    specs = plan_processes(plan, command=lambda node: ['echo', *node.node_argv()])
    assert specs[0].argv == ('echo', '--ros-args', '-r', '__node:=n')


@pytest.mark.parametrize('code', [0, 4])
def test_the_launch_exits_zero_whatever_its_processes_returned(code: int) -> None:
    specs = [ProcessSpec('one-1', python(f'raise SystemExit({code})'))]
    assert LaunchRunner(specs, LineStream(), LineStream()).run() == 0  # as ros2 launch
