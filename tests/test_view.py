"""
The view node as a process, through a Foxglove protocol client (tests/test_view_server.py).

Every robot topic advertised with its ros2msg schema once published, CDR that decodes to what
was published, the URDF, a gait started from the browser, commands off the allowlist refused,
bad clients, a port in use.
"""

from __future__ import annotations

from pathlib import Path
import re
import socket
from typing import Any

import pytest

from tests.support import Proc, ProcessGroup
from tests.test_view_server import FoxgloveClient, gait_command_cdr
from worm_dds.typestore import typestore
from worm_view.assets import URDF_URI
from worm_view.topics import DEFAULT_TOPICS, resolve


TALKER = '''
import sys
from worm_common import messages, ros
from worm_common.node_main import spin_node

TOPICS = {TOPICS!r}


class Talker(ros.Node):
    def __init__(self):
        super().__init__('view_talker', namespace='/worm')
        self.pubs = [(self.create_publisher(messages.get(t), n, 10), t) for n, t in TOPICS]
        self.create_timer(0.1, self.tick)

    def tick(self):
        for pub, type_name in self.pubs:
            msg = messages.get(type_name)()
            if hasattr(msg, 'header'):
                msg.header.frame_id = 'view-test'
            if type_name == 'sensor_msgs/msg/JointState':
                msg.name = ['joint_1', 'joint_2']
                msg.position = [0.25, -0.5]
            if type_name == 'tf2_msgs/msg/TFMessage':
                t = messages.TransformStamped(child_frame_id='view-test')
                msg.transforms = [t]
            pub.publish(msg)


spin_node(Talker, sys.argv)
'''
#: What the talker publishes: everything but the planner's topics (it runs beside it).
TYPES = {'joint_states': 'sensor_msgs/msg/JointState',
         'twin/joint_states': 'sensor_msgs/msg/JointState',
         'joint_commands': 'sensor_msgs/msg/JointState', 'range': 'sensor_msgs/msg/Range',
         'odom': 'nav_msgs/msg/Odometry', 'twin/odom': 'nav_msgs/msg/Odometry',
         '/tf': 'tf2_msgs/msg/TFMessage', '/diagnostics': 'diagnostic_msgs/msg/DiagnosticArray',
         'controller/state': 'worm_msgs/msg/ControllerState',
         'twin/divergence': 'worm_msgs/msg/TwinDivergence',
         'servo_states': 'worm_msgs/msg/ServoStates'}
PLANNER = {'joint_setpoints': 'sensor_msgs/msg/JointState',
           'gait/status': 'worm_msgs/msg/GaitStatus'}
ALL = {resolve(t, '/worm'): ty for t, ty in {**TYPES, **PLANNER}.items()}


def start_view(procs: ProcessGroup, *params: str, name: str = 'view') -> tuple[Proc, str]:
    args = [a for p in params for a in ('-p', p)]
    view = procs.worm(name, 'run', 'worm_view', 'view', '--ros-args', '-p', 'port:=0', *args)
    found = view.wait_for(r'view up: (ws://127\.0\.0\.1:\d+)', timeout=30)
    return view, found.group(1)


@pytest.fixture
def graph(procs: ProcessGroup, tmp_path: Path) -> Any:
    script = tmp_path / 'talker.py'
    script.write_text(TALKER.replace('{TOPICS!r}', repr(sorted(TYPES.items()))))
    procs.python('talker', script)
    planner = procs.worm('planner', 'run', 'worm_gait', 'planner', '--ros-args',
                         '-r', '__ns:=/worm')
    view, url = start_view(procs)
    return view, url, planner


def connected(url: str) -> FoxgloveClient:
    client = FoxgloveClient(url)
    client.pump(lambda: client.server_info is not None, what='serverInfo')
    return client


def test_every_topic_is_advertised_and_its_messages_decode_to_what_was_published(graph) -> None:
    view, url, _ = graph
    client = connected(url)
    assert set(client.server_info['capabilities']) >= {'clientPublish', 'assets'}
    client.pump(lambda: set(ALL) <= set(client.channels), timeout=30,
                what=f'advertise of {sorted(ALL)}')
    assert {resolve(t, '/worm') for t in DEFAULT_TOPICS} == set(ALL)
    for topic, type_name in ALL.items():
        channel = client.channels[topic]
        assert (channel['schemaName'], channel['schemaEncoding'], channel['encoding']) == \
            (type_name, 'ros2msg', 'cdr'), topic
    subs = {client.subscribe(topic): topic for topic in ALL}
    client.pump(lambda: all(client.payloads(s) for s in subs), timeout=20,
                what='a message on every topic')
    store = typestore()
    for sub, topic in subs.items():
        msg = store.deserialize_cdr(client.payloads(sub)[-1], ALL[topic])
        if topic == '/tf':
            assert msg.transforms[0].child_frame_id == 'view-test'
        elif topic in {resolve(t, '/worm') for t in TYPES} - {'/diagnostics'}:
            assert msg.header.frame_id == 'view-test', topic
        if topic == '/worm/joint_states':
            assert list(msg.name) == ['joint_1', 'joint_2']
            assert list(msg.position) == [0.25, -0.5]
    assert client.fetch_asset(URDF_URI)[2].startswith(b'<?xml')
    assert b'<robot name="worm">' in client.fetch_asset(URDF_URI)[2]
    client.close()


def test_a_gait_command_from_the_browser_starts_a_gait_and_joint_commands_are_refused(
        graph) -> None:
    view, url, planner = graph
    client = connected(url)
    client.pump(lambda: '/worm/gait/status' in client.channels, timeout=30, what='gait/status')
    status_sub = client.subscribe('/worm/gait/status')
    refused = client.advertise('/worm/joint_commands', 'sensor_msgs/msg/JointState')
    view.wait_for('not on the publish allowlist')
    client.publish(refused, b'\x00\x01\x00\x00' + b'\0' * 40)
    view.wait_for('a message to /worm/joint_commands, which is not allowed')
    command = client.advertise('/worm/gait/command', 'worm_msgs/msg/GaitCommand')
    view.wait_for('may publish to /worm/gait/command')
    client.publish(command, gait_command_cdr(cycles=1))
    view.wait_for('published a client message to /worm/gait/command')
    planner.wait_for('gait/command', timeout=20)
    store = typestore()

    def running() -> bool:
        return any(store.deserialize_cdr(p, 'worm_msgs/msg/GaitStatus').state == 1
                   for p in client.payloads(status_sub))
    client.pump(running, timeout=20, what='gait/status RUNNING')
    client.close()


def test_bad_clients_leave_the_view_and_the_graph_up(graph) -> None:
    view, url, _ = graph
    port = int(url.rsplit(':', 1)[1])
    for _ in range(3):
        raw = socket.create_connection(('127.0.0.1', port), timeout=5)
        raw.sendall(b'GET / HTTP/1.1\r\n')
        raw.close()
    bad = connected(url)
    bad.ws.send('{"op": "subscribe", "subscriptions": [{"id": 1, "channelId": 424242}]}')
    bad.ws.send('not json at all')
    view.wait_for('unknown channel: 424242')
    view.wait_for('Invalid message')
    bad.ws.socket.shutdown(socket.SHUT_RDWR)
    bad.ws.socket.close()
    client = connected(url)
    client.pump(lambda: '/worm/joint_states' in client.channels, timeout=30, what='advertise')
    sub = client.subscribe('/worm/joint_states')
    client.pump(lambda: client.payloads(sub), timeout=20, what='joint_states after bad clients')
    client.close()
    assert view.popen.poll() is None


def test_a_port_in_use_ends_the_view_with_one_line_naming_it(procs: ProcessGroup) -> None:
    taken = socket.socket()
    taken.bind(('127.0.0.1', 0))
    taken.listen()
    port = taken.getsockname()[1]
    view = procs.worm('view', 'view', '--port', str(port))
    assert view.wait(timeout=30) == 1
    taken.close()
    lines = [line for line in view.lines if line.strip()]
    errors = [line for line in lines if re.search(r'FATAL|ERROR|Traceback', line)]
    assert len(errors) == 1, lines
    assert f'port {port} on 127.0.0.1 is in use' in errors[0]
