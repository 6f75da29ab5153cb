"""
ROS 2 YAML launch files without ROS: read them into a plan of nodes, then run the nodes.

:mod:`~worm_common.launch.description` reads (pure, apart from ``include``),
:mod:`~worm_common.launch.runner` starts, watches and stops the processes.
"""

from worm_common.launch.description import (
    DeclaredArgument,
    LaunchPlan,
    load_launch_file,
    NodeAction,
    parse_launch,
)
from worm_common.launch.packages import find_package_prefix, find_package_share


__all__ = ['DeclaredArgument', 'LaunchPlan', 'NodeAction', 'parse_launch', 'load_launch_file',
           'find_package_share', 'find_package_prefix']
