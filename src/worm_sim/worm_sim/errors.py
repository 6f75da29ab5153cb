"""Typed errors of worm_sim."""

from worm_description.errors import WormError


__all__ = ['CommandError', 'DisplayError', 'ModeError', 'ModelError', 'SceneError',
           'SimConfigError', 'SimError']


class SimError(WormError):
    """Base of every error worm_sim raises on purpose."""


class SimConfigError(SimError, ValueError):
    """A simulation setting is invalid; the message names the value and says why."""


class SceneError(SimError, ValueError):
    """A scene description (surface, obstacles) is malformed."""


class ModelError(SimError):
    """The robot model cannot be built or loaded."""


class DisplayError(ModelError):
    """A GUI world was asked for where no window can open (no display, X server refusing)."""


class ModeError(SimError):
    """An operation was requested that the twin core's current mode does not offer."""


class CommandError(SimError, ValueError):
    """A joint command or measurement has the wrong length or non-finite values."""
