"""Typed errors of worm_gait."""

from worm_description.errors import WormError


__all__ = ['GaitError', 'GaitParameterError', 'KinematicsError', 'TrajectoryError']


class GaitError(WormError):
    """Base of every error worm_gait raises on purpose."""


class GaitParameterError(GaitError, ValueError):
    """An argument of a gait, planner or plot function is invalid; the message names it."""


class KinematicsError(GaitError, ValueError):
    """A joint vector or chain description is malformed (wrong length, not finite, ...)."""


class TrajectoryError(GaitError, ValueError):
    """A trajectory segment cannot be built (duration not > 0, mismatched joint counts, ...)."""
