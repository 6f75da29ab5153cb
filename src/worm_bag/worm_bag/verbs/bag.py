"""
``worm bag record | compare | calibrate``.

``record`` takes its messages from a MessageSource made by the first entry point of the group
``worm_bag.sources`` (``name = module:factory``, ``factory(args) -> MessageSource``); the
runtime package provides it. Without one, ``record`` says that it needs the runtime.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from datetime import datetime
from importlib.metadata import entry_points
import json
import signal
import sys
import threading
from typing import Any

from worm_bag.analysis import build_report, CompareOptions
from worm_bag.recorder import BagRecorder
from worm_bag.report import to_dict, to_markdown
from worm_bag.source import MessageSource, RecordSession, run_record


__all__ = ['register', 'SOURCE_GROUP']

SOURCE_GROUP = 'worm_bag.sources'


def register(subparsers: Any) -> None:
    """Add ``bag`` and its sub-commands to the ``worm`` parser."""
    parser = subparsers.add_parser('bag', help='record and compare rosbag2 bags without ROS')
    sub = parser.add_subparsers(dest='bag_command', metavar='COMMAND', required=True)
    _add_record(sub)
    _add_compare(sub)
    _add_calibrate(sub)


def _add_record(sub: Any) -> None:
    p = sub.add_parser('record', help='record topics into a rosbag2 bag (Jazzy format)')
    p.add_argument('topics', nargs='*', metavar='TOPIC', help='topics to record')
    p.add_argument('--all', '-a', action='store_true', help='record every topic')
    p.add_argument('-o', '--output', help='bag directory (default rosbag2_<date-time>)')
    p.add_argument('-s', '--storage', choices=['mcap', 'sqlite3'], default='mcap')
    p.add_argument('--flush-period', type=float, default=1.0,
                   help='seconds between flushes: what a SIGKILL may lose at most')
    p.add_argument('--fsync', action='store_true', help='fsync every flush (power-loss safe)')
    p.set_defaults(func=_record)


def _add_compare(sub: Any) -> None:
    p = sub.add_parser('compare', help='compare joint states, displacement and tracking')
    p.add_argument('bag', help='bag directory')
    p.add_argument('bag2', nargs='?', help='second run: compare the same topic in both')
    p.add_argument('--a', dest='topic_a', help='joint states a (default /worm/joint_states)')
    p.add_argument('--b', dest='topic_b',
                   help='joint states b (default /worm/twin/joint_states, or --a with BAG2)')
    p.add_argument('--odom', default='/worm/odom')
    p.add_argument('--gait-status', default='/worm/gait/status')
    p.add_argument('--controller-state', default='/worm/controller/state')
    p.add_argument('--max-lag', type=float, default=1.0, help='lag search range ± [s]')
    p.add_argument('--json', action='store_true', help='print JSON instead of Markdown')
    p.add_argument('--plots', metavar='DIR', help='write PNG figures into DIR')
    p.set_defaults(func=_compare)


def _compare(args: argparse.Namespace) -> int:
    options = CompareOptions(args.topic_a, args.topic_b, args.odom, args.gait_status,
                             args.controller_state, args.max_lag)
    report = build_report(args.bag, args.bag2, options)
    if args.json:
        print(json.dumps(to_dict(report), indent=2))
    else:
        print(to_markdown(report), end='')
    if args.plots:
        from worm_bag.plots import write_plots

        for path in write_plots(report, args.plots):
            print(f'wrote {path}', file=sys.stderr)
    return 0


def find_source_factory() -> Callable[[argparse.Namespace], MessageSource] | None:
    """The first installed ``worm_bag.sources`` factory, or None."""
    for ep in sorted(entry_points(group=SOURCE_GROUP), key=lambda e: e.name):
        factory: Callable[[argparse.Namespace], MessageSource] = ep.load()
        return factory
    return None


@contextmanager
def stop_on_signals(stop: threading.Event) -> Iterator[None]:
    """Set ``stop`` on SIGINT and SIGTERM while inside; restore the old handlers after."""
    def handler(signum: int, frame: object) -> None:
        stop.set()

    old = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)


def open_recorder(args: argparse.Namespace) -> BagRecorder:
    """The bag of ``args`` created (an existing output directory is refused here)."""
    out = args.output or datetime.now().strftime('rosbag2_%Y_%m_%d-%H_%M_%S')
    return BagRecorder(out, args.storage, flush_period=args.flush_period,
                       fsync=args.fsync).open()


def record_with(source: MessageSource, args: argparse.Namespace,
                recorder: BagRecorder | None = None, stop: threading.Event | None = None) -> int:
    """Record from ``source`` until SIGINT/SIGTERM; the bag is closed cleanly either way."""
    recorder = open_recorder(args) if recorder is None else recorder
    session = RecordSession(recorder, source, tuple(args.topics), args.all)
    stop = threading.Event() if stop is None else stop
    print(f'recording to {recorder.path} ({args.storage}); Ctrl-C to stop', file=sys.stderr)
    if session.waiting_for():
        print('waiting for: ' + ', '.join(session.waiting_for()), file=sys.stderr)
    with stop_on_signals(stop):
        run_record(session, stop, progress=sys.stderr)
    return 0


def _record(args: argparse.Namespace) -> int:
    if not args.topics and not args.all:
        print('worm bag record: name topics or use --all', file=sys.stderr)
        return 2
    factory = find_source_factory()
    if factory is None:
        print('worm bag record needs the ROS runtime (worm_common.ros), which provides the '
              f'subscription source ({SOURCE_GROUP} entry point); none is installed yet',
              file=sys.stderr)
        return 2
    stop = threading.Event()
    with stop_on_signals(stop):  # from here on a signal asks to stop: the bag gets closed
        # The bag first: an existing output directory is refused before the DDS set-up.
        recorder = open_recorder(args)
        try:
            source = None if stop.is_set() else factory(args)
        except BaseException:
            recorder.close()
            raise
        if source is None:
            recorder.close()
            return 0
        return record_with(source, args, recorder, stop)


def _add_calibrate(sub: Any) -> None:
    p = sub.add_parser('calibrate', help='fit the twin (servo response, friction) to a run')
    p.add_argument('bag', help='bag directory with joint commands and joint states')
    p.add_argument('--out', default='params.yaml', help='twin params YAML to write')
    p.add_argument('--commands', default='/worm/joint_commands')
    p.add_argument('--states', default='/worm/joint_states')
    p.add_argument('--odom', default='/worm/odom',
                   help="the robot's own odometry (fits friction when present); '' for none")
    p.add_argument('--start', type=float,
                   help='window start [s after the first command] (default: 0.2 s before the '
                        'commands first move)')
    p.add_argument('--duration', type=float, default=4.0, help='window length [s]')
    p.add_argument('--rate', type=float, default=250.0, help='physics rate of the fit [Hz]')
    p.add_argument('--iterations', type=int, default=100, help='solver iterations of the fit')
    p.add_argument('--twin-rate', type=float,
                   help="the twin's physics rate [Hz] for the friction stage and the twin rows "
                        "(default: the twin node's)")
    p.add_argument('--twin-iterations', type=int, help="the twin's solver iterations")
    p.add_argument('--surface', default='wood',
                   help='ground mu to start from: a Table 6.2 preset or a number')
    p.add_argument('--no-friction', action='store_true', help='never fit friction')
    p.add_argument('--max-evaluations', type=int, default=80,
                   help='replays the least-squares stage may use')
    p.set_defaults(func=_calibrate)


def _calibrate(args: argparse.Namespace) -> int:
    from worm_bag.calibrate import calibrate, FitOptions
    from worm_bag.calibrate_data import load_calibration_data, WindowOptions
    from worm_bag.calibrate_report import to_markdown, write_params
    from worm_bag.calibrate_sim import ReplaySettings
    from worm_sim.config import TwinConfig

    window = WindowOptions(args.commands, args.states, args.odom, args.start, args.duration)
    try:
        surface: str | float = float(args.surface)
    except ValueError:
        surface = args.surface
    twin = TwinConfig()
    options = FitOptions(replay=ReplaySettings(args.rate, args.iterations),
                         twin=ReplaySettings(args.twin_rate or twin.physics_rate,
                                             args.twin_iterations or twin.solver_iterations),
                         surface=surface, fit_friction=not args.no_friction,
                         max_evaluations=args.max_evaluations)
    result = calibrate(load_calibration_data(args.bag, window), options)
    print(to_markdown(result), end='')
    if not result.success:
        print(f'worm bag calibrate: {args.out} not written: {result.reason}', file=sys.stderr)
        return 1
    print(f'wrote {write_params(result, args.out)}', file=sys.stderr)
    return 0
