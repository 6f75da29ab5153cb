"""
Signals while a process starts: no traceback before the signal handlers are installed.

Python raises KeyboardInterrupt for a SIGINT from its first line on, so a Ctrl-C (or a launcher's
SIGINT) that lands while the modules of a node are still being imported prints a traceback. Our
executables leave SIGINT at its default action instead until ``ros.init()`` (or the ``worm``
command, once its verbs are loaded) installs the real handlers: a signal at start-up ends the
process at once, by that signal, as SIGTERM does (exit status 128 + signal in a shell), with
nothing to clean up yet. Importing this module from a library (a test, a script) changes nothing.
"""

from __future__ import annotations

from collections.abc import Sequence
import os
import signal
import sys
import threading


__all__ = ['EXECUTABLES', 'MODULES', 'guard_startup', 'guard_if_executable',
           'ignore_stop_signals', 'restore_keyboard_interrupt', 'startup_guarded']

#: The console scripts of the worm packages (their ``setup.py`` entry points).
EXECUTABLES = frozenset({'worm', 'bus', 'virtual_bus', 'twin', 'planner', 'controller',
                         'record'})

#: Our modules run as ``python -m`` (the launcher and its per-node runner).
MODULES = frozenset({'worm_common.cli', 'worm_common.verbs.run'})

_guarded = False


def guard_startup(already: bool = False) -> None:
    """
    Leave SIGINT at its default action until handlers are installed (main thread only).

    ``already``: the caller set SIG_DFL itself before importing anything (``worm run``'s
    ``python -c`` line does, so that even this package's import is covered).
    """
    global _guarded
    if threading.current_thread() is not threading.main_thread():
        return
    current = signal.getsignal(signal.SIGINT)
    if current is signal.default_int_handler or (already and current == signal.SIG_DFL):
        signal.signal(signal.SIGINT, signal.SIG_DFL)
        _guarded = True


def guard_if_executable(argv0: str, orig_argv: Sequence[str] = ()) -> None:
    """``guard_startup()`` if ``argv0`` names one of our executables, or ``-m`` one of ours."""
    pairs = zip(orig_argv, orig_argv[1:], strict=False)
    as_module = any(a == '-m' and b in MODULES for a, b in pairs)
    if os.path.basename(argv0) in EXECUTABLES or as_module:
        guard_startup()


def startup_guarded() -> bool:
    """True if ``guard_startup`` took SIGINT's Python handler away."""
    return _guarded


def restore_keyboard_interrupt() -> None:
    """Give SIGINT its Python meaning (KeyboardInterrupt) back, if the guard took it."""
    if _guarded and threading.current_thread() is threading.main_thread() and \
            signal.getsignal(signal.SIGINT) == signal.SIG_DFL:
        signal.signal(signal.SIGINT, signal.default_int_handler)


def ignore_stop_signals() -> None:
    """Ignore SIGINT and SIGTERM from now on (the process is stopping; main thread only)."""
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, signal.SIG_IGN)


guard_if_executable((getattr(sys, 'argv', None) or [''])[0], getattr(sys, 'orig_argv', ()))
