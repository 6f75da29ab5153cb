"""
``virtual_bus``: the virtual LX-16A bus as a plain executable, for launch files.

The same options as ``worm bus emulate`` (``--link PATH``, ``--ids``, ``--echo``,
``--wire-timing``, ``--latency``, ``--poll``, ``--baud``, ``--fault``); it prints the link path
when ready, SIGUSR1 unplugs and SIGUSR2 replugs, SIGINT or SIGTERM stop it (exit 0). It is not a
ROS node: a trailing ``--ros-args ...`` (launch_ros's node action appends one) is ignored.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
import signal
import sys

from worm_common.startup import ignore_stop_signals
from worm_description.errors import WormError
from worm_driver.verbs.bus import register


__all__ = ['main']


def main(argv: Sequence[str] | None = None) -> int:
    """Serve a virtual bus until SIGINT/SIGTERM; the exit code."""
    args = list(sys.argv[1:] if argv is None else argv)
    from worm_common.ros import remove_ros_args  # the runtime's own rules
    args = remove_ros_args(['virtual_bus', *args])[1:]
    parser = argparse.ArgumentParser(prog='virtual_bus', add_help=False)
    register(parser.add_subparsers(dest='verb'))
    ns = parser.parse_args(['bus', 'emulate', *args])
    ns.error_prefix = 'virtual_bus'
    # A process started in the background of a shell inherits SIGINT ignored; stop on it anyway.
    signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        return int(ns.func(ns))
    except KeyboardInterrupt:  # SIGINT before the emulator's own wait loop: a clean stop too
        return 0
    except WormError as err:
        print(f'virtual_bus: error: {err}', file=sys.stderr)
        return 2
    finally:
        # Stopping: the interpreter's finalization puts back SIGINT's default action, and a
        # second SIGINT (terminal and launcher both send one) must not kill it on the way out.
        ignore_stop_signals()


if __name__ == '__main__':
    sys.exit(main())
