"""Typed errors of worm_view."""

from worm_description.errors import ParameterError, WormError


__all__ = ['LayoutError', 'PortInUseError', 'ViewError', 'ViewParameterError', 'ViewStartError']


class ViewError(WormError):
    """Base of every error worm_view raises on purpose."""


class ViewParameterError(ViewError, ParameterError):
    """A view parameter is invalid (a port out of range, a topic name that is not one...)."""


class ViewStartError(ViewError):
    """The WebSocket server could not start; the message says why in one line."""


class PortInUseError(ViewStartError):
    """The port asked for is taken by another process; the message names host and port."""


class LayoutError(ViewError):
    """The layout could not be written (the path names a folder, or is not writable)."""
