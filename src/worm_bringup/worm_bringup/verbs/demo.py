"""
``worm demo``: the main job.

The whole twin on the virtual LX-16A bus, headless, for a few gait cycles; it records a bag and
prints the comparison report (hardware vs twin divergence, displacement per cycle, controller
tracking), with plots in the folder it names.
"""

from __future__ import annotations

import argparse
from datetime import datetime
import json
import os
from pathlib import Path
import re
import signal
import subprocess
import sys
import time
from typing import Any, Callable


__all__ = ['register']


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add ``worm demo``."""
    p = sub.add_parser('demo', help='the main job: the whole twin on the virtual bus, headless')
    p.add_argument('--cycles', type=int, default=3, help='gait cycles to run (default 3)')
    p.add_argument('--step', type=float, default=0.02, help='step length eta [m]')
    p.add_argument('--phase-time', type=float, default=1.0, help='each transition [s]')
    p.add_argument('--law', default='pd', choices=['pd', 'pid', 'fpid', 'smc'])
    p.add_argument('--surface', default='wood')
    p.add_argument('--gui', action='store_true', help='show the PyBullet window')
    p.add_argument('--view', action='store_true',
                   help='serve the live view on ws://127.0.0.1:PORT for Foxglove (docs/view.md)')
    p.add_argument('--view-port', type=int, default=8765, help='port of the live view')
    p.add_argument('--out', help='output folder (default out/demo-<date-time>)')
    p.add_argument('--timeout', type=float, default=60.0,
                   help='seconds to wait for the system to come up')
    p.add_argument('--check-time', type=float, default=1.0,
                   help='seconds to look for another /worm system on the domain first')
    p.set_defaults(func=run)


def _say(text: str) -> None:
    print(f'[demo] {text}', flush=True)


def _launch(args: argparse.Namespace, out: Path, env: dict[str, str]) -> subprocess.Popen[bytes]:
    argv = [sys.executable, '-m', 'worm_cli', 'launch', 'worm_bringup',
            'emulated.launch.yaml', f'port:={out / "ttyV0"}',
            'record:=true', f'bag:={out / "bag"}', f'gui:={str(args.gui).lower()}',
            f'law:={args.law}', f'surface:={args.surface}',
            f'view:={str(args.view).lower()}', f'view_port:={args.view_port}']
    log = open(out / 'launch.log', 'wb')
    _say('starting: worm ' + ' '.join(argv[3:]))
    return subprocess.Popen(argv, env=env, stdout=log, stderr=subprocess.STDOUT,
                            start_new_session=True)


class LaunchWatch:
    """The launch, followed through its log: alive while it runs and no process has died."""

    #: The launcher's line for a process that ended on its own with a failure.
    DIED = re.compile(r'^\[ERROR\] \[(?P<label>[^\]]+)\]: process has died')

    def __init__(self, proc: subprocess.Popen[bytes], log: Path) -> None:
        self.proc = proc
        self.log = log
        self.died = ''
        self._read = 0

    def alive(self) -> bool:
        """False once the launch ended or its log says a process died (``died`` names it)."""
        if self.proc.poll() is not None:
            return False
        try:
            with self.log.open('rb') as f:
                f.seek(self._read)
                new = f.read()
        except OSError:
            return True
        end = new.rfind(b'\n') + 1         # whole lines only
        self._read += end
        for line in new[:end].decode(errors='replace').splitlines():
            if found := self.DIED.match(line):
                self.died = found.group('label')
                return False
        return True

    def wait_for(self, pattern: str, timeout: float) -> str:
        """The first match's group 1 of ``pattern`` in the log within ``timeout`` s, or ''."""
        end = time.monotonic() + timeout
        while True:
            found = re.search(pattern, self.log.read_text(errors='replace'))
            if found or time.monotonic() > end or not self.alive():
                return found.group(1).strip() if found else ''
            time.sleep(0.1)

    def last_lines(self, count: int = 20) -> str:
        """The last lines of the process that died, else of the whole launch."""
        lines = self.log.read_text(errors='replace').splitlines(True)
        if self.died:
            lines = [line for line in lines if f'[{self.died}]' in line]
        return ''.join(lines[-count:])


def _interrupt(signum: int, frame: Any) -> None:
    raise KeyboardInterrupt


def _stop(proc: subprocess.Popen[bytes]) -> int:
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGINT)
        try:
            return proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
    return proc.wait()


#: Seconds between the demo's looks at the launch log and at the graph while it waits.
CHECK_PERIOD = 0.5


def _domain() -> str:
    return os.environ.get('ROS_DOMAIN_ID', '') or '0'


def _another_system(node: Any, executor: Any, seconds: float) -> str:
    """'' if no other system shows in ``seconds`` of discovery, else what shows."""
    from worm_bringup.demo_monitor import spin_until
    found: dict[str, Any] = {}

    def seen() -> bool:
        found['topics'] = node.crowded_topics(more_than=0)
        found['nodes'] = node.others_in_namespace()
        return bool(found['topics'] or found['nodes'])
    spin_until(executor, seen, seconds, lambda: True)
    if not (found.get('topics') or found.get('nodes')):
        return ''
    what = ', '.join([*found['topics'], *found['nodes']][:6])
    return f'another /worm system is running on ROS_DOMAIN_ID {_domain()} ({what})'


def _run_gait(args: argparse.Namespace, start: Callable[[], LaunchWatch], started: list[float],
              watch: list[LaunchWatch]) -> str:
    """Look for another system, launch, wait for it, run the gait; '' on success, else why."""
    from worm_bringup.demo_monitor import DemoMonitor, GaitRequest, spin_until
    from worm_common import ros
    ros.init(args=[])
    node = DemoMonitor('/worm', _say)
    executor = ros.node_executor()
    executor.add_node(node)
    try:
        other = _another_system(node, executor, args.check_time)
        if other:
            return (f'{other}; stop it, or give this demo a domain of its own: '
                    f'ROS_DOMAIN_ID={int(_domain()) + 1} worm demo ...')
        started.append(time.monotonic())
        launch = start()
        watch.append(launch)

        last: dict[str, Any] = {'look': 0.0, 'alive': True}

        def alive() -> bool:
            # Asked after every message the monitor takes (hundreds a second): the log and
            # the graph are looked at CHECK_PERIOD apart, or the demo takes the stack's CPU
            # (its joint_states fell to 43.6-46.9 Hz in the bag).
            now = time.monotonic()
            if now - last['look'] >= CHECK_PERIOD:
                last['look'] = now
                last['alive'] = launch.alive() and not node.crowded_topics(more_than=1)
            return bool(last['alive'])
        if not spin_until(executor, node.system_up, args.timeout, alive):
            return _problem(launch, node) or (f'the system did not come up in {args.timeout} s '
                                              f'(joint states: {node.counts})')
        if not spin_until(executor, node.recorder_ready, 30.0, alive):
            return _problem(launch, node) or 'the recorder never subscribed'
        _say(f'system up in {time.monotonic() - started[0]:.1f} s from the launch: bus on the '
             'virtual LX-16A bus, twin, planner, controller, recorder')
        if args.view:
            line = launch.wait_for(r'view up: (ws://\S+.*)', 10.0)
            _say(f'live view: {line}' if line else 'live view: not up yet (see launch.log)')
        # A few idle statuses in the bag before the start: the first cycle is measured whole.
        seen = node.statuses_seen()
        spin_until(executor, lambda: node.statuses_seen() >= seen + 3, 5.0, alive)
        gait = GaitRequest(args.step, args.phase_time, args.cycles)
        node.start(gait)
        _say(f'gait: {gait.cycles} cycles, step {gait.step_length * 100:g} cm, '
             f'{gait.phase_time:g} s per transition')
        budget = 3 * gait.phase_time * gait.cycles * 2 + 30
        if not spin_until(executor, lambda: node.finished(gait) or bool(node.refused()), budget,
                          alive):
            return _problem(launch, node) or 'the gait did not finish in time'
        if not node.finished(gait):
            return node.refused()
        # Let the bag take the twin's odometry a little past the last cycle's end.
        end = node.status_stamp() + 0.3
        spin_until(executor, lambda: node.odometry_after(end), 5.0, alive)
        return _problem(launch, node)
    finally:
        executor.shutdown()
        node.destroy_node()
        ros.try_shutdown()


def _problem(launch: LaunchWatch, node: Any) -> str:
    """'' while the launch runs whole and alone on the domain, else what went wrong."""
    if node.crowded:
        listed = ', '.join(f'{t} ({n} publishers)' for t, n in sorted(node.crowded.items()))
        return (f'another system joined ROS_DOMAIN_ID {_domain()} during the run: {listed}; '
                'the bag mixes both, so the comparison is NOT VALID')
    return launch_problem(launch)


def launch_problem(launch: LaunchWatch) -> str:
    """'' while the launch runs whole, else which process died or that the launch ended."""
    if launch.died:
        return f'{launch.died} died'
    if launch.proc.poll() is not None:
        return f'the launch ended (exit {launch.proc.returncode})'
    return ''


def _report(out: Path, runtime: dict[str, str]) -> dict[str, Any]:
    from worm_analysis.analysis import build_report, CompareOptions
    from worm_analysis.plots import write_plots
    from worm_analysis.report import to_dict, to_markdown
    # The robot cannot measure its odometry: the displacement is the twin's (/worm/twin/odom).
    report = build_report(str(out / 'bag'), None, CompareOptions())
    print(f'Runtime: {runtime["runtime"]} {runtime["version"]} ({runtime["rmw"]})\n')
    print(to_markdown(report), end='')
    record = {'runtime': runtime, **to_dict(report)}
    (out / 'report.json').write_text(json.dumps(record, indent=2))
    written = write_plots(report, out / 'plots')
    _say(f'{len(written)} plots in {out / "plots"}; report.json and launch.log in {out}')
    return record


def run(args: argparse.Namespace) -> int:
    """The main job."""
    if args.gui and not (os.environ.get('DISPLAY') or os.environ.get('WAYLAND_DISPLAY')):
        print('worm demo: error: --gui needs a display, and DISPLAY is unset; run without --gui '
              '(headless) or set DISPLAY', file=sys.stderr)
        return 2
    out = Path(args.out or Path('out') / datetime.now().strftime('demo-%Y%m%d-%H%M%S')).resolve()
    if (out / 'bag').exists():
        print(f'worm demo: error: {out / "bag"} exists already (a previous run); choose another '
              '--out', file=sys.stderr)
        return 2
    out.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ)
    env.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    from worm_common import ros
    # SIGTERM before ros.init() (which takes it over) must not leave the launch behind.
    signal.signal(signal.SIGTERM, _interrupt)
    runtime = ros.runtime_info()
    _say(f'runtime: {runtime["runtime"]} {runtime["version"]} ({runtime["rmw"]})')
    started: list[float] = []
    watch: list[LaunchWatch] = []
    problem: str | None
    try:
        problem = _run_gait(args, lambda: LaunchWatch(_launch(args, out, env), out / 'launch.log'),
                            started, watch)
    except (KeyboardInterrupt, ros.ExternalShutdownException):
        problem = None  # SIGINT or SIGTERM: a requested stop
    finally:
        code = _stop(watch[0].proc) if watch else None
    if not watch:
        _say(f'FAILED: {problem}' if problem else 'stopped on request before the launch')
        return 1 if problem else 0
    launch = watch[0]
    _say(f'launch stopped (exit {code}); the bag is closed')
    if problem is None:
        _say('stopped on request; no report')
        return 0
    if problem:
        whose = f"{launch.died}'s" if launch.died else 'the'
        _say(f'FAILED: {problem}; {whose} last lines in {out / "launch.log"}:')
        print(launch.last_lines(), end='')
        return 1
    report = _report(out, runtime)
    if not report['valid']:
        _say(f'FAILED: {report["problem"]}; the comparison above is not valid')
        return 1
    twin = report['twin'] or {}
    _say(f'twin kept real time: real-time factor {twin.get("real_time_factor_min", 0):.3f} at '
         f'worst, {twin.get("dropped_s", 0):.3f} s dropped')
    return 0
