"""
Test helper: builds a node in this process and tries run-time parameter updates.

``param_check.py module:Class name=json_value … [--ros-args …]``: each update is applied with
``set_parameters``; one JSON line per update says whether it was accepted and why not, and the
value the node holds afterwards (and, if the node keeps a ``config`` with that field, the
value there).
"""

import importlib
import json
import sys

from worm_common import ros


def main() -> None:
    module, _, cls = sys.argv[1].partition(':')
    node_class = getattr(importlib.import_module(module), cls)
    split = sys.argv.index('--ros-args') if '--ros-args' in sys.argv else len(sys.argv)
    updates, ros_args = sys.argv[2:split], sys.argv[split:]
    ros.init(args=['param_check', *ros_args])
    node = node_class()
    try:
        for item in updates:
            name, _, text = item.partition('=')
            result = node.set_parameters([ros.Parameter(name, value=json.loads(text))])[0]
            record = {'name': name, 'successful': result.successful, 'reason': result.reason,
                      'value': node.get_parameter(name).value}
            config = getattr(node, 'config', None)
            if hasattr(config, name):
                held = getattr(config, name)
                record['config'] = getattr(held, 'value', held)
            print(json.dumps(record), flush=True)
    finally:
        node.destroy_node()
        ros.try_shutdown()


if __name__ == '__main__':
    main()
