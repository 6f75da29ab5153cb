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
    # Unlike ros2 launch, the launch then exits 1: a process failed.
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
    assert result == [1]
    assert runner.failed == ['crash-2']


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


def test_plan_processes_labels_and_runs_each_nodes_executable_directly(tmp_path: Path) -> None:
    params = tmp_path / 'p.yaml'
    params.write_text('/**:\n  ros__parameters: {a: 1}\n')
    text = (f'launch:\n- node: {{pkg: worm_sim, exec: twin, name: twin, param: [{{from: '
            f'{params}}}, {{from: {tmp_path}/missing.yaml}}]}}\n'
            '- node: {pkg: worm_gait, exec: planner, exec_name: gait}\n')
    warnings: list[str] = []
    specs = plan_processes(parse_launch(text, {}), warn=warnings.append)
    assert [s.label for s in specs] == ['twin-1', 'gait-2']
    # The console script's entry point in this interpreter, guarded: no worm run in between.
    assert specs[0].argv[:2] == (sys.executable, '-c')
    assert "import_module('worm_sim.entry_points')" in specs[0].argv[2]
    assert specs[0].argv[3] == '--ros-args'
    assert "sys.argv[0] = 'planner'" in specs[1].argv[2]
    assert '--params-file' in specs[0].argv and str(params) in specs[0].argv
    assert not any('missing.yaml' in a for a in specs[0].argv)
    assert 'Parameter file path is not a file' in warnings[0]


def test_a_node_whose_executable_is_not_here_is_left_to_worm_run() -> None:
    plan = parse_launch('launch:\n- node: {pkg: worm_sim, exec: nope}\n', {})
    assert plan_processes(plan)[0].argv[1:6] == ('-m', 'worm_cli', 'run', 'worm_sim', 'nope')


def test_plan_processes_accepts_a_command_hook() -> None:
    plan = parse_launch('launch:\n- node: {pkg: p, exec: x, name: n}\n', {})
    specs = plan_processes(plan, command=lambda node: ['echo', *node.node_argv()])
    assert specs[0].argv == ('echo', '--ros-args', '-r', '__node:=n')


@pytest.mark.parametrize('code, status', [(0, 0), (4, 1)])
def test_the_launch_exits_one_when_a_process_failed(code: int, status: int) -> None:
    # ros2 launch returns 0 either way (docs/launch.md).
    specs = [ProcessSpec('one-1', python(f'raise SystemExit({code})'))]
    assert LaunchRunner(specs, LineStream(), LineStream()).run() == status


def test_processes_ended_by_the_runners_own_signal_are_stopped_not_dead() -> None:
    # sleep dies by SIGINT (no handler), as a node does that is still importing its modules.
    out, err = LineStream(), LineStream()
    specs = [ProcessSpec('sleep-1', ('sleep', '30')), ProcessSpec('spin-2', python(SPIN))]
    runner = LaunchRunner(specs, out, err)
    thread, result = run_in_thread(runner)
    out.wait_for('[spin-2] ready')
    runner._on_signal(signal.SIGINT, None)
    thread.join(timeout=20)
    assert result == [0]
    assert out.wait_for('[INFO] [sleep-1]: process has been stopped').endswith(', by SIGINT]')
    out.wait_for('[INFO] [spin-2]: process has finished cleanly')
    assert not [line for line in err.seen + list(err.lines.queue) if 'died' in line]


def test_a_process_ending_otherwise_while_the_runner_stops_it_is_a_failure() -> None:
    # SIGINT answered with exit 3: a failure, even while stopping; named with its exit code.
    exits_3 = ('import os, signal, threading; done = threading.Event()\n'
               'signal.signal(signal.SIGINT, lambda *a: os._exit(3))\n'
               'print("ready", flush=True); done.wait(60)')
    out, err = LineStream(), LineStream()
    runner = LaunchRunner([ProcessSpec('bad-1', python(exits_3))], out, err)
    thread, result = run_in_thread(runner)
    out.wait_for('[bad-1] ready')
    runner._on_signal(signal.SIGINT, None)
    thread.join(timeout=20)
    assert result == [1]
    assert 'exit code 3,' in err.wait_for('[ERROR] [bad-1]: process has died')


def test_a_process_killed_by_a_signal_on_its_own_is_a_failure_naming_the_signal() -> None:
    specs = [ProcessSpec('kill-1', python('import os; os.kill(os.getpid(), 9)'))]
    err = LineStream()
    assert LaunchRunner(specs, LineStream(), err).run() == 1
    assert 'exit code -9, killed by SIGKILL' in err.wait_for('[ERROR] [kill-1]: process has died')


def test_on_exit_shutdown_after_a_failure_ends_the_launch_with_one(tmp_path: Path) -> None:
    out, err = LineStream(), LineStream()
    flag = tmp_path / 'ready'
    specs = [ProcessSpec('spin-1', python(SPIN, str(flag))),
             ProcessSpec('needed-2', python(after(flag, 'raise SystemExit(1)')),
                         shutdown_on_exit=True)]
    thread, result = run_in_thread(LaunchRunner(specs, out, err))
    out.wait_for('[spin-1] bye')
    thread.join(timeout=20)
    assert result == [1]
    out.wait_for('[INFO] [launch]: needed-2 has on_exit: shutdown; stopping the others')


def test_executables_run_in_their_cwd_and_are_labelled_by_name(tmp_path: Path) -> None:
    text = (f'launch:\n- executable: {{cmd: pwd, cwd: {tmp_path}, name: where}}\n'
            '- executable: {cmd: /bin/true}\n')
    specs = plan_processes(parse_launch(text, {}))
    assert [(s.label, s.argv) for s in specs] == [('where-1', ('pwd',)),
                                                  ('true-2', ('/bin/true',))]
    out = LineStream()
    assert LaunchRunner(specs, out, LineStream()).run() == 0
    out.wait_for(f'[where-1] {tmp_path}')


def test_relative_parameter_files_are_the_current_directorys(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    (tmp_path / 'cfg').mkdir()
    (tmp_path / 'cfg' / 'p.yaml').write_text('/**:\n  ros__parameters: {a: 1}\n')
    monkeypatch.chdir(tmp_path)
    text = 'launch:\n- node: {pkg: p, exec: x, param: [{from: cfg/p.yaml}, {from: cfg/no.yaml}]}\n'
    warnings: list[str] = []
    spec, = plan_processes(parse_launch(text, {}), warn=warnings.append)
    assert '--params-file' in spec.argv and str(tmp_path / 'cfg' / 'p.yaml') in spec.argv
    assert warnings == [f'[WARNING] [x-1]: Parameter file path is not a file: cfg/no.yaml '
                        f'({tmp_path / "cfg" / "no.yaml"})']


MASK = python('import signal as s\nprint(s.SIGINT in s.pthread_sigmask(s.SIG_BLOCK, []))')


@pytest.mark.parametrize('hold', [True, False])
def test_a_child_that_releases_sigint_starts_with_it_held(hold: bool) -> None:
    out = LineStream()
    assert LaunchRunner([ProcessSpec('mask-1', MASK, hold_sigint=hold)], out, LineStream()
                        ).run() == 0
    assert out.wait_for('[mask-1] ') == f'[mask-1] {hold}'
    # The launcher's own mask is back as it was.
    assert signal.SIGINT not in signal.pthread_sigmask(signal.SIG_BLOCK, [])


def test_plan_processes_holds_sigint_only_for_our_guarded_commands() -> None:
    text = ('launch:\n- node: {pkg: worm_sim, exec: twin}\n- node: {pkg: worm_sim, exec: nope}\n'
            '- executable: {cmd: sleep 1}\n')
    specs = plan_processes(parse_launch(text, {}))
    assert [s.hold_sigint for s in specs] == [True, True, False]


@pytest.mark.parametrize('delay', [0.0, 0.002, 0.01, 0.03])
def test_a_sigint_during_pythons_own_start_up_ends_a_guarded_child_by_the_signal(
        delay: float) -> None:
    """
    Without the hold, a SIGINT while site imports is a KeyboardInterrupt there.

    ``Fatal Python error: init_import_site``, exit 1: seen in CI at 0.69 s into a launch.
    """
    from worm_cli.verbs.run import exec_command, Executable
    argv = exec_command(Executable('sleeper', entry_point='time:sleep'), [])
    argv[2] = argv[2].replace('sys.exit(func())', 'func(30)')
    old = signal.pthread_sigmask(signal.SIG_BLOCK, [signal.SIGINT])
    try:
        proc = subprocess.Popen(argv, stderr=subprocess.PIPE, text=True)
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)
    time.sleep(delay)   # the moment of the signal, not a synchronisation
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=20)
    assert proc.returncode == -signal.SIGINT, err
    assert err == ''
