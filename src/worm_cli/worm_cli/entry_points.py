"""
Console scripts of worm_cli: the start-up signal guard first (worm_common.startup).

``worm launch`` is the exception: a launcher asked to stop before it runs anything has
nothing to clean up, so from its first line SIGINT and SIGTERM are a requested stop (exit 0,
no traceback) until the runner installs its own handlers.
"""

from __future__ import annotations

import signal
import sys
from types import FrameType

from worm_common.startup import guarded


__all__ = ['run', 'worm']

#: ``worm`` with any verb but ``launch``.
_worm = guarded('worm_cli.cli:main')
#: ``worm run`` alone, without loading the other verbs (the launcher's per-node runner).
run = guarded('worm_cli.verbs.run:main')


def _verb(argv: list[str]) -> str | None:
    """The verb of a ``worm`` command line (its first word that is no option)."""
    words = iter(argv)
    for word in words:
        if word == '--log-level':
            next(words, None)
        elif not word.startswith('-'):
            return word
    return None


def _requested_stop(signum: int, frame: FrameType | None) -> None:
    """The first SIGINT/SIGTERM: ignore any further one and unwind (``KeyboardInterrupt``)."""
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, signal.SIG_IGN)
    raise KeyboardInterrupt


def _launch() -> int:
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, _requested_stop)
    try:
        from worm_cli.cli import main
        return main()
    except KeyboardInterrupt:
        return 0


def worm() -> int:
    """The ``worm`` command."""
    if _verb(sys.argv[1:]) == 'launch':
        return _launch()
    return _worm()
