"""The errors every worm package derives its own from."""

__all__ = ['ParameterError', 'WormError']


class WormError(Exception):
    """Base of every error this project raises on purpose."""


class ParameterError(WormError, ValueError):
    """A parameter value is invalid; the message names it and says why."""
