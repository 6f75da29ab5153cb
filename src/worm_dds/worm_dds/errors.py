"""Typed errors of the built-in runtime: names and ``--ros-args``."""

from worm_common.errors import InterfaceError, RuntimeBackendError
from worm_description.errors import ParameterError, WormError


__all__ = ['ArgumentError', 'InterfaceError', 'NameValidationError', 'ParameterError',
           'RuntimeBackendError', 'WormError']


class NameValidationError(WormError, ValueError):
    """A topic, node or namespace name is not a valid ROS 2 name."""


class ArgumentError(WormError, ValueError):
    """Malformed or unknown ``--ros-args`` command-line arguments."""
