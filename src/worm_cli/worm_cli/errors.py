"""Typed errors of the ``worm`` command and its launcher."""

from worm_description.errors import WormError


__all__ = ['LaunchError', 'WormError']


class LaunchError(WormError):
    """A launch description is malformed or a launched process failed."""
