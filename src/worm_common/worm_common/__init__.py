"""Shared by every worm package: node runtime, message classes, robot parameters, CLI."""

# First of all: a signal while our executables import their modules ends them without a
# traceback (worm_common.startup).
from worm_common import startup as _startup  # noqa: F401
