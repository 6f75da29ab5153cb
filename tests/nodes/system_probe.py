"""
Test node for the system tests: prints the system's topics as JSON lines, publishes orders.

Parameter ``topics`` (string array) picks what it prints, from: ``joint_states``,
``twin/joint_states``, ``joint_commands``, ``controller/state``, ``gait/status``, ``odom``,
``twin/odom``, ``range``, ``/diagnostics`` (default: all). Each line has ``topic`` and ``t``, the
receive time on ``time.monotonic()`` (one clock for every process of the host, so a test can time
events against the signals it sends); a ``/diagnostics`` array gives one line per status.

If a FIFO path is the first argument, every JSON line written to it is published:
``{"gait": {action, step_length, ...}}`` on ``gait/command`` (reliable, transient local, depth 1)
or ``{"joints": {"topic": ..., "name": [...], "position": [...], "velocity": [...]}}`` as a
sensor_msgs/JointState on that topic (``joint_commands`` or ``joint_setpoints``), once at least
``"subscribers"`` (default 1) subscriptions have matched; then ``{"published": order}`` is printed.
"""

import json
import sys
import threading
import time

from orders import spin_with_orders

from worm_common import messages, ros


def _stamp(msg) -> float:
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


def _joints(msg) -> dict:
    return {'stamp': _stamp(msg), 'name': list(msg.name), 'position': list(msg.position)}


def _controller(msg) -> dict:
    return {'stale': bool(msg.stale), 'desired': list(msg.desired),
            'measured': list(msg.measured), 'output': list(msg.output)}


def _status(msg) -> dict:
    return {'state': int(msg.state), 'cycle': int(msg.cycle), 'phase': msg.phase,
            'phase_progress': msg.phase_progress, 'step_length': msg.step_length,
            'reason': msg.reason}


def _odom(msg) -> dict:
    p = msg.pose.pose.position
    return {'stamp': _stamp(msg), 'x': p.x, 'y': p.y, 'z': p.z}


def _range(msg) -> dict:
    return {'stamp': _stamp(msg), 'range': msg.range}


#: topic -> (message class, record fields of a message)
TOPICS = {
    'joint_states': (messages.JointState, _joints),
    'twin/joint_states': (messages.JointState, _joints),
    'joint_commands': (messages.JointState, _joints),
    'controller/state': (messages.ControllerState, _controller),
    'gait/status': (messages.GaitStatus, _status),
    'odom': (messages.Odometry, _odom),
    'twin/odom': (messages.Odometry, _odom),
    'range': (messages.Range, _range),
}


class SystemProbe(ros.Node):
    def __init__(self) -> None:
        super().__init__('system_probe')
        chosen = self.declare_parameter('topics', [*TOPICS, '/diagnostics']).value
        self.lock = threading.Lock()
        for topic in chosen:
            if topic == '/diagnostics':
                self.create_subscription(messages.DiagnosticArray, topic, self.on_diagnostics,
                                         50)
                continue
            cls, fields = TOPICS[topic]
            qos = ros.qos_profile_sensor_data if topic == 'range' else 50
            self.create_subscription(cls, topic, lambda m, t=topic, f=fields: self.emit(
                {'topic': t, **f(m)}), qos)
        latched = ros.QoSProfile(depth=1, reliability=ros.ReliabilityPolicy.RELIABLE,
                                 durability=ros.DurabilityPolicy.TRANSIENT_LOCAL)
        self.gait_pub = self.create_publisher(messages.GaitCommand, 'gait/command', latched)
        self.joint_pubs = {t: self.create_publisher(messages.JointState, t, 10)
                           for t in ('joint_commands', 'joint_setpoints')}
        self.emit({'probe': 'up', 'topics': list(chosen)})

    def emit(self, record: dict) -> None:
        record['t'] = time.monotonic()
        with self.lock:
            print(json.dumps(record), flush=True)

    def on_diagnostics(self, msg) -> None:
        for s in msg.status:
            level = s.level[0] if isinstance(s.level, bytes) else int(s.level)
            self.emit({'topic': '/diagnostics', 'name': s.name, 'level': level,
                       'message': s.message, 'values': {kv.key: kv.value for kv in s.values}})

    def publish(self, order: dict) -> None:
        if 'gait' in order:
            pub, msg = self.gait_pub, messages.GaitCommand(**order['gait'])
        else:
            spec = dict(order['joints'])
            pub = self.joint_pubs[spec.pop('topic')]
            msg = messages.JointState(**spec)
        msg.header.stamp = self.get_clock().now().to_msg()
        deadline = time.monotonic() + 5.0
        while (pub.get_subscription_count() < order.get('subscribers', 1)
               and time.monotonic() < deadline):
            time.sleep(0.02)        # discovery of the subscribers, bounded
        pub.publish(msg)
        self.emit({'published': order, 'subscribers': pub.get_subscription_count()})


def main(args=None) -> None:
    spin_with_orders(SystemProbe, lambda node, line: node.publish(json.loads(line)), args)


if __name__ == '__main__':
    main(sys.argv)
