"""
The signal fuzz: SIGINT or SIGTERM at a random moment to each executable and waiting verb.

Shared by tests/test_signal_fuzz.py (a bounded count in the suite) and bench/signal_soak.py
(any count). A trial starts one target in its own ROS domain (loopback only), delivers the
signal ``delay`` seconds after the start and checks what every process must do: exit within
``EXIT_LIMIT``, with 0 (a requested stop) or by the signal itself (a signal before the
handlers, still importing: 128 + signal in a shell), no traceback, a bag readable by rosbags
when one was created, the bus node's ``on_shutdown`` once it had the servos, and no process
of the trial left running.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
import os
from pathlib import Path
import random
import re
import signal
import time

from tests.support import executable, Proc, processes_marked, ros_environment


__all__ = ['EXIT_LIMIT', 'TARGETS', 'Trial', 'TrialResult', 'run_trial', 'schedule']

#: Longest time from the signal to the exit [s].
EXIT_LIMIT = 2.0
#: Latest moment of the signal after the start [s].
MAX_DELAY = 3.0

@dataclass(frozen=True)
class Target:
    """How to start one target in ``tmp`` (with ``link``, a virtual bus's pty, if it needs one)."""

    name: str
    argv: Callable[[Path, str], list[str]]
    needs_bus: bool = False
    bags: tuple[str, ...] = ()
    #: Files its children write their output to (the demo's launch log): no traceback there.
    logs: tuple[str, ...] = ()
    #: A recorder: stopped before any message, it says so and exits 1 (docs/bags.md).
    records: bool = False

def _exe(name: str, *args: str) -> Callable[[Path, str], list[str]]:
    path = executable(name)
    return lambda tmp, link: [path, *(a.format(tmp=tmp, link=link) for a in args)]

TARGETS: dict[str, Target] = {t.name: t for t in (
    Target('bus', _exe('bus', '--ros-args', '-p', 'port:={link}'), needs_bus=True),
    Target('virtual_bus', _exe('virtual_bus', '--link', '{tmp}/ttyV1')),
    Target('twin', _exe('twin')),
    Target('planner', _exe('planner')),
    Target('controller', _exe('controller')),
    Target('record', _exe('record', '--output={tmp}/record', '--all'), bags=('record',),
           records=True),
    Target('topic echo', _exe('worm', 'topic', 'echo', '/nothing', '--once')),
    Target('topic hz', _exe('worm', 'topic', 'hz', '/nothing')),
    Target('param get', _exe('worm', 'param', 'get', '/nobody', 'rate', '--timeout', '30')),
    Target('bag record', _exe('worm', 'bag', 'record', '-o', '{tmp}/bag', '/nothing'),
           bags=('bag',), records=True),
    Target('launch', _exe('worm', 'launch', 'worm_bringup', 'sim.launch.yaml')),
    Target('demo', _exe('worm', 'demo', '--out', '{tmp}/demo', '--cycles', '1'),
           bags=('demo/bag',), logs=('demo/launch.log',)),
)}

@dataclass(frozen=True)
class Trial:
    """One target, one signal, one moment."""

    target: str
    sig: int
    delay: float

    def __str__(self) -> str:
        return f'{self.target} {signal.Signals(self.sig).name} at {self.delay:.2f} s'

@dataclass
class TrialResult:
    """What a trial saw; ``problems`` is empty when every rule held."""

    trial: Trial
    code: int | None = None
    exit_time: float | None = None
    problems: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    output: str = ''

def schedule(seed: int, per_target: int, targets: list[str] | None = None) -> list[Trial]:
    """``per_target`` trials of each target: signal and moment drawn from ``seed``."""
    rng = random.Random(seed)
    return [Trial(name, rng.choice((signal.SIGINT, signal.SIGTERM)),
                  round(rng.uniform(0.0, MAX_DELAY), 3))
            for _ in range(per_target) for name in (targets or list(TARGETS))]

def _bag_problem(path: Path) -> str:
    from rosbags.highlevel import AnyReader

    from worm_dds.typestore import typestore
    try:
        with AnyReader([path], default_typestore=typestore()) as reader:
            for _ in reader.messages():
                pass
    except Exception as err:  # any failure to read is the finding
        return f'bag {path} is not readable: {type(err).__name__}: {err}'
    return ''

def _before_our_code(out: str) -> bool:
    """
    A KeyboardInterrupt raised before the start-up guard could be in place.

    Python's own start-up (site and its ``.pth`` files), or module-level imports that had not
    yet reached ``worm_common.startup``: every frame of ours in the traceback is a module body
    (``<module>``). Once the guard is in, a SIGINT during the imports ends the process by the
    signal and raises nothing, so a traceback with only module frames cannot come after it.
    """
    if 'Traceback' not in out or not out.rstrip().endswith('KeyboardInterrupt'):
        return False
    frames = re.findall(r'File "([^"]+)", line \d+, in (\S+)', out.split('Traceback', 1)[1])
    return all(name == '<module>' for path, name in frames
               if '/worm_' in path and '__editable__' not in path)


def _check(result: TrialResult, target: Target, proc: Proc, tmp: Path) -> None:
    sig, out = result.trial.sig, proc.output
    if _before_our_code(out):
        # Python's own: SIGINT before any line of ours could set a handler (docs/launch.md,
        # Signals); recorded, not counted.
        result.notes.append('SIGINT before the first line of ours (Python start-up)')
        return
    if result.code is None:
        result.problems.append(f'still running {EXIT_LIMIT} s after the signal')
    elif result.code == 1 and target.records and 'nothing recorded' in out:
        pass   # stopped before any message: said so, exit 1
    elif result.code not in (0, -sig):
        result.problems.append(f'exit code {result.code} (expected 0 or -{sig})')
    if 'Traceback' in out:
        result.problems.append('a traceback on stderr')
    for log in target.logs:
        if (tmp / log).exists() and 'Traceback' in (tmp / log).read_text(errors='replace'):
            result.problems.append(f'a traceback in {log}')
    for bag in target.bags:
        if (tmp / bag).exists() and (problem := _bag_problem(tmp / bag)):
            result.problems.append(problem)
    if target.name == 'bus' and re.search(r'bus: connected to', out) and \
            'on_shutdown' not in out.split('connected to', 1)[1]:
        result.problems.append('the bus had the servos but did not apply on_shutdown')

def run_trial(trial: Trial, domain: int, tmp: Path) -> TrialResult:
    """Run ``trial`` in ROS domain ``domain`` with ``tmp`` as its directory."""
    tmp.mkdir(parents=True, exist_ok=True)
    target = TARGETS[trial.target]
    env = ros_environment(domain, tmp)
    result, procs = TrialResult(trial), []
    link = str(tmp / 'ttyV0')
    try:
        if target.needs_bus:
            procs.append(Proc('virtual_bus', [executable('virtual_bus'), '--link', link], env))
            procs[-1].wait_for(re.escape(link), timeout=30)
        proc = Proc(trial.target, target.argv(tmp, link), env)
        procs.append(proc)
        time.sleep(trial.delay)  # the moment under test, not a synchronisation
        proc.signal(trial.sig)
        signalled = time.monotonic()
        try:
            result.code = proc.popen.wait(timeout=EXIT_LIMIT)
            result.exit_time = time.monotonic() - signalled
        except Exception:  # subprocess.TimeoutExpired: reported by _check
            result.code = None
        proc.stop()
        result.output = proc.output
        _check(result, target, proc, tmp)
    finally:
        for p in reversed(procs):
            p.stop()
    left = _left_running(str(tmp))
    if left:
        result.problems.append(f'left running: {left}')
    return result

def _left_running(base: str, grace: float = 5.0) -> list[str]:
    """Processes of the trial still alive after ``grace`` s; they are killed."""
    deadline = time.monotonic() + grace
    while (left := processes_marked(base)) and time.monotonic() < deadline:
        time.sleep(0.1)  # a bounded poll: stopped processes may still be exiting
    for pid, _cmd in left:
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    return [cmd for _pid, cmd in left]

