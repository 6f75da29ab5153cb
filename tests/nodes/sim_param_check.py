"""
Test helper: builds the twin node in this process and tries run-time parameter updates.

Each update named on the command line as ``name=json_value`` (before ``--ros-args``) is applied
with ``set_parameters``; one JSON line per update says whether it was accepted and why not, then
the value the node holds afterwards.
"""

import json
import sys

from worm_common import ros
from worm_sim.twin_node import TwinNode


def main() -> None:
    split = sys.argv.index('--ros-args') if '--ros-args' in sys.argv else len(sys.argv)
    updates, ros_args = sys.argv[1:split], sys.argv[split:]
    ros.init(args=['sim_param_check', *ros_args])
    node = TwinNode()
    try:
        for item in updates:
            name, _, text = item.partition('=')
            result = node.set_parameters([ros.Parameter(name, value=json.loads(text))])[0]
            print(json.dumps({'name': name, 'successful': result.successful,
                              'reason': result.reason,
                              'value': node.get_parameter(name).value}), flush=True)
    finally:
        node.destroy_node()
        ros.try_shutdown()


if __name__ == '__main__':
    main()
