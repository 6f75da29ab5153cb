"""
Test node for the planner: prints setpoints and status as JSON lines, publishes what it is told.

Every ``joint_setpoints`` message is printed as ``{"topic": "joint_setpoints", "stamp": ns,
"name": [...], "position": [...], "velocity": [...]}`` and every ``gait/status`` as
``{"topic": "gait/status", "state": ..., ...}``. If a FIFO path is given as the first argument,
each JSON line written to it is published: ``{"command": {action, step_length, ...}}`` on
``gait/command`` (reliable, transient local, depth 1), ``{"range": metres}`` on ``range`` or
``{"clock": [seconds, ...]}`` on ``/clock`` (each time in turn, one every 5 ms of wall time).
"""

import json
import math
import sys
import threading
import time

from orders import spin_with_orders

from worm_common import messages, ros


class GaitProbe(ros.Node):
    def __init__(self) -> None:
        super().__init__('gait_probe')
        latched = ros.QoSProfile(depth=1, reliability=ros.ReliabilityPolicy.RELIABLE,
                                 durability=ros.DurabilityPolicy.TRANSIENT_LOCAL)
        self.command_pub = self.create_publisher(messages.GaitCommand, 'gait/command', latched)
        self.clock_pub = self.create_publisher(messages.Clock, '/clock', 10)
        self.range_pub = self.create_publisher(messages.Range, 'range',
                                               ros.qos_profile_sensor_data)
        self.create_subscription(messages.JointState, 'joint_setpoints', self.on_setpoint, 100)
        self.create_subscription(messages.GaitStatus, 'gait/status', self.on_status, 100)
        self.lock = threading.Lock()
        print(json.dumps({'probe': 'up'}), flush=True)

    def emit(self, record: dict) -> None:
        with self.lock:
            print(json.dumps(record), flush=True)

    def on_setpoint(self, msg) -> None:
        stamp = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
        self.emit({'topic': 'joint_setpoints', 'stamp': stamp, 'name': list(msg.name),
                   'position': list(msg.position), 'velocity': list(msg.velocity)})

    def on_status(self, msg) -> None:
        self.emit({'topic': 'gait/status', 'state': int(msg.state), 'cycle': int(msg.cycle),
                   'cycles_requested': int(msg.cycles_requested), 'phase': msg.phase,
                   'phase_progress': msg.phase_progress, 'hump_angle': msg.hump_angle,
                   'step_length': msg.step_length, 'reason': msg.reason})

    def publish(self, line: str) -> None:
        order = json.loads(line)
        if 'command' in order:
            msg = messages.GaitCommand(**order['command'])
            msg.header.stamp = self.get_clock().now().to_msg()
            self.command_pub.publish(msg)
        if 'range' in order:
            msg = messages.Range(range=float(order['range']), min_range=0.02, max_range=4.0,
                                 field_of_view=math.radians(15.0), radiation_type=0)
            msg.header.stamp = self.get_clock().now().to_msg()
            msg.header.frame_id = 'range_link'
            self.range_pub.publish(msg)
        for seconds in order.get('clock', []):
            msg = messages.Clock()
            msg.clock.sec, msg.clock.nanosec = int(seconds), round(seconds % 1 * 1e9)
            self.clock_pub.publish(msg)
            time.sleep(0.005)       # pacing, so the planner's timer sees each step
        self.emit({'published': order})


def main(args=None) -> None:
    spin_with_orders(GaitProbe, lambda node, line: node.publish(line), args)


if __name__ == '__main__':
    main(sys.argv)
