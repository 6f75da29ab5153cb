"""
Signals while a process starts: no traceback before the signal handlers are installed.

Python raises KeyboardInterrupt for a SIGINT from its first line on, so a Ctrl-C (or a launcher's
SIGINT) that lands while the modules of a node are still being imported prints a traceback. Our
executables leave SIGINT at its default action instead until ``ros.init()`` (or the ``worm``
command, once its verbs are loaded) installs the real handlers: a signal at start-up ends the
process at once, by that signal, as SIGTERM does (exit status 128 + signal in a shell), with
nothing to clean up yet.

Each executable does so from its entry point: a console script is ``guarded('module:function')``
(each package's ``entry_points`` module), which guards first and imports the node's modules
after. Importing this module, or any other, changes no signal handler.
"""

from __future__ import annotations

from collections.abc import Callable
import importlib
import signal
import threading


__all__ = ['guard_startup', 'guarded', 'ignore_stop_signals', 'restore_keyboard_interrupt',
           'startup_guarded']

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
    # A starter that held SIGINT across exec (the launcher, ``worm run``) left it to us: a
    # SIGINT that came during Python's own start-up is delivered now, at its default action.
    signal.pthread_sigmask(signal.SIG_UNBLOCK, [signal.SIGINT])


def guarded(target: str) -> Callable[[], int]:
    """
    A console script's ``main``: ``guard_startup()``, then import ``module:function`` and run it.

    ``function`` takes no arguments (it reads ``sys.argv``) and returns the exit status.
    """
    module, _, attr = target.partition(':')
    if not module or not attr:
        raise ValueError(f'guarded({target!r}): expected module:function')

    def main() -> int:
        guard_startup()
        entry: Callable[[], int | None] = getattr(importlib.import_module(module), attr)
        return int(entry() or 0)

    main.__qualname__ = main.__name__ = attr
    main.__doc__ = f'{target}, with SIGINT at its default until the node installs its handlers.'
    return main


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
