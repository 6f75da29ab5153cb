"""
The PyBullet client of a world: bound functions, and PyBullet kept off the process's output.

PyBullet's C code prints ``pybullet build time: …`` when it is imported and ``argv[0]=`` on
stdout when it connects, which would corrupt the output of a command such as
``worm sim steps --json`` and put a library banner in every sim command and the twin node's log.
This module is the one place PyBullet is imported (:mod:`worm_sim.world` takes it from here):
the import runs with the banner filtered out of stdout and stderr (:mod:`worm_sim.quiet`), and
:func:`connect` sends the connect's stdout to nowhere. A GUI connect first asks whether a window
can open (:mod:`worm_sim.display`): PyBullet's own failure ends the process from C.
:class:`Client` binds each PyBullet function once instead of building a ``functools.partial`` on
every call, as BulletClient does (~1 µs, ten calls per twin step).
"""

from __future__ import annotations

import os
from typing import Any

from worm_sim.display import display_problem, gui_refusal
from worm_sim.errors import DisplayError, ModelError
from worm_sim.quiet import drop_all, drop_banner, filtered


with filtered((1, 2), drop_banner):
    import pybullet
    from pybullet_utils.bullet_client import BulletClient


__all__ = ['Client', 'connect', 'pybullet']


class Client(BulletClient):  # type: ignore[misc]
    """A BulletClient that keeps each bound PyBullet function after its first use.

    ``disconnect`` is not kept: BulletClient marks itself disconnected when it is looked up.
    """

    def __getattr__(self, name: str) -> Any:
        attribute = super().__getattr__(name)
        if name != 'disconnect':
            self.__dict__[name] = attribute
        return attribute


def connect(gui: bool = False) -> Client:
    """
    A new physics server, GUI or DIRECT, connected without printing on stdout.

    DisplayError (with the cause and what to do) when a GUI cannot open here, or PyBullet
    refuses the GUI connection (e.g. a second GUI in one process).
    """
    if gui and (problem := display_problem(os.environ)):
        raise DisplayError(gui_refusal(problem))
    try:
        with filtered((1,), drop_all):
            client = Client(pybullet.GUI if gui else pybullet.DIRECT)
    except pybullet.error as err:
        if gui:
            raise DisplayError(gui_refusal(f'PyBullet refused the GUI connection: {err}')) from err
        raise ModelError(f'cannot connect to PyBullet: {err}') from err
    if client._client < 0:
        if gui:
            raise DisplayError(gui_refusal('PyBullet refused the GUI connection'))
        raise ModelError('cannot connect to PyBullet')
    return client
