"""Test node: prints every JointState received on ``joint_states``."""

import sys

from worm_common import messages, ros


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
    ros.init(args=args)
    node = None
    try:
        node = Listener()
        ros.spin(node)
    except (KeyboardInterrupt, ros.ExternalShutdownException):
        pass
    except Exception:
        if ros.ok():
            raise  # after shutdown (a publish racing SIGTERM under rclpy) it is no error
    finally:
        if node is not None:
            node.destroy_node()
        ros.try_shutdown()


if __name__ == '__main__':
    main(sys.argv)
