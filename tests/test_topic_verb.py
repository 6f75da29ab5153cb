"""``worm topic`` against running nodes."""

from __future__ import annotations

import json
from pathlib import Path

from tests.support import ProcessGroup


NODES = Path(__file__).parent / 'nodes'


def test_topic_list_shows_a_nodes_topic_with_its_type(procs: ProcessGroup) -> None:
    procs.python('talker', NODES / 'talker.py').wait_for('talker up')
    lister = procs.worm('list', 'topic', 'list', '-t')     # the runtime's default wait
    assert lister.wait() == 0
    assert '/joint_states [sensor_msgs/msg/JointState]' in lister.lines


def test_topic_echo_once_json_prints_one_message(procs: ProcessGroup) -> None:
    procs.python('talker', NODES / 'talker.py', '--ros-args', '-p', 'names:=[a]')
    echo = procs.worm('echo', 'topic', 'echo', '/joint_states', '--once', '--json',
                      '--timeout', '20')
    assert echo.wait(30) == 0
    data = json.loads(echo.wait_for(r'^\{').string)
    assert data['name'] == ['a'] and len(data['position']) == 1


def test_topic_pub_reaches_a_listener(procs: ProcessGroup) -> None:
    listener = procs.python('listener', NODES / 'listener.py')
    listener.wait_for('listener up')
    pub = procs.worm('pub', 'topic', 'pub', '/joint_states', 'sensor_msgs/msg/JointState',
                     '{name: [x, y], position: [1.5, -2.0]}', '--once')
    assert pub.wait(30) == 0
    listener.wait_for(r"heard \['x', 'y'\] \[1\.5, -2\.0\]")


def test_topic_pub_refuses_an_unknown_field(procs: ProcessGroup) -> None:
    pub = procs.worm('pub', 'topic', 'pub', '/x', 'sensor_msgs/msg/JointState',
                     '{nmae: [a]}', '--once')
    assert pub.wait(30) == 1
    pub.wait_for("JointState has no field 'nmae'")


def test_topic_hz_measures_the_talker_rate(procs: ProcessGroup) -> None:
    procs.python('talker', NODES / 'talker.py', '--ros-args', '-p', 'rate:=25.0')
    hz = procs.worm('hz', 'topic', 'hz', '/joint_states', '--count', '2')
    assert hz.wait(30) == 0
    rates = [float(m) for m in (line.split(': ')[1] for line in hz.lines
                                if line.startswith('average rate'))]
    assert rates and all(20.0 < r < 30.0 for r in rates)
