"""Test node: how long after its start it sees a publisher of a topic (argv[1]) in the graph."""

import sys
import time

from worm_common import ros


def main() -> int:
    topic, limit = sys.argv[1], float(sys.argv[2])
    ros.init(args=[])
    node = ros.Node('graph_watcher')
    start = time.monotonic()
    try:
        while time.monotonic() - start < limit:
            if node.count_publishers(topic) > 0:
                print(f'saw {topic} {time.monotonic() - start:.3f} s after start', flush=True)
                return 0
            time.sleep(0.01)
        print(f'no publisher of {topic} within {limit:g} s', flush=True)
        return 1
    finally:
        node.destroy_node()
        ros.try_shutdown()


if __name__ == '__main__':
    sys.exit(main())
