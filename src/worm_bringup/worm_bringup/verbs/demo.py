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
import signal
import subprocess
import sys
import time
from typing import Any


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
    p.add_argument('--out', help='output folder (default out/demo-<date-time>)')
    p.add_argument('--timeout', type=float, default=60.0,
                   help='seconds to wait for the system to come up')
    p.set_defaults(func=run)


def _say(text: str) -> None:
    print(f'[demo] {text}', flush=True)


def _launch(args: argparse.Namespace, out: Path, env: dict[str, str]) -> subprocess.Popen[bytes]:
    argv = [sys.executable, '-m', 'worm_cli', 'launch', 'worm_bringup',
            'emulated.launch.yaml', f'port:={out / "ttyV0"}',
            'record:=true', f'bag:={out / "bag"}', f'gui:={str(args.gui).lower()}',
            f'law:={args.law}', f'surface:={args.surface}']
    log = open(out / 'launch.log', 'wb')
    _say('starting: worm ' + ' '.join(argv[3:]))
    return subprocess.Popen(argv, env=env, stdout=log, stderr=subprocess.STDOUT,
                            start_new_session=True)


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


def _run_gait(args: argparse.Namespace, launch: subprocess.Popen[bytes], started: float) -> str:
    """Wait for the system, run the gait; '' on success, else what went wrong."""
    from worm_bringup.demo_monitor import DemoMonitor, GaitRequest, spin_until
    from worm_common import ros
    ros.init(args=[])
    node = DemoMonitor('/worm', _say)
    executor = ros.node_executor()
    executor.add_node(node)
    alive = lambda: launch.poll() is None  # noqa: E731
    try:
        if not spin_until(executor, node.system_up, args.timeout, alive):
            return f'the system did not come up in {args.timeout} s (joint states: {node.counts})'
        if not spin_until(executor, node.recorder_ready, 30.0, alive):
            return 'the recorder never subscribed'
        _say(f'system up in {time.monotonic() - started:.1f} s from the launch: bus on the '
             'virtual LX-16A bus, twin, planner, controller, recorder')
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
            return 'the gait did not finish in time'
        if not node.finished(gait):
            return node.refused()
        # Let the bag take the twin's odometry a little past the last cycle's end.
        end = node.status_stamp() + 0.3
        spin_until(executor, lambda: node.odometry_after(end), 5.0, alive)
        return ''
    finally:
        executor.shutdown()
        node.destroy_node()
        ros.try_shutdown()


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
    started = time.monotonic()
    launch = _launch(args, out, env)
    problem: str | None
    try:
        problem = _run_gait(args, launch, started)
    except (KeyboardInterrupt, ros.ExternalShutdownException):
        problem = None  # SIGINT or SIGTERM: a requested stop
    finally:
        code = _stop(launch)
    _say(f'launch stopped (exit {code}); the bag is closed')
    if problem is None:
        _say('stopped on request; no report')
        return 0
    if problem:
        _say(f'FAILED: {problem}; the last lines of {out / "launch.log"}:')
        print(''.join((out / 'launch.log').read_text(errors='replace').splitlines(True)[-30:]))
        return 1
    report = _report(out, runtime)
    if not report['valid']:
        _say(f'FAILED: {report["problem"]}; the comparison above is not valid')
        return 1
    twin = report['twin'] or {}
    _say(f'twin kept real time: real-time factor {twin.get("real_time_factor_min", 0):.3f} at '
         f'worst, {twin.get("dropped_s", 0):.3f} s dropped')
    return 0
