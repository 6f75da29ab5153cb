"""Test node: publishes JointState on ``joint_states`` with QoS and rate from parameters."""

import sys

from worm_common import messages, ros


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


def main(args=None) -> None:
    ros.init(args=args)
    node = None
    try:
        node = Talker()
        ros.spin(node)
    except (KeyboardInterrupt, ros.ExternalShutdownException):
        pass
    except Exception:
        if ros.ok():
            raise  # after shutdown (a publish racing SIGTERM under rclpy) it is no error
    finally:
        if node is not None:
            node.get_logger().info(f'talker shutting down after {node.count} messages')
            node.destroy_node()
        ros.try_shutdown()


if __name__ == '__main__':
    main(sys.argv)
