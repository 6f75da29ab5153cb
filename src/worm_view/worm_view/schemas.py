"""
ROS 2 message definitions for Foxglove channels, and the check of a client's CDR bytes.

A channel's schema is its type's ``.msg`` text followed by every type it uses, each after a line
of 80 ``=`` and ``MSG: pkg/Name``: the ``ros2msg`` layout rosbag2 and MCAP store, which
Foxglove parses. Definitions come from the project's one type store
(:func:`worm_dds.typestore.typestore`: Jazzy's types and worm_msgs' .msg files); it is loaded on
first use.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any


__all__ = ['check_cdr', 'definition', 'known']


def _store() -> Any:
    from worm_dds.typestore import typestore
    return typestore()


def known(type_name: str) -> bool:
    """Whether the type store has ``type_name`` (``pkg/msg/Name``)."""
    return type_name in _store().fielddefs


@lru_cache(maxsize=128)
def definition(type_name: str) -> str:
    """The ros2msg text of ``type_name`` with its dependencies; KeyError if it is unknown."""
    if not known(type_name):
        raise KeyError(type_name)
    text, _digest = _store().generate_msgdef(type_name, ros_version=2)
    return str(text)


def check_cdr(type_name: str, data: bytes) -> str | None:
    """Why ``data`` is not one CDR-serialised ``type_name`` (with its header), or None."""
    if len(data) < 4:
        return f'{len(data)} bytes: shorter than the CDR encapsulation header'
    if data[0] != 0 or data[1] not in (0, 1):
        return f'CDR header {data[:4].hex()} is not plain CDR (big- or little-endian)'
    try:
        _store().deserialize_cdr(data, type_name)
    except Exception as err:  # rosbags raises struct/index/value errors for short or bad data
        return f'not a valid {type_name}: {type(err).__name__}: {err}'
    return None
