"""Typed errors of worm_analysis: what a comparison or a fit cannot use."""

from worm_bag.errors import BagError


__all__ = ['JointMismatchError', 'NotEnoughDataError']


class JointMismatchError(BagError, ValueError):
    """Two joint-state streams name different joints."""


class NotEnoughDataError(BagError, ValueError):
    """Too few samples or no time overlap to compute a metric."""
