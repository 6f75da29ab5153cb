"""Typed errors of the node kit; the base errors come from worm_description."""

from worm_description.errors import ParameterError, WormError


__all__ = ['WormError', 'ParameterError', 'InterfaceError', 'RuntimeBackendError',
           'StartRefusedError']


class RuntimeBackendError(WormError):
    """The requested node runtime (rclpy or the built-in one) cannot be used here."""


class InterfaceError(WormError):
    """A message type is unknown or its definition cannot be loaded."""


class StartRefusedError(WormError):
    """A node refused to start and logged FATAL with the cause: it ends with 1, no traceback."""
