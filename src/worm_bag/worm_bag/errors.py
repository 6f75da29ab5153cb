"""Typed errors of worm_bag: writing and reading bags."""

from worm_description.errors import WormError


__all__ = ['BagError', 'BagWriteError', 'BagClosedError', 'BagTopicError', 'BagReadError',
           'MissingTopicError', 'MessageTypeError']


class BagError(WormError):
    """Base of every error worm_bag raises on purpose."""


class BagWriteError(BagError, OSError):
    """Writing a bag failed (disk full, permissions, ...); the message names the path."""

    def __init__(self, msg: str, path: str) -> None:
        super().__init__(msg)
        self.path = path


class BagClosedError(BagError):
    """The recorder was used before ``open`` or after ``close``."""


class BagTopicError(BagError, ValueError):
    """A topic was added twice with another type, or written before it was added."""


class BagReadError(BagError):
    """A bag cannot be opened or decoded; the message names the path."""


class MissingTopicError(BagError, KeyError):
    """A topic needed by the comparison is not in the bag; the message lists what is there."""

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ''


class MessageTypeError(BagError, TypeError):
    """A topic holds another message type than the comparison needs."""
