"""Interop test peer on whichever runtime WORM_RUNTIME selects: publishes or echoes one topic.

interop_peer.py pub TOPIC TYPE JSON_FIELDS [--best-effort]
interop_peer.py sub TOPIC TYPE [--best-effort]
"""

import json
import sys

from worm_common import messages, ros
from worm_dds.msgdict import from_dict, to_dict


def main() -> None:
    role, topic, type_name = sys.argv[1:4]
    best_effort = '--best-effort' in sys.argv
    qos = ros.QoSProfile(depth=10, reliability=(ros.ReliabilityPolicy.BEST_EFFORT if best_effort
                                                else ros.ReliabilityPolicy.RELIABLE))
    ros.init(args=[])
    node = ros.Node(f'interop_{role}')
    cls = messages.get(type_name)
    if role == 'pub':
        msg = from_dict(cls, json.loads(sys.argv[4]))
        pub = node.create_publisher(cls, topic, qos)
        node.create_timer(0.05, lambda: pub.publish(msg))
    else:
        node.create_subscription(
            cls, topic, lambda m: print('got ' + json.dumps(to_dict(m)), flush=True), qos)
    print(f'{role} ready on {ros.BACKEND}', flush=True)
    try:
        ros.spin(node)
    except (KeyboardInterrupt, ros.ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        ros.try_shutdown()


if __name__ == '__main__':
    main()
