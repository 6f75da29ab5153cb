"""
The ``worm`` command: one front door, extended by each package through entry points.

A package adds a verb with an entry point in the group ``worm.verbs`` whose value is a function
``register(subparsers) -> None``; it adds its sub-parser and sets ``func`` (a callable taking the
parsed arguments and returning an exit code) with ``set_defaults``.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Sequence
from importlib.metadata import entry_points
import logging
import sys

from worm_cli.errors import WormError
from worm_common.startup import restore_keyboard_interrupt


__all__ = ['main', 'build_parser']

VERB_GROUP = 'worm.verbs'


def build_parser() -> argparse.ArgumentParser:
    """Parser with every installed verb registered."""
    parser = argparse.ArgumentParser(
        prog='worm', description='Worm robot tools: nodes, topics, launch, bus, sim, gait, bags.')
    parser.add_argument('--version', action=_VersionAction,
                        help='the version, the runtime and the RMW, then exit')
    parser.add_argument('--log-level', default='info',
                        choices=['debug', 'info', 'warning', 'error'],
                        help='log level of the command itself')
    sub = parser.add_subparsers(dest='verb', metavar='VERB')
    for ep in sorted(entry_points(group=VERB_GROUP), key=lambda e: e.name):
        try:
            register: Callable[[argparse._SubParsersAction], None] = ep.load()  # type: ignore[type-arg]
        except Exception as err:  # a broken verb must not take the others down
            _broken_verb(sub, ep.name, ep.value, err)
            continue
        register(sub)
    return parser


class _VersionAction(argparse.Action):
    """``--version``: loads the runtime only when asked (the line names it)."""

    def __init__(self, option_strings: Sequence[str], dest: str, **kwargs: object) -> None:
        super().__init__(option_strings, dest, nargs=0, default=argparse.SUPPRESS,
                         help=str(kwargs.get('help', '')))

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace,
                 values: object, option_string: str | None = None) -> None:
        from worm_cli.verbs.doctor import version_line
        try:
            print(version_line())
        except WormError as err:
            parser.exit(1, f'worm: {err}\n')
        parser.exit(0)


def _broken_verb(sub: argparse._SubParsersAction, name: str, target: str,  # type: ignore[type-arg]
                 err: Exception) -> None:
    message = f'the {name!r} verb ({target}) failed to load: {type(err).__name__}: {err}'

    def fail(_args: argparse.Namespace) -> int:
        print(f'worm {name}: error: {message}', file=sys.stderr)
        return 1

    parser = sub.add_parser(name, help=f'(unavailable: {type(err).__name__})', add_help=False)
    parser.set_defaults(func=fail, accepts_extra=True)


def stopped_by_signal(err: BaseException) -> bool:
    """True if ``err`` only tells that SIGINT/SIGTERM shut the ROS context down meanwhile."""
    ros = sys.modules.get('worm_common.ros')
    if ros is None:
        return False
    if isinstance(err, ros.ExternalShutdownException):
        return True
    if ros.BACKEND != 'dds':
        # rclpy's handlers shut the context down on SIGINT/SIGTERM: an error that says the
        # context is gone (NotInitializedException, or an RCLError 'context is not valid' from
        # building a node), raised while it is gone, is that stop. Any other error is shown.
        gone = type(err).__name__ == 'NotInitializedException' or 'context' in str(err)
        return gone and not ros.ok()
    from worm_dds.context import signal_received
    return signal_received() is not None


def main(argv: Sequence[str] | None = None) -> int:
    """
    Run ``worm`` with ``argv`` (default: ``sys.argv[1:]``) and return the exit code.

    SIGINT and SIGTERM are requested stops: 0, without a traceback, at any moment (an error
    raised because the signal shut the context down while a node was being built included).
    """
    parser = build_parser()
    restore_keyboard_interrupt()  # the verbs are loaded: SIGINT raises KeyboardInterrupt again
    args, extra = parser.parse_known_args(argv)
    logging.basicConfig(level=args.log_level.upper(),
                        format='[%(levelname)s] [%(name)s] %(message)s')
    func = getattr(args, 'func', None)
    if func is None:
        parser.print_help()
        return 2
    if extra and not getattr(args, 'accepts_extra', False):
        parser.error(f'unrecognised arguments: {" ".join(extra)}')
    args.extra = extra
    try:
        return int(func(args) or 0)
    except KeyboardInterrupt:
        return 0
    except WormError as err:
        if stopped_by_signal(err):
            return 0
        print(f'worm {args.verb}: error: {err}', file=sys.stderr)
        return int(getattr(err, 'exit_code', 1))
    except Exception as err:
        if stopped_by_signal(err):
            return 0
        raise


if __name__ == '__main__':
    sys.exit(main())
