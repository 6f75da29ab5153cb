"""
``worm bag record``, and the bag commands other packages add (``worm bag compare | calibrate``).

``record`` takes its messages from a MessageSource made by the first entry point of the group
``worm_bag.sources`` (``name = module:factory``, ``factory(args) -> MessageSource``); the
runtime package provides it. Without one, ``record`` says that it needs the runtime.

A package adds a command with an entry point in the group ``worm_bag.commands`` whose value is
``add(subparsers) -> None`` (worm_analysis adds compare and calibrate); a command that cannot
load is left out with a warning, so recording never depends on it.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from datetime import datetime
from importlib.metadata import entry_points
import signal
import sys
import threading
from typing import Any

from worm_bag.recorder import BagRecorder
from worm_bag.source import MessageSource, RecordSession, run_record


__all__ = ['COMMAND_GROUP', 'register', 'SOURCE_GROUP']

SOURCE_GROUP = 'worm_bag.sources'
COMMAND_GROUP = 'worm_bag.commands'


def register(subparsers: Any) -> None:
    """Add ``bag`` and its sub-commands to the ``worm`` parser."""
    parser = subparsers.add_parser('bag', help='record (and compare) rosbag2 bags without ROS')
    sub = parser.add_subparsers(dest='bag_command', metavar='COMMAND', required=True)
    _add_record(sub)
    for ep in sorted(entry_points(group=COMMAND_GROUP), key=lambda e: e.name):
        try:
            add: Callable[[Any], None] = ep.load()
        except Exception as err:  # a broken analysis install must not take recording down
            print(f'worm bag: {ep.name} left out: {ep.value} does not load ({err})',
                  file=sys.stderr)
            continue
        add(sub)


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
        stats = run_record(session, stop, progress=sys.stderr)
    if stats.total == 0:
        return _nothing_recorded(recorder, session.waiting_for())
    return 0


def _nothing_recorded(recorder: BagRecorder, waiting_for: Sequence[str] = ()) -> int:
    """Say that the bag holds no message (and what never appeared); the exit status, 1."""
    why = (f'no publisher of {", ".join(waiting_for)} appeared' if waiting_for
           else 'no message arrived')
    print(f'worm bag record: nothing recorded: {why}; {recorder.path} is an empty bag',
          file=sys.stderr)
    return 1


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
        if source is None:     # stopped before the first subscription
            recorder.close()
            return _nothing_recorded(recorder, args.topics)
        return record_with(source, args, recorder, stop)
