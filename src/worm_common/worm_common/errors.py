"""Typed errors of worm_common (the runtime); the base errors come from worm_description."""

from worm_description.errors import ParameterError, WormError


__all__ = ['WormError', 'ParameterError', 'RuntimeBackendError', 'NameValidationError',
           'ArgumentError', 'InterfaceError', 'LaunchError']


class RuntimeBackendError(WormError):
    """The requested node runtime (rclpy or dds) cannot be used here."""


class NameValidationError(WormError, ValueError):
    """A topic, node or namespace name is not a valid ROS 2 name."""


class ArgumentError(WormError, ValueError):
    """Malformed or unknown ``--ros-args`` command-line arguments."""


class InterfaceError(WormError):
    """A message type is unknown or its definition cannot be loaded."""


class LaunchError(WormError):
    """A launch description is malformed or a launched process failed."""
