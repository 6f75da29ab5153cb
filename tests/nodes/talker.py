"""Test node: publishes JointState on ``joint_states`` with QoS and rate from parameters."""

import sys

from worm_common import messages, ros
from worm_common.node_main import spin_node


class Talker(ros.Node):
    def __init__(self) -> None:
        super().__init__('talker')
        rate = self.declare_parameter('rate', 20.0).value
        self.names = self.declare_parameter('names', ['joint_1', 'joint_2']).value
        reliable = self.declare_parameter('reliable', True).value
        latched = self.declare_parameter('latched', False).value
        qos = ros.QoSProfile(
            depth=10,
            reliability=(ros.ReliabilityPolicy.RELIABLE if reliable
                         else ros.ReliabilityPolicy.BEST_EFFORT),
            durability=(ros.DurabilityPolicy.TRANSIENT_LOCAL if latched
                        else ros.DurabilityPolicy.VOLATILE))
        self.pub = self.create_publisher(messages.JointState, 'joint_states', qos)
        self.count = 0
        self.timer = self.create_timer(1.0 / rate, self.tick)
        self.get_logger().info(f'talker up: rate {rate} names {self.names} '
                               f'topic {self.pub.topic_name}')

    def tick(self) -> None:
        msg = messages.JointState(name=list(self.names),
                                  position=[float(self.count)] * len(self.names))
        msg.header.stamp = self.get_clock().now().to_msg()
        self.pub.publish(msg)
        self.count += 1

    def destroy_node(self) -> None:
        """The shutdown hook the signal tests look for."""
        self.get_logger().info(f'talker shutting down after {self.count} messages')
        super().destroy_node()


def main(args=None) -> None:
    spin_node(Talker, args)


if __name__ == '__main__':
    main(sys.argv)
