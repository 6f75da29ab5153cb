"""Typed errors of worm_control."""

from worm_description.errors import WormError


__all__ = ['ConfigError', 'ControlError', 'InputError', 'ModelError', 'TrajectoryError']


class ControlError(WormError):
    """Base of every error worm_control raises on purpose."""


class ModelError(ControlError, ValueError):
    """A chain description or a state vector is malformed (wrong length, not finite, ...)."""


class ConfigError(ControlError, ValueError):
    """A control-law or controller parameter is invalid; the message names it and says why."""


class InputError(ControlError, ValueError):
    """A setpoint or measurement is refused (NaN, unknown joint, mismatched lengths, ...)."""


class TrajectoryError(InputError):
    """A joint trajectory is refused (bad joints, times or values); the message names it."""
