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
    calib = sub.add_parser('calibrate', help='fit twin parameters to a bag (not available yet)')
    calib.add_argument('bag')
    calib.add_argument('--out', default='params.yaml')
    calib.set_defaults(func=_calibrate)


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


def record_with(source: MessageSource, args: argparse.Namespace) -> int:
    """Record from ``source`` until SIGINT/SIGTERM; the bag is closed cleanly either way."""
    out = args.output or datetime.now().strftime('rosbag2_%Y_%m_%d-%H_%M_%S')
    recorder = BagRecorder(out, args.storage, flush_period=args.flush_period,
                           fsync=args.fsync).open()
    session = RecordSession(recorder, source, tuple(args.topics), args.all)
    stop = threading.Event()
    print(f'recording to {out} ({args.storage}); Ctrl-C to stop', file=sys.stderr)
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
    return record_with(factory(args), args)


def _calibrate(args: argparse.Namespace) -> int:
    print('worm bag calibrate is not available yet: it needs the simulator package; '
          'see docs/bags.md', file=sys.stderr)
    return 2
