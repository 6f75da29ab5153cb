"""
``worm launch`` at its edges: failed children, ``on_exit: shutdown``, arguments, early signals.

What a launch reports and returns when a child fails or is stopped, which nodes of the shipped
files end the launch when they exit, how it treats an unknown argument and the defaults it
shows, and a SIGINT/SIGTERM to the launcher at seeded moments of its start-up.
"""

from __future__ import annotations

from pathlib import Path
import random
import re
import signal
import subprocess
import textwrap
import time

import pytest

from tests.signal_fuzz import _before_our_code
from tests.support import left_running, Proc, ProcessGroup, WORM
from worm_cli.launch import find_package_prefix, find_package_share, LaunchPlan, load_launch_file
from worm_cli.launch.substitutions import SubstitutionContext


LAUNCH_DIR = Path(__file__).resolve().parent.parent / 'src' / 'worm_bringup' / 'launch'
#: The executables each scenario cannot run without: their exit ends the launch.
NEEDED = {
    'sim.launch.yaml': {'twin', 'controller'},
    'hardware.launch.yaml': {'bus', 'controller'},
    'twin.launch.yaml': {'bus', 'controller'},
    'emulated.launch.yaml': {'virtual_bus', 'bus', 'controller'},
    'motion.launch.yaml': {'controller'},
}
#: A child's own output line, ``[label] text``; the launcher's lines are everything else.
CHILD_LINE = re.compile(r'^\[([\w.]+-\d+)\] ?(.*)$')


def plan(name: str, **arguments: str) -> LaunchPlan:
    context = SubstitutionContext(find_share=find_package_share, find_prefix=find_package_prefix)
    return load_launch_file(LAUNCH_DIR / name, arguments, context=context)


def worm(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([WORM, *args], capture_output=True, text=True, timeout=60)


@pytest.mark.parametrize('name', sorted(NEEDED))
def test_the_nodes_a_scenario_cannot_run_without_end_it(name: str) -> None:
    ending = {n.executable for n in plan(name).nodes if n.shutdown_on_exit}
    assert ending == NEEDED[name]


def test_an_unknown_argument_is_refused_with_the_closest_name() -> None:
    done = worm('launch', 'worm_bringup', 'sim.launch.yaml', 'cylces:=2')
    assert done.returncode == 2, done.stderr
    assert "unknown launch argument(s) 'cylces' (did you mean 'cycles'?)" in done.stderr
    assert ', cycles, ' in done.stderr and done.stdout == ''


def test_show_args_shows_the_files_own_defaults_not_the_included_files() -> None:
    done = worm('launch', 'worm_bringup', 'emulated.launch.yaml', '--show-args')
    assert done.returncode == 0, done.stderr
    port = done.stdout.split("'port':", 1)[1].split("'wire_timing':", 1)[0]
    assert "(default: '/tmp/worm_virtual_lx16a')" in port, port
    printed = worm('launch', 'worm_bringup', 'emulated.launch.yaml', '--print').stdout
    assert "port:='\"'\"'/tmp/worm_virtual_lx16a'" in printed


# --- a failed child: the status, and on_exit: shutdown ------------------------------------


@pytest.mark.parametrize('argument, label', [('law:=pdd', 'controller'),
                                             ('surface:=woood', 'twin')])
def test_a_needed_node_that_refuses_its_parameters_ends_the_launch_with_one(
        procs: ProcessGroup, argument: str, label: str) -> None:
    launch = procs.worm('launch', 'launch', 'worm_bringup', 'sim.launch.yaml', argument)
    assert launch.wait(timeout=60) == 1, launch.output
    assert re.search(rf'\[{label}-\d+\].*FATAL', launch.output)
    assert re.search(rf'\[ERROR\] \[{label}-\d+\]: process has died \[pid \d+, exit code 1,',
                     launch.output)
    others = {'twin', 'planner', 'controller'} - {label}
    for other in others:
        assert re.search(rf'\[INFO\] \[{other}-\d+\]: process has (finished cleanly|been '
                         r'stopped)', launch.output), other
    assert launch.output.count('process has died') == 1


ON_EXIT = textwrap.dedent('''\
    launch:
    - arg: {{name: needed, default: 'true'}}
    - executable:
        cmd: sh -c 'while [ ! -e {flag} ]; do sleep 0.05; done; echo still running; exec sleep 60'
        name: other
    - executable:
        cmd: sh -c 'touch {flag}; exit 1'
        name: needed
        on_exit: shutdown
        if: $(var needed)
    - executable:
        cmd: sh -c 'touch {flag}; exit 1'
        name: optional
        unless: $(var needed)
    ''')


def test_a_child_with_on_exit_shutdown_that_fails_ends_the_launch_at_once(
        procs: ProcessGroup, tmp_path: Path) -> None:
    path = tmp_path / 'on_exit.launch.yaml'
    path.write_text(ON_EXIT.format(flag=tmp_path / 'flag'))
    launch = procs.worm('launch', 'launch', str(path))
    launch.wait_for(r'\[ERROR\] \[needed-2\]: process has died \[pid \d+, exit code 1,')
    died = time.monotonic()
    assert launch.wait(timeout=10) == 1, launch.output
    assert time.monotonic() - died < 5.0
    assert re.search(r'\[INFO\] \[other-1\]: process has been stopped \[pid \d+, by SIGINT\]',
                     launch.output)
    assert 'user interrupted' not in launch.output


def test_without_on_exit_the_others_keep_running_and_the_failure_counts_at_the_end(
        procs: ProcessGroup, tmp_path: Path) -> None:
    path = tmp_path / 'on_exit.launch.yaml'
    path.write_text(ON_EXIT.format(flag=tmp_path / 'flag'))
    launch = procs.worm('launch', 'launch', str(path), 'needed:=false')
    launch.wait_for(r'\[ERROR\] \[optional-2\]: process has died \[pid \d+, exit code 1,')
    launch.wait_for(r'\[other-1\] still running')
    assert launch.popen.poll() is None
    launch.signal(signal.SIGINT)
    assert launch.wait(timeout=20) == 1, launch.output
    interrupted = launch.output.index('user interrupted with SIGINT')
    assert launch.output.index('[INFO] [other-1]: process has been stopped') > interrupted


# --- a signal to the launcher at any moment of its start-up --------------------------------

SEED = 7
SLICES = 5
#: A handful of (signal, moment [s]) drawn from SEED, one moment in each fifth of 0-3 s.
_RNG = random.Random(SEED)
MOMENTS = [(_RNG.choice((signal.SIGINT, signal.SIGTERM)),
            round(_RNG.uniform(3.0 * i / SLICES, 3.0 * (i + 1) / SLICES), 3))
           for i in range(SLICES)]


def caught(pid: int, sig: int) -> bool:
    """Whether process ``pid`` has a handler for ``sig`` now (its SigCgt mask in /proc)."""
    status = Path(f'/proc/{pid}/status').read_text()
    found = re.search(r'^SigCgt:\s*([0-9a-f]+)$', status, re.M)
    assert found is not None, status
    return bool(int(found.group(1), 16) >> (sig - 1) & 1)


def tracebacks(proc: Proc) -> tuple[str, dict[str, str]]:
    """The launcher's own lines, and each child's lines by label."""
    own: list[str] = []
    children: dict[str, list[str]] = {}
    for line in proc.lines:
        if m := CHILD_LINE.match(line):
            children.setdefault(m.group(1), []).append(m.group(2))
        else:
            own.append(line)
    return '\n'.join(own), {k: '\n'.join(v) for k, v in children.items()}


def test_moments_are_seeded_and_cover_both_signals() -> None:
    assert len({sig for sig, _ in MOMENTS}) == 2
    assert all(0.0 <= t <= 3.0 for _, t in MOMENTS)


@pytest.mark.parametrize('sig, delay', MOMENTS,
                         ids=[f'{signal.Signals(s).name}-{t}s' for s, t in MOMENTS])
def test_a_signal_to_the_launcher_at_any_moment_is_a_clean_stop(
        procs: ProcessGroup, tmp_path: Path, sig: int, delay: float) -> None:
    launch = procs.worm('launch', 'launch', 'worm_bringup', 'motion.launch.yaml')
    time.sleep(delay)  # the moment under test, not a synchronisation
    handled = caught(launch.popen.pid, signal.SIGTERM)
    launch.signal(sig)
    code = launch.wait(timeout=20)
    own, children = tracebacks(launch)
    if _before_our_code(own):
        pytest.skip('SIGINT in the interpreter start-up, before any line of ours')
    assert 'Traceback' not in own, launch.output
    allowed = {0} if handled or sig == signal.SIGINT else {0, -sig}
    assert code in allowed, launch.output
    for label, text in children.items():
        assert 'Traceback' not in text or _before_our_code(text), f'{label}:\n{text}'
    assert 'process has died' not in launch.output
    assert not left_running(str(tmp_path))
