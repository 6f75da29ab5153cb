"""Typed errors of worm_analysis: what a comparison or a fit cannot use."""

from worm_bag.errors import BagError
from worm_description.errors import WormError


__all__ = ['CompareOptionError', 'JointMismatchError', 'NotEnoughDataError']


class JointMismatchError(BagError, ValueError):
    """Two joint-state streams name different joints."""


class NotEnoughDataError(BagError, ValueError):
    """Too few samples or no time overlap to compute a metric."""


class CompareOptionError(WormError, ValueError):
    """An option of a comparison or a fit is out of range; the message names it and its value."""
