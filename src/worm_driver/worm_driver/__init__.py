"""LX-16A bus servo driver: protocol, bus, virtual bus and the bus node."""

# First: worm_common installs the start-up signal guard before anything else is imported
# (a SIGINT while this package imports ends the process without a traceback).
import worm_common  # noqa: F401
