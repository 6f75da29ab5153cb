"""
The cyclonedds calls outside its public API, in one place, behind a version check.

The backend writes and takes serialized samples itself (its codec is ``worm_dds.cdr``):
``DataWriter.write`` and ``DataReader.take`` would run every message through cyclonedds' IDL
machinery, about 5 times slower. That needs the C layer's ``ddspy_write`` and ``ddspy_take``
and an entity's ``_ref`` handle, all private to cyclonedds and free to change in any release.
At import this module checks that the installed cyclonedds is in the range we tested (setup.py's
pin) and that the C layer has these calls; a reader or writer without its handle is refused
when it is wrapped. Each check raises RuntimeBackendError saying what is wrong.
"""

from __future__ import annotations

import importlib
from importlib import metadata
import re
from typing import Any, TYPE_CHECKING

from worm_dds.errors import RuntimeBackendError


if TYPE_CHECKING:
    from cyclonedds.internal import SampleInfo


__all__ = ['TESTED', 'RawReader', 'RawWriter', 'check', 'installed_version']

#: The cyclonedds versions these calls were tested with: >= the first, < the second.
TESTED = ((11, 0, 1), (12,))
#: Calls of ``cyclonedds._clayer`` the backend uses.
CALLS = ('ddspy_write', 'ddspy_take')
_PIN = "pip install 'cyclonedds>=11.0.1,<12'"


def installed_version() -> str | None:
    """The installed cyclonedds distribution's version, None without package metadata."""
    try:
        return metadata.version('cyclonedds')
    except metadata.PackageNotFoundError:
        return None


def _parsed(version: str) -> tuple[int, ...] | None:
    found = re.match(r'\d+(\.\d+)*', version)
    return tuple(int(p) for p in found.group(0).split('.')) if found else None


def _import_clayer() -> Any:
    try:
        return importlib.import_module('cyclonedds._clayer')
    except ImportError:  # moved or renamed: check() names the calls that are missing
        return None


def check(version: str | None, clayer: Any) -> None:
    """RuntimeBackendError unless ``version`` is in TESTED and ``clayer`` has every CALLS."""
    low, high = TESTED
    parsed = None if version is None else _parsed(version)
    if parsed is None or not low <= parsed < high:
        shown = 'unknown (no package metadata)' if version is None else version
        raise RuntimeBackendError(
            f'the DDS backend uses private calls of cyclonedds tested with versions '
            f'>= {".".join(map(str, low))}, < {".".join(map(str, high))}; the installed '
            f'cyclonedds is {shown}: {_PIN}, or use rclpy')
    missing = [name for name in CALLS if not callable(getattr(clayer, name, None))]
    if missing:
        raise RuntimeBackendError(
            f'cyclonedds {version} lacks the private calls the DDS backend needs '
            f'(cyclonedds._clayer.{", ".join(missing)}): {_PIN}, or use rclpy')


def _handle(entity: object) -> int:
    """The C handle of a cyclonedds entity; RuntimeBackendError if it has none."""
    ref = getattr(entity, '_ref', None)
    if not isinstance(ref, int):
        raise RuntimeBackendError(
            f'cyclonedds {installed_version()}: {type(entity).__name__} has no integer _ref '
            f'handle, which the DDS backend needs: {_PIN}, or use rclpy')
    return ref


class RawWriter:
    """Writes serialized samples (CDR header included) with a DataWriter's handle."""

    __slots__ = ('_ref',)

    def __init__(self, writer: object) -> None:
        self._ref = _handle(writer)

    def write(self, data: bytes) -> int:
        """Write one sample; the DDS return code (negative on error)."""
        return int(_clayer.ddspy_write(self._ref, data))


class RawReader:
    """Takes serialized samples with a DataReader's handle."""

    __slots__ = ('_ref',)

    def __init__(self, reader: object) -> None:
        self._ref = _handle(reader)

    def take(self, mask: int, limit: int) -> list[tuple[bytes, SampleInfo]] | int:
        """Up to ``limit`` samples of ``mask`` as (data, info), or a negative DDS error code."""
        taken: list[tuple[bytes, SampleInfo]] | int = _clayer.ddspy_take(self._ref, mask, limit)
        return taken


_clayer = _import_clayer()
check(installed_version(), _clayer)
