"""Test node: prints joint_commands, controller/state and /diagnostics as JSON lines."""

import json
import sys

from worm_common import messages, ros
from worm_common.node_main import spin_node


def _stamp(msg) -> float:
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


class ControlEcho(ros.Node):
    def __init__(self) -> None:
        super().__init__('control_echo')
        self.create_subscription(messages.JointState, 'joint_commands', self.on_command, 10)
        self.create_subscription(messages.ControllerState, 'controller/state', self.on_state, 10)
        self.create_subscription(messages.DiagnosticArray, '/diagnostics', self.on_diagnostics,
                                 10)
        self.get_logger().info('control_echo up')

    def on_command(self, msg) -> None:
        self.emit({'topic': 'joint_commands', 'stamp': _stamp(msg), 'name': list(msg.name),
                   'position': list(msg.position), 'velocity': list(msg.velocity),
                   'effort': list(msg.effort)})

    def on_state(self, msg) -> None:
        self.emit({'topic': 'controller/state', 'stamp': _stamp(msg),
                   'stamp_ns': msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec,
                   'law': msg.law,
                   'mode': msg.mode, 'name': list(msg.name), 'desired': list(msg.desired),
                   'measured': list(msg.measured), 'error': list(msg.error),
                   'output': list(msg.output), 'stale': bool(msg.stale),
                   'components': {c.name: list(c.values) for c in msg.components}})

    def on_diagnostics(self, msg) -> None:
        for status in msg.status:
            level = status.level
            self.emit({'topic': '/diagnostics', 'name': status.name, 'message': status.message,
                       'level': level[0] if isinstance(level, bytes) else int(level),
                       'values': {kv.key: kv.value for kv in status.values}})

    @staticmethod
    def emit(record: dict) -> None:
        print(json.dumps(record), flush=True)


def main(args=None) -> None:
    spin_node(ControlEcho, args)


if __name__ == '__main__':
    main(sys.argv)
