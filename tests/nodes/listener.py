"""Test node: prints every JointState received on ``joint_states``."""

import sys

from worm_common import messages, ros
from worm_common.node_main import spin_node


class Listener(ros.Node):
    def __init__(self) -> None:
        super().__init__('listener')
        reliable = self.declare_parameter('reliable', True).value
        latched = self.declare_parameter('latched', False).value
        qos = ros.QoSProfile(
            depth=10,
            reliability=(ros.ReliabilityPolicy.RELIABLE if reliable
                         else ros.ReliabilityPolicy.BEST_EFFORT),
            durability=(ros.DurabilityPolicy.TRANSIENT_LOCAL if latched
                        else ros.DurabilityPolicy.VOLATILE))
        self.sub = self.create_subscription(messages.JointState, 'joint_states', self.on_msg, qos)
        self.get_logger().info(f'listener up on {self.sub.topic_name}')

    def on_msg(self, msg) -> None:
        print(f'heard {list(msg.name)} {list(msg.position)}', flush=True)


def main(args=None) -> None:
    spin_node(Listener, args)


if __name__ == '__main__':
    main(sys.argv)
