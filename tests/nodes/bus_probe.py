"""
Test node: prints joint_states, servo_states and /diagnostics as JSON lines.

Each line has ``topic`` and ``t``, the receive time on ``time.monotonic()`` (the same clock in
every process of the host, so a test can time events against signals it sends).
"""

import json
import sys
import time

from worm_common import messages, ros
from worm_common.node_main import spin_node


def _stamp(msg) -> float:
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


class BusProbe(ros.Node):
    def __init__(self) -> None:
        super().__init__('bus_probe')
        self.create_subscription(messages.JointState, 'joint_states', self.on_joints, 10)
        self.create_subscription(messages.ServoStates, 'servo_states', self.on_servos, 10)
        self.create_subscription(messages.DiagnosticArray, '/diagnostics', self.on_diagnostics,
                                 10)
        self.get_logger().info('bus_probe up')

    def on_joints(self, msg) -> None:
        self.emit({'topic': 'joint_states', 'stamp': _stamp(msg), 'name': list(msg.name),
                   'position': list(msg.position), 'velocity': list(msg.velocity)})

    def on_servos(self, msg) -> None:
        self.emit({'topic': 'servo_states', 'stamp': _stamp(msg), 'servos': [
            {'id': s.id, 'joint': s.joint, 'position_units': s.position_units,
             'position': s.position, 'temperature': s.temperature, 'voltage': s.voltage,
             'loaded': bool(s.loaded), 'mode': s.mode, 'responding': bool(s.responding),
             'timeouts': s.timeouts, 'bad_replies': s.bad_replies, 'fault': s.fault}
            for s in msg.servos]})

    def on_diagnostics(self, msg) -> None:
        statuses = {}
        for s in msg.status:
            level = s.level[0] if isinstance(s.level, bytes) else int(s.level)
            statuses[s.name] = {'level': level, 'message': s.message,
                                'hardware_id': s.hardware_id,
                                'values': {kv.key: kv.value for kv in s.values}}
        self.emit({'topic': '/diagnostics', 'status': statuses})

    @staticmethod
    def emit(record: dict) -> None:
        record['t'] = time.monotonic()
        print(json.dumps(record), flush=True)


def main(args=None) -> None:
    spin_node(BusProbe, args)


if __name__ == '__main__':
    main(sys.argv)
