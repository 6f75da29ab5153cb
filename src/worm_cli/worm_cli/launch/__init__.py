"""
ROS 2 YAML launch files without ROS: read them into a plan of nodes, then run the nodes.

:mod:`~worm_cli.launch.description` reads (pure, apart from ``include``),
:mod:`~worm_cli.launch.runner` starts, watches and stops the processes.
"""

from worm_cli.launch.description import (
    DeclaredArgument,
    LaunchPlan,
    load_launch_file,
    NodeAction,
    parse_launch,
)
from worm_cli.launch.packages import find_package_prefix, find_package_share


__all__ = ['DeclaredArgument', 'LaunchPlan', 'NodeAction', 'parse_launch', 'load_launch_file',
           'find_package_share', 'find_package_prefix']
