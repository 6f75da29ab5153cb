"""PyBullet digital twin: URDF, world, range sensor and the twin node."""

# First: worm_common installs the start-up signal guard before anything else is imported
# (a SIGINT while this package imports ends the process without a traceback).
import worm_common  # noqa: F401
