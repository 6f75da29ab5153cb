"""
``ros2 run worm_bag record``: the recorder as an executable, for launch files.

Takes ``worm bag record``'s options (``--output=DIR`` may be empty for the default name) and
ignores launch_ros's trailing ``--ros-args``. Where rclpy is the runtime and the ``ros2`` command
exists it runs ``ros2 bag record`` with the same options, so a launch file with ``record:=true``
records with rosbag2 under ROS and with our recorder without it.
"""

from __future__ import annotations

import argparse
import os
import shutil
import sys
from typing import Sequence


__all__ = ['main', 'ros2_bag_argv']


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog='record', description=__doc__.split('\n\n')[0])
    p.add_argument('topics', nargs='*')
    p.add_argument('-a', '--all', action='store_true')
    p.add_argument('-o', '--output', default='')
    p.add_argument('-s', '--storage', choices=['mcap', 'sqlite3'], default='mcap')
    return p


def ros2_bag_argv(args: argparse.Namespace) -> list[str]:
    """The ``ros2 bag record`` command line for the same options."""
    argv = ['ros2', 'bag', 'record', '-s', args.storage]
    if args.output:
        argv += ['-o', args.output]
    argv += ['--all'] if args.all else list(args.topics)
    return argv


def main(argv: Sequence[str] | None = None) -> int:
    """Record with rosbag2 under ROS, else with worm_bag."""
    from worm_common import ros
    given = list(sys.argv[1:] if argv is None else argv)
    args = _parser().parse_args(ros.remove_ros_args(['record', *given])[1:])
    if ros.BACKEND == 'rclpy' and shutil.which('ros2'):
        command = ros2_bag_argv(args)
        os.execvp(command[0], command)
    from worm_cli.cli import main as worm_main
    worm_argv = ['bag', 'record', '-s', args.storage]
    if args.output:
        worm_argv += ['-o', args.output]
    worm_argv += ['--all'] if args.all else list(args.topics)
    return worm_main(worm_argv)


if __name__ == '__main__':
    sys.exit(main())
