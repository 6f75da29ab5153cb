"""
Test helper: builds the bus node in this process and tries run-time parameter updates.

Each update named on the command line as ``name=json_value`` (before ``--ros-args``) is applied
with ``set_parameters``; one JSON line per update says whether it was accepted and why not, and
the value the node holds afterwards.
"""

import json
import sys

from worm_common import ros
from worm_driver.bus_node import BusNode


def main() -> None:
    split = sys.argv.index('--ros-args') if '--ros-args' in sys.argv else len(sys.argv)
    updates, ros_args = sys.argv[1:split], sys.argv[split:]
    ros.init(args=['bus_param_check', *ros_args])
    node = BusNode()
    try:
        for item in updates:
            name, _, text = item.partition('=')
            result = node.set_parameters([ros.Parameter(name, value=json.loads(text))])[0]
            value = node.get_parameter(name).value
            held = getattr(node.config, name)
            print(json.dumps({'name': name, 'successful': result.successful,
                              'reason': result.reason, 'value': value,
                              'config': getattr(held, 'value', held)}), flush=True)
    finally:
        node.destroy_node()
        ros.try_shutdown()


if __name__ == '__main__':
    main()
