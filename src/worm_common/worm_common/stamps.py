"""
Header stamps ↔ numbers: the one place a ``builtin_interfaces/Time`` is read or written.

Works on either runtime's message objects (anything with ``sec`` and ``nanosec``); no import of
ROS. Negative times are clamped to 0 (a Time has no sign).
"""

from __future__ import annotations

from typing import Any


__all__ = ['stamp_header', 'stamp_ns', 'stamp_seconds']

_NS = 1_000_000_000


def stamp_ns(stamp: Any) -> int:
    """Nanoseconds of a ``builtin_interfaces/Time`` (a header's ``stamp``)."""
    return int(stamp.sec) * _NS + int(stamp.nanosec)


def stamp_seconds(stamp: Any) -> float:
    """Seconds of a ``builtin_interfaces/Time``; 0.0 means "not stamped"."""
    return stamp_ns(stamp) * 1e-9


def stamp_header(msg: Any, ns: int) -> Any:
    """Set ``msg.header.stamp`` to ``ns`` nanoseconds; returns ``msg``."""
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(max(int(ns), 0), _NS)
    return msg
