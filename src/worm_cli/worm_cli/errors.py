"""Typed errors of the ``worm`` command and its launcher."""

from worm_description.errors import WormError


__all__ = ['LaunchError', 'UsageError', 'WormError']


class LaunchError(WormError):
    """A launch description is malformed or a launched process failed."""

    #: Exit status of the command that stops on this error.
    exit_code = 1


class UsageError(LaunchError):
    """The command line asks for something that does not exist (exit 2, as argparse's)."""

    exit_code = 2
