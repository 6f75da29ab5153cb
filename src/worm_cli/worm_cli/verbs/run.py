"""
``worm run <package> <executable> [args…]``: start a node's executable, like ``ros2 run``.

The executable is a ``console_scripts`` entry point of the package's distribution (its name
normalised, so ``worm_driver`` and ``worm-driver`` both work), else an executable file
``<prefix>/lib/<package>/<executable>`` (colcon's layout). The process is replaced with
``os.execv`` so signals reach the node directly; everything after the executable,
``--ros-args`` included, is passed through untouched.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from dataclasses import dataclass
from importlib import metadata
import os
from pathlib import Path
import signal
import sys

from worm_cli.errors import LaunchError, UsageError
from worm_cli.launch.packages import ament_prefixes


__all__ = ['register', 'main', 'Executable', 'find_executable', 'list_executables',
           'exec_command', 'releases_sigint', 'GUARD_PREFIX']


@dataclass(frozen=True)
class Executable:
    """A found executable: an entry point ``module:attr`` or a file path."""

    name: str
    entry_point: str | None = None
    path: Path | None = None


def _distribution(package: str) -> metadata.Distribution | None:
    for name in dict.fromkeys((package, package.replace('_', '-'), package.replace('-', '_'))):
        try:
            return metadata.distribution(name)
        except metadata.PackageNotFoundError:
            continue
    return None


def _lib_dirs(package: str) -> list[Path]:
    prefixes = [*ament_prefixes(package), Path(sys.prefix)]
    return [p / 'lib' / package for p in prefixes if (p / 'lib' / package).is_dir()]


def _executables(package: str) -> dict[str, Executable]:
    """Every executable of ``package`` by name (console scripts first); LaunchError if none."""
    dist = _distribution(package)
    found = {ep.name: Executable(ep.name, entry_point=ep.value) for ep in dist.entry_points
             if ep.group == 'console_scripts'} if dist is not None else {}
    files: dict[str, Path] = {}
    for lib in _lib_dirs(package):
        for path in sorted(lib.iterdir()):
            if path.is_file() and os.access(path, os.X_OK):
                files.setdefault(path.name, path)
    if dist is None and not files:
        raise LaunchError(f"package '{package}' not found")
    for name, path in files.items():
        found.setdefault(name, Executable(name, path=path))
    return found


def list_executables(package: str) -> list[str]:
    """Names of the executables of ``package``, sorted; LaunchError if it is not found."""
    return sorted(_executables(package))


def find_executable(package: str, executable: str) -> Executable:
    """Find ``executable`` of ``package``; raise LaunchError naming what is available."""
    found = _executables(package)
    if executable in found:
        return found[executable]
    available = ', '.join(sorted(found)) or 'none'
    raise LaunchError(f"no executable '{executable}' in package '{package}'; "
                      f'available: {available}')


#: The first statements of an entry point's ``python -c`` line: SIGINT at its default action,
#: then the start-up guard, which releases SIGINT if its starter held it (see
#: :func:`releases_sigint`): a signal while the node's modules import ends it quietly.
GUARD_PREFIX = ('import signal; signal.signal(signal.SIGINT, signal.SIG_DFL); '
                'from worm_common.startup import guard_startup; guard_startup(already=True); ')


def releases_sigint(argv: Sequence[str]) -> bool:
    """
    Whether the command ``argv`` releases a SIGINT held (blocked) by the process that starts it.

    Python raises KeyboardInterrupt from its own start-up on (site, ``.pth`` files), before any
    line of ours; a SIGINT held across ``exec`` waits instead, until the guard has put SIGINT
    at its default action and releases it, and then ends the process by the signal. Our entry
    points' ``python -c`` lines and ``python -m worm_cli`` do so; other executables may not,
    and are started with SIGINT free.
    """
    if len(argv) < 3 or argv[0] != sys.executable:
        return False
    return (argv[1] == '-c' and argv[2].startswith(GUARD_PREFIX)) or \
        tuple(argv[1:3]) == ('-m', 'worm_cli')


def exec_command(found: Executable, args: list[str]) -> list[str]:
    """Command line running ``found`` with ``args`` (``python -c …`` for an entry point)."""
    if found.path is not None:
        return [str(found.path), *args]
    assert found.entry_point is not None
    module, _, attr = found.entry_point.partition(':')
    attr = attr.split('[')[0].strip()
    code = (GUARD_PREFIX + 'import functools, sys; from importlib import import_module; '
            f'func = functools.reduce(getattr, {attr.split(".")!r}, '
            f'import_module({module.strip()!r})); '
            f'sys.argv[0] = {found.name!r}; sys.exit(func())')
    return [sys.executable, '-c', code, *args]


def _run(args: argparse.Namespace) -> int:
    if args.executable is None:
        names = ', '.join(list_executables(args.package)) or 'none'
        raise UsageError(f"no executable given; package '{args.package}' has: {names}")
    found = find_executable(args.package, args.executable)
    argv = exec_command(found, [*args.argv, *getattr(args, 'extra', [])])
    sys.stdout.flush()
    sys.stderr.flush()
    held = releases_sigint(argv)
    if held:   # held across exec, released by the guard (see releases_sigint)
        signal.pthread_sigmask(signal.SIG_BLOCK, [signal.SIGINT])
    try:
        os.execv(argv[0], argv)
    finally:   # reached only if exec failed
        if held:
            signal.pthread_sigmask(signal.SIG_UNBLOCK, [signal.SIGINT])
    return 0  # not reached


_HELP = 'run an executable of a package (like ros2 run)'
_DESCRIPTION = ('Run an executable of a package; the arguments after it, --ros-args included, '
                'go to the executable unchanged.')


def _add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument('package', help='package (distribution) name')
    parser.add_argument('executable', nargs='?',
                        help='console script or lib/<package> executable')
    parser.add_argument('argv', nargs=argparse.REMAINDER, help='arguments for the executable')
    parser.set_defaults(func=_run, accepts_extra=True)


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add the ``run`` verb."""
    _add_arguments(subparsers.add_parser('run', help=_HELP, description=_DESCRIPTION))


def main(argv: list[str] | None = None) -> int:
    """``python -m worm_cli.verbs.run``: ``worm run`` without loading the other verbs."""
    parser = argparse.ArgumentParser(prog='worm run', description=_DESCRIPTION)
    _add_arguments(parser)
    args = parser.parse_args(argv)
    try:
        return _run(args)
    except LaunchError as err:
        print(f'worm run: error: {err}', file=sys.stderr)
        return err.exit_code


if __name__ == '__main__':
    sys.exit(main())
