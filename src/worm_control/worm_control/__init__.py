"""Dynamics models, control laws and the controller node."""

# worm_common first: its start-up guard (worm_common.startup) is set before numpy and the
# control laws import, so that a signal meanwhile ends ``controller`` without a traceback.
import worm_common  # noqa: F401
