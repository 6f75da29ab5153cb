"""
Test node for the twin: publishes commands and "hardware" joint states, prints what comes back.

Parameters: ``command`` (positions published on ``joint_commands``), ``hardware`` (positions
published on ``joint_states``, zero velocity), ``names`` (joint names of both; default the
robot's), ``rate`` [Hz] of both, ``period`` [s] (each topic is printed at most this often;
/diagnostics always). Every record is one JSON line with ``topic`` and ``wall`` (monotonic s).
"""

import json
import math
import sys
import time

from worm_common import messages, ros
from worm_common.node_main import spin_node


NAMES = ['joint_1', 'joint_2', 'joint_3', 'joint_4', 'joint_5']


def stamp_ns(header) -> int:
    return header.stamp.sec * 1_000_000_000 + header.stamp.nanosec


def level_of(value) -> int:
    return value[0] if isinstance(value, (bytes, bytearray)) else int(value)


class SimProbe(ros.Node):
    def __init__(self) -> None:
        super().__init__('sim_probe')
        self.command = list(self.declare_parameter('command', [0.0]).value)
        self.hardware = list(self.declare_parameter('hardware', [0.0]).value)
        self.names = list(self.declare_parameter('names', NAMES).value)
        rate = self.declare_parameter('rate', 50.0).value
        self.period = self.declare_parameter('period', 0.1).value
        self.send_command = len(self.command) == len(self.names)
        self.send_hardware = len(self.hardware) == len(self.names)
        self.command_pub = self.create_publisher(messages.JointState, 'joint_commands', 10)
        self.hardware_pub = self.create_publisher(messages.JointState, 'joint_states', 10)
        self.last: dict[str, float] = {}
        subs = [('twin/joint_states', messages.JointState, self.on_joints),
                ('odom', messages.Odometry, self.on_odom),
                ('twin/odom', messages.Odometry, self.on_odom),
                ('twin/divergence', messages.TwinDivergence, self.on_divergence),
                ('/tf', messages.TFMessage, self.on_tf),
                ('/clock', messages.Clock, self.on_clock),
                ('/diagnostics', messages.DiagnosticArray, self.on_diagnostics)]
        if not self.send_hardware:
            subs.append(('joint_states', messages.JointState, self.on_joints))
        for topic, kind, cb in subs:
            self.create_subscription(kind, topic, lambda m, t=topic, c=cb: c(t, m), 10)
        self.create_subscription(messages.Range, 'range', lambda m: self.on_range('range', m),
                                 ros.qos_profile_sensor_data)
        self.create_timer(1.0 / rate, self.tick)
        self.emit('probe', {'up': True})

    def emit(self, topic: str, record: dict, throttle: bool = False) -> None:
        now = time.monotonic()
        if throttle and now - self.last.get(topic, -math.inf) < self.period:
            return
        self.last[topic] = now
        print(json.dumps({'topic': topic, 'wall': now, **record}), flush=True)

    def joint_msg(self, positions) -> object:
        msg = messages.JointState(name=list(self.names), position=[float(v) for v in positions],
                                  velocity=[0.0] * len(positions))
        msg.header.stamp = self.get_clock().now().to_msg()
        return msg

    def tick(self) -> None:
        if self.send_command:
            self.command_pub.publish(self.joint_msg(self.command))
        if self.send_hardware:
            self.hardware_pub.publish(self.joint_msg(self.hardware))

    def on_joints(self, topic, msg) -> None:
        self.emit(topic, {'stamp': stamp_ns(msg.header), 'name': list(msg.name),
                          'position': list(msg.position), 'velocity': list(msg.velocity)}, True)

    def on_odom(self, topic, msg) -> None:
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        self.emit(topic, {'stamp': stamp_ns(msg.header), 'frame_id': msg.header.frame_id,
                          'child_frame_id': msg.child_frame_id, 'position': [p.x, p.y, p.z],
                          'orientation': [q.x, q.y, q.z, q.w]}, True)

    def on_range(self, topic, msg) -> None:
        self.emit(topic, {'stamp': stamp_ns(msg.header), 'frame_id': msg.header.frame_id,
                          'range': msg.range, 'field_of_view': msg.field_of_view,
                          'min_range': msg.min_range, 'max_range': msg.max_range,
                          'radiation_type': int(msg.radiation_type)}, True)

    def on_divergence(self, topic, msg) -> None:
        self.emit(topic, {'name': list(msg.name), 'error': list(msg.error),
                          'rms': list(msg.rms), 'rms_total': msg.rms_total,
                          'max_total': msg.max_total, 'lag': msg.lag, 'window': msg.window,
                          'keeping_time': msg.keeping_time,
                          'real_time_factor': msg.real_time_factor, 'dropped': msg.dropped},
                  True)

    def on_tf(self, topic, msg) -> None:
        for t in msg.transforms:
            self.emit(topic, {'frame_id': t.header.frame_id, 'child_frame_id': t.child_frame_id,
                              'translation': [t.transform.translation.x,
                                              t.transform.translation.y,
                                              t.transform.translation.z]}, True)

    def on_clock(self, topic, msg) -> None:
        self.emit(topic, {'ns': msg.clock.sec * 1_000_000_000 + msg.clock.nanosec}, True)

    def on_diagnostics(self, topic, msg) -> None:
        self.emit(topic, {'status': [
            {'name': s.name, 'level': level_of(s.level), 'message': s.message,
             'values': {kv.key: kv.value for kv in s.values}} for s in msg.status]})


def main(args=None) -> None:
    spin_node(SimProbe, args)


if __name__ == '__main__':
    main(sys.argv)
