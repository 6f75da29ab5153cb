"""
Hints on names the ROS graph does not have: the similar names it has, closest first.

A wait on a topic or a node that is not in the graph (``topic echo /joint_states`` while the
system publishes ``/worm/joint_states``) says once, on stderr, after ``HINT_AFTER_S``, which
similar names exist, and keeps waiting. Similar means the same last segment in another
namespace (``/joint_states`` and ``/worm/joint_states``), or a close match (difflib) of the last
segment or of the whole name (``/worm/joint_state``); a shared namespace or prefix alone is not
(``/worm/joint_cmd`` is not like ``/worm/joint_state``).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
import difflib
import sys
import time
from typing import TextIO


__all__ = ['HINT_AFTER_S', 'WaitHint', 'closest_first', 'similar_names']

#: How long a wait goes on before it names the similar names [s].
HINT_AFTER_S = 3.0
#: How often a hint that found no similar name yet looks again [s].
RECHECK_S = 1.0
#: Ratio (difflib) from which a last segment, or a whole name, is a close match: above
#: difflib's default (0.6), which names in one namespace pass on their shared prefix alone.
SEGMENT_CUTOFF = 0.8
NAME_CUTOFF = 0.8

_SAME_LAST_SEGMENT, _CLOSE, _OTHER = 0, 1, 2


def _last_segment(name: str) -> str:
    return name.rstrip('/').rsplit('/', 1)[-1]


def _ratio(a: str, b: str) -> float:
    return difflib.SequenceMatcher(None, a, b).ratio()


def _rank(wanted: str, name: str) -> tuple[int, float, str]:
    """Sort key of ``name`` as a stand-in for ``wanted``: tier, then closeness, then name."""
    whole = _ratio(wanted, name)
    mine, theirs = _last_segment(wanted), _last_segment(name)
    if mine == theirs:
        tier = _SAME_LAST_SEGMENT
    elif _ratio(mine, theirs) >= SEGMENT_CUTOFF or whole >= NAME_CUTOFF:
        tier = _CLOSE
    else:
        tier = _OTHER
    return tier, -whole, name


def closest_first(wanted: str, names: Iterable[str]) -> list[str]:
    """Every name of ``names`` (but ``wanted``, duplicates once), the closest to it first."""
    return sorted({n for n in names if n != wanted}, key=lambda n: _rank(wanted, n))


def similar_names(wanted: str, names: Iterable[str], limit: int = 5) -> list[str]:
    """The names of ``names`` similar to ``wanted`` (not itself), closest first; ``limit``."""
    return [n for n in closest_first(wanted, names) if _rank(wanted, n)[0] < _OTHER][:limit]


class WaitHint:
    """
    The one hint of a wait for ``wanted``: its similar names, printed once when they exist.

    ``poll()`` is cheap before the hint is due (``HINT_AFTER_S`` after the start) and after it
    was given; in between it looks at the graph once per ``RECHECK_S`` at most: if ``present()``
    (the wait is about to end) there is nothing to say; else, once ``names()`` has similar
    names, it prints ``<absent>; similar <kind>: a, b``.
    """

    def __init__(self, absent: str, wanted: str, present: Callable[[], bool],
                 names: Callable[[], Iterable[str]], kind: str = 'topics',
                 after: float = HINT_AFTER_S, out: TextIO | None = None,
                 clock: Callable[[], float] = time.monotonic) -> None:
        self._absent, self._wanted, self._kind = absent, wanted, kind
        self._present, self._names = present, names
        self._out, self._clock = out, clock
        self._next: float | None = clock() + after
        self._first: float | None = self._next
        #: The line printed, once it was.
        self.given: str | None = None

    def due_in(self) -> float | None:
        """
        Seconds until the hint is first due (a wait wakes then), None from its first look on.

        The looks after the first come with the wait's own wake-ups (``poll`` at each).
        """
        return None if self._first is None else max(0.0, self._first - self._clock())

    def poll(self) -> None:
        """Print the hint if it is due and there are similar names (see the class)."""
        if self._next is None or self._clock() < self._next:
            return
        self._first = None
        if self._present():
            self._next = None
            return
        similar = similar_names(self._wanted, self._names())
        if not similar:
            self._next = self._clock() + RECHECK_S
            return
        self._next = None
        self.given = f'{self._absent}; similar {self._kind}: {", ".join(similar)}'
        print(self.given, file=self._out or sys.stderr, flush=True)
