"""
``worm launch <package> <file> [name:=value …]`` or ``worm launch <path> [name:=value …]``.

Reads a ROS 2 YAML launch file, starts each node with ``worm run`` and supervises them (see
:mod:`worm_cli.launch.runner`). The file is looked up in the package's share directory
(``launch/<file>`` first, then anywhere below it), found as ``$(find-pkg-share)`` finds it.
Exit status: 0 when every process finished or was stopped, 1 when one failed, 2 for an
argument the file does not declare.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
import difflib
import os
from pathlib import Path
import shlex
import sys

from worm_cli.errors import LaunchError, UsageError
from worm_cli.launch.description import LaunchPlan, load_launch_file
from worm_cli.launch.packages import find_package_prefix, find_package_share
from worm_cli.launch.runner import LaunchRunner, plan_processes
from worm_cli.launch.substitutions import SubstitutionContext


__all__ = ['register', 'resolve_launch_file', 'split_launch_arguments', 'check_arguments']


def resolve_launch_file(package: str, file_name: str) -> Path:
    """Path of launch file ``file_name`` of ``package``; raise LaunchError if not exactly one."""
    share = find_package_share(package)
    for candidate in (share / 'launch' / file_name, share / file_name):
        if candidate.is_file():
            return candidate
    found = sorted(p for p in share.rglob(Path(file_name).name) if p.is_file())
    if len(found) == 1:
        return found[0]
    if not found:
        raise LaunchError(f"file '{file_name}' was not found in the share directory of package "
                          f"'{package}' [{share}]")
    raise LaunchError(f"file '{file_name}' is ambiguous in package '{package}': "
                      f'{[str(p) for p in found]}')


def split_launch_arguments(words: list[str]) -> dict[str, str]:
    """``name:=value`` words as a dict; raise LaunchError for anything else."""
    result = {}
    for word in words:
        name, sep, value = word.partition(':=')
        if not sep or not name:
            raise LaunchError(f"malformed launch argument '{word}', expected 'name:=value'")
        result[name] = value
    return result


def _target(words: list[str]) -> tuple[Path, list[str]]:
    if not words:
        raise LaunchError('give a package and a launch file, or a launch file path')
    first = Path(words[0])
    if first.is_file() and (len(words) == 1 or ':=' in words[1]):
        return first, words[1:]
    if len(words) < 2:
        raise LaunchError(f"'{words[0]}' is not a launch file; give <package> <file>")
    return resolve_launch_file(words[0], words[1]), words[2:]


def check_arguments(path: Path, plan: LaunchPlan) -> None:
    """Raise UsageError for arguments that no ``arg`` of the file (or its includes) declares."""
    if not plan.undeclared:
        return
    known = [a.name for a in plan.arguments]
    lines = []
    for name in plan.undeclared:
        close = difflib.get_close_matches(name, known, n=1)
        lines.append(f"'{name}'" + (f" (did you mean '{close[0]}'?)" if close else ''))
    raise UsageError(f'{path}: unknown launch argument(s) {", ".join(lines)}; the file '
                     f'declares: {", ".join(known) or "none"}')


def _write_out(show: Callable[[], None]) -> int:
    """Run ``show`` (it prints); a reader that went away (``| head``) ends it quietly."""
    try:
        show()
        sys.stdout.flush()
    except BrokenPipeError:
        # Python's own flush at exit would fail again: point stdout at /dev/null.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    return 0


def _show_arguments(plan: LaunchPlan) -> None:
    print("Arguments (pass arguments as '<name>:=<value>'):")
    for arg in plan.arguments:
        print(f"\n    '{arg.name}':\n        {arg.description or 'no description given'}")
        if arg.choices:
            print(f'        Valid choices are: {list(arg.choices)}')
        print(f"        (default: '{arg.default}')" if arg.default is not None else '')


def _run(args: argparse.Namespace) -> int:
    path, words = _target([*args.target, *args.extra])
    arguments = split_launch_arguments(words)
    context = SubstitutionContext(environ=dict(os.environ), find_share=find_package_share,
                                  find_prefix=find_package_prefix)
    plan = load_launch_file(path, arguments, context=context)
    check_arguments(path, plan)
    if args.show_args:
        return _write_out(lambda: _show_arguments(plan))
    specs = plan_processes(plan, warn=lambda msg: print(msg, file=sys.stderr))
    if args.print:
        return _write_out(lambda: print(''.join(f'{s.label}: {shlex.join(s.argv)}\n'
                                                for s in specs), end=''))
    if not specs:
        print(f'{path}: no nodes to launch', file=sys.stderr)
        return 0
    return LaunchRunner(specs, sigint_timeout=args.sigint_timeout,
                        ignore_signals_after=True).run()


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add the ``launch`` verb."""
    parser = subparsers.add_parser(
        'launch', help='run a ROS 2 YAML launch file (like ros2 launch)',
        description='Start the nodes of a YAML launch file: worm launch <package> <file> '
                    '[name:=value ...] or worm launch <path> [name:=value ...].')
    parser.add_argument('target', nargs='+', help='package and file, or a path, then arguments')
    parser.add_argument('-s', '--show-args', action='store_true',
                        help='show the arguments the launch file declares and exit')
    parser.add_argument('-p', '--print', action='store_true',
                        help='print the command of each process instead of running it')
    parser.add_argument('--sigint-timeout', type=float, default=5.0,
                        help='seconds to wait after SIGINT before SIGTERM (default 5)')
    parser.set_defaults(func=_run, accepts_extra=True)
