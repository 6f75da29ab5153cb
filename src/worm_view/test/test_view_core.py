"""The view's pure parts, each without ROS or a server.

Config, names and allowlist, topic plans, the joint CDR reader, the scene's frames, the command
gate, schemas and the shipped layout.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from worm_dds.typestore import typestore
from worm_description.robot import default_robot
from worm_view.channels import Offered, plan_topics
from worm_view.config import ViewConfig
from worm_view.errors import LayoutError, ViewParameterError
from worm_view.joint_cdr import JointStateCdrError, read_joint_state
from worm_view.layout import layout_json, SHIPPED, write_layout
from worm_view.scene import chain_frames, Scene
from worm_view.schemas import check_cdr, definition
from worm_view.server import ClientCommand, CommandGate
from worm_view.topics import Allowlist, resolve


def joint_state_cdr(names: list[str], positions: list[float], sec: int = 5,
                    nanosec: int = 6, frame: str = 'f') -> bytes:
    store = typestore()
    msg = store.types['sensor_msgs/msg/JointState'](
        header=store.types['std_msgs/msg/Header'](
            stamp=store.types['builtin_interfaces/msg/Time'](sec=sec, nanosec=nanosec),
            frame_id=frame),
        name=names, position=np.array(positions, dtype=float), velocity=np.array([]),
        effort=np.array([]))
    return bytes(store.serialize_cdr(msg, 'sensor_msgs/msg/JointState'))


@pytest.mark.parametrize('field, value, match', [
    ('port', 70000, 'port 70000'), ('host', '', 'host'), ('namespace', 'worm', 'namespace'),
    ('topics', ('bad name',), 'not a valid ROS 2 topic'), ('topics', (), 'names no topic'),
    ('twin_offset', math.nan, 'twin_offset'), ('max_client_message', 10, 'max_client_message'),
    ('backlog', 0, 'backlog'), ('discovery_period', 0.0, 'discovery_period'),
])
def test_config_refuses_a_bad_value_naming_it(field, value, match) -> None:
    with pytest.raises(ViewParameterError, match=match):
        ViewConfig(**{field: value})


def test_relative_names_live_under_the_namespace_and_absolute_ones_stay() -> None:
    assert resolve('twin/joint_states', '/worm') == '/worm/twin/joint_states'
    assert resolve('/tf', '/worm') == '/tf'
    assert resolve('range', '/') == '/range'


def test_the_allowlist_refuses_other_topics_types_and_encodings() -> None:
    allow = Allowlist(('gait/command',), '/worm')
    assert allow.check('/worm/gait/command', 'cdr', 'worm_msgs/msg/GaitCommand') is None
    assert allow.check('/worm/gait/command', 'cdr', 'worm_msgs/GaitCommand') is None
    assert 'not on the publish allowlist' in allow.check('/worm/joint_commands', 'cdr', 'x')
    assert 'carries worm_msgs' in allow.check('/worm/gait/command', 'cdr', 'std_msgs/msg/String')
    assert 'only cdr' in allow.check('/worm/gait/command', 'json', 'worm_msgs/msg/GaitCommand')


def test_an_allowlisted_topic_of_unknown_type_asks_the_graph() -> None:
    graph = {'/worm/x': 'std_msgs/msg/String'}
    allow = Allowlist(('x', '/y=std_msgs/msg/Bool'), '/worm', graph.get)
    assert allow.check('/worm/x', 'cdr', 'std_msgs/msg/String') is None
    assert allow.type_of('/y') == 'std_msgs/msg/Bool'
    with pytest.raises(ViewParameterError, match='is not a message type'):
        Allowlist(('z=nonsense',), '/worm')


def test_topics_are_planned_once_published_with_qos_every_publisher_matches() -> None:
    graph = {'/a': ['std_msgs/msg/String'], '/b': ['std_msgs/msg/String'],
             '/c': ['no_pkg/msg/Nope'], '/d': ['std_msgs/msg/String']}
    offered = {'/a': [Offered(True, True), Offered(False, True)], '/b': [Offered(True, True)],
               '/c': [Offered(True, False)], '/d': []}
    plans, reasons = plan_topics(['/a', '/b', '/c', '/d', '/e'], {'/b'}, graph,
                                 lambda t: offered[t], lambda ty: ty.startswith('std_msgs'))
    assert [(p.topic, p.reliable, p.transient_local) for p in plans] == [('/a', False, True)]
    assert reasons == ['/c: type no_pkg/msg/Nope is not in the type store: not served']


def test_the_joint_reader_equals_rosbags_for_a_joint_state() -> None:
    sample = read_joint_state(joint_state_cdr(['joint_1', 'j2'], [0.5, -1.25], 7, 8))
    assert sample.stamp_ns == 7_000_000_008
    assert sample.positions == {'joint_1': 0.5, 'j2': -1.25}


@pytest.mark.parametrize('cut', [3, 12, 30, -12])
def test_the_joint_reader_refuses_truncated_bytes(cut) -> None:
    data = joint_state_cdr(['joint_1'], [0.5])
    with pytest.raises(JointStateCdrError):
        read_joint_state(data[:cut])


def test_the_scene_places_each_link_at_the_pitch_turned_about_y() -> None:
    robot = default_robot()
    frames = chain_frames(robot, {'joint_1': math.pi / 2}, 'twin/', 0.15)
    root, first = frames[0], frames[1]
    assert (root.parent, root.child) == ('world', 'twin/link_1')
    assert root.translation[1] == 0.15
    assert (first.parent, first.child) == ('twin/link_1', 'twin/link_2')
    assert first.translation == (-robot.pitch, 0.0, 0.0)
    assert first.rotation == pytest.approx((0.0, math.sqrt(0.5), 0.0, math.sqrt(0.5)))
    assert frames[2].rotation == (0.0, 0.0, 0.0, 1.0)           # joint_2 unknown: 0
    assert frames[-1].child == 'twin/range_link'
    assert len(frames) == robot.n_joints + 2


def test_the_scene_keeps_the_last_angle_of_a_joint_a_message_leaves_out() -> None:
    scene = Scene(0.1)
    scene.update('robot', {'joint_1': 0.4, 'joint_2': 0.2})
    frames = scene.update('robot', {'joint_2': 0.0, 'joint_3': math.nan})
    assert frames[1].rotation[1] == pytest.approx(math.sin(0.2))
    assert frames[2].rotation == pytest.approx((0, 0, 0, 1))
    assert frames[3].rotation == (0.0, 0.0, 0.0, 1.0)
    assert frames[0].child == 'link_1'


def test_the_gate_forwards_only_allowed_checked_messages_of_its_size() -> None:
    gate = CommandGate(Allowlist(('gait/command',), '/worm'), 64,
                       check=lambda ty, data: None if data.startswith(b'ok') else 'bad')
    assert gate.advertise(1, 5, '/worm/gait/command', 'cdr', 'worm_msgs/msg/GaitCommand') is None
    assert gate.advertise(1, 6, '/worm/joint_commands', 'cdr', 'sensor_msgs/msg/JointState')
    assert gate.message(1, 5, b'ok') == ClientCommand('/worm/gait/command',
                                                      'worm_msgs/msg/GaitCommand', b'ok')
    assert gate.message(1, 5, b'no') == 'a message to /worm/gait/command: bad'
    assert 'over the 64-byte limit' in str(gate.message(1, 5, b'ok' + b'x' * 63))
    assert 'not allowed' in str(gate.message(1, 6, b'ok'))
    assert 'never advertised' in str(gate.message(2, 5, b'ok'))  # another client's id
    gate.unadvertise(1, 5)
    assert 'never advertised' in str(gate.message(1, 5, b'ok'))


def test_a_schema_carries_its_dependencies_and_bad_cdr_is_named() -> None:
    text = definition('worm_msgs/msg/TwinDivergence')
    assert text.startswith('std_msgs/Header header')
    assert '\nMSG: builtin_interfaces/Time\n' in text
    with pytest.raises(KeyError):
        definition('no_pkg/msg/Nope')
    assert check_cdr('sensor_msgs/msg/JointState', joint_state_cdr(['a'], [1.0])) is None
    assert 'not plain CDR' in str(check_cdr('sensor_msgs/msg/JointState', b'\x01\x00\x00\x00'))


def test_the_shipped_layout_is_the_generated_one_and_names_the_scene_and_plots() -> None:
    assert SHIPPED.read_text() == layout_json('/worm')
    text = layout_json('/robot')
    assert '/robot/twin/divergence.error[4]' in text and '/robot/range.range' in text
    doc = json.loads(text)
    scene = doc['content']['items'][0]['content']
    layers = scene['config']['layers']
    assert layers['twin']['framePrefix'] == 'twin/'
    assert layers['robot']['url'] == layers['twin']['url'] == 'package://worm_sim/urdf/worm.urdf'


def test_write_layout_names_a_bad_path(tmp_path: Path) -> None:
    assert json.loads(write_layout(tmp_path / 'w.json').read_text())['version'] == 1
    with pytest.raises(LayoutError, match='is a folder'):
        write_layout(tmp_path)
    with pytest.raises(LayoutError, match='cannot write the layout'):
        write_layout(tmp_path / 'missing' / 'w.json')
