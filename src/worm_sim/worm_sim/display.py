"""
Whether PyBullet's GUI can open here, asked before PyBullet is.

On Linux PyBullet's GUI is an X11 window; without a usable X server its C code prints
``cannot connect to X server`` and ends the process with exit(1) from its GUI thread, which no
Python code can catch. So a GUI world first asks :func:`display_problem`: DISPLAY must be set
(a Wayland session serves X clients through XWayland's DISPLAY) and its X server must accept a
connection (libX11's ``XOpenDisplay``, the call PyBullet makes, when libX11 loads). Other
platforms need no X server and are not asked.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
import ctypes
import ctypes.util
import sys


__all__ = ['display_problem', 'gui_refusal', 'x_server_accepts']


def x_server_accepts(display: str) -> bool | None:
    """Whether the X server ``display`` accepts a connection; None if libX11 is not there."""
    name = ctypes.util.find_library('X11') or 'libX11.so.6'
    try:
        x11 = ctypes.CDLL(name)
    except OSError:
        return None
    x11.XOpenDisplay.restype = ctypes.c_void_p
    x11.XOpenDisplay.argtypes = [ctypes.c_char_p]
    x11.XCloseDisplay.argtypes = [ctypes.c_void_p]
    handle = x11.XOpenDisplay(display.encode())
    if not handle:
        return False
    x11.XCloseDisplay(handle)
    return True


def display_problem(environ: Mapping[str, str], platform: str = sys.platform,
                    accepts: Callable[[str], bool | None] = x_server_accepts) -> str | None:
    """Why no GUI window can open with ``environ`` (e.g. os.environ), or None when one can."""
    if not platform.startswith('linux'):
        return None
    display = environ.get('DISPLAY', '')
    if not display:
        wayland = environ.get('WAYLAND_DISPLAY', '')
        return 'DISPLAY is unset' + (
            f' (WAYLAND_DISPLAY={wayland} is set, but the GUI is an X11 window: XWayland '
            'sets DISPLAY)' if wayland else '')
    if accepts(display) is False:
        return f'X server {display} refused the connection'
    return None


def gui_refusal(problem: str) -> str:
    """The message of a GUI that cannot open for ``problem``: the cause, then what to do."""
    return (f'gui: true needs a display: {problem}; run headless (gui:=false), set DISPLAY to a '
            'running X server, or start under Xvfb (xvfb-run -a …)')
