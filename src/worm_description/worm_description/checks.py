"""Checks that more than one configuration makes; each raises the caller's error type."""

from __future__ import annotations

from collections.abc import Sequence
import math


__all__ = ['check_joint_names', 'check_rate']


def check_rate(name: str, value: float, top: float, error: type[Exception]) -> None:
    """Raise ``error`` naming ``name`` unless the rate ``value`` [Hz] is finite in (0, top]."""
    if not (math.isfinite(value) and 0 < value <= top):
        raise error(f'{name} {value} Hz must be in (0, {top:g}]')


def check_joint_names(names: Sequence[object], error: type[Exception]) -> None:
    """Raise ``error`` unless ``names`` are unique non-empty strings (at least one)."""
    if not names or not all(isinstance(n, str) and n for n in names) \
            or len(set(names)) != len(names):
        raise error(f'joint_names {list(names)} must be unique non-empty names')
