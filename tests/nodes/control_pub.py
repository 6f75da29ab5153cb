"""
Test node: publishes sensor_msgs/JointState on ``topic`` at ``rate`` (setpoints or states).

Parameters: ``names`` (default: the robot's joints), ``position``, ``velocity`` (empty = none),
``count`` (stop after this many messages, keep running; 0 = never stop) and ``bad``: kinds of
malformed message to send in turn instead of good ones (``nan_position``: a NaN, ``unknown_name``:
an unknown joint name, ``short_position``: one position fewer than names). Publishing starts once a
subscriber has matched; every 10th message it prints ``sent N``.
"""

import math
import sys

from worm_common import messages, ros
from worm_common.node_main import spin_node
from worm_description.robot import default_robot


class ControlPub(ros.Node):
    def __init__(self) -> None:
        super().__init__('control_pub')
        self.topic = self.declare_parameter('topic', 'joint_states').value
        rate = self.declare_parameter('rate', 50.0).value
        self.names = list(self.declare_parameter('names', list(default_robot().joint_names))
                          .value)
        self.position = [float(v) for v in self.declare_parameter(
            'position', [0.0] * len(self.names)).value]
        self.velocity = [float(v) for v in self.declare_parameter(
            'velocity', ros.Parameter.Type.DOUBLE_ARRAY).value or []]
        self.count_limit = self.declare_parameter('count', 0).value
        self.bad = [b for b in self.declare_parameter('bad', ['']).value if b]
        self.pub = self.create_publisher(messages.JointState, self.topic, 10)
        self.sent = 0
        self.timer = self.create_timer(1.0 / rate, self.tick)
        self.get_logger().info(f'control_pub up on {self.pub.topic_name}: {self.names} '
                               f'{self.position} bad {self.bad}')

    def message(self):
        names, position = list(self.names), list(self.position)
        kind = self.bad[self.sent % len(self.bad)] if self.bad else ''
        if kind == 'nan_position':
            position[1] = math.nan
        elif kind == 'unknown_name':
            names[-1] = 'joint_9'
        elif kind == 'short_position':
            position = position[:-1]
        msg = messages.JointState(name=names, position=position, velocity=list(self.velocity))
        msg.header.stamp = self.get_clock().now().to_msg()
        return msg

    def tick(self) -> None:
        if self.pub.get_subscription_count() == 0:
            return
        if self.count_limit and self.sent >= self.count_limit:
            return
        self.pub.publish(self.message())
        self.sent += 1
        if self.sent % 10 == 0 or self.sent == self.count_limit:
            print(f'sent {self.sent}', flush=True)


def main(args=None) -> None:
    spin_node(ControlPub, args)


if __name__ == '__main__':
    main(sys.argv)
