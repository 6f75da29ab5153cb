"""Typed errors of worm_common."""

__all__ = ['WormError', 'ParameterError', 'RuntimeBackendError', 'NameValidationError',
           'ArgumentError', 'InterfaceError', 'LaunchError']


class WormError(Exception):
    """Base of every error this project raises on purpose."""


class ParameterError(WormError, ValueError):
    """A parameter value is invalid; the message names it and says why."""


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
