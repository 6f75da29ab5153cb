"""
One diagnostic status, as pure data: the level and the result of a health rule.

Health rules (the diagnostic_updater pattern) are pure functions of a status snapshot that
return a :class:`Health`; the runtime (``worm_common.diagnostics``) turns them into
``diagnostic_msgs/DiagnosticArray``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from enum import IntEnum


__all__ = ['Health', 'Level']


class Level(IntEnum):
    """diagnostic_msgs/DiagnosticStatus levels."""

    OK = 0
    WARN = 1
    ERROR = 2
    STALE = 3


@dataclass(frozen=True)
class Health:
    """One diagnostic status: name, level, message, key/values and the hardware it is about."""

    name: str
    level: Level
    message: str
    values: tuple[tuple[str, str], ...] = ()
    hardware_id: str = ''

    @classmethod
    def of(cls, name: str, level: Level, message: str,
           values: Mapping[str, object] | None = None, hardware_id: str = '') -> Health:
        """A status whose key/values come from a mapping (values are turned into text)."""
        pairs = tuple((str(k), str(v)) for k, v in (values or {}).items())
        return cls(name, Level(level), message, pairs, hardware_id)

    def as_dict(self) -> dict[str, str]:
        """The key/values as a dict."""
        return dict(self.values)
