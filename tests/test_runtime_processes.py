"""The runtime across processes: pub/sub, parameters, remaps, QoS, domains, signals."""

from __future__ import annotations

from pathlib import Path
import signal
import sys

import pytest

from tests.support import ProcessGroup


NODES = Path(__file__).parent / 'nodes'
TALKER = NODES / 'talker.py'
LISTENER = NODES / 'listener.py'


def test_joint_states_flow_between_two_processes(procs: ProcessGroup) -> None:
    procs.python('talker', TALKER)
    listener = procs.python('listener', LISTENER)
    m = listener.wait_for(r"heard \['joint_1', 'joint_2'\] \[(\d+)\.0, \d+\.0\]")
    first = int(m.group(1))
    listener.wait_for(rf'heard .* \[{first + 3}\.0')


def test_parameters_come_from_dash_p_and_params_file(procs: ProcessGroup,
                                                    tmp_path: Path) -> None:
    params = tmp_path / 'params.yaml'
    params.write_text('/**:\n  ros__parameters:\n    rate: 50.0\n'
                      'talker:\n  ros__parameters:\n    names: [a, b, c]\n')
    talker = procs.python('talker', TALKER, '--ros-args', '--params-file', str(params),
                          '-p', 'rate:=40.0')
    talker.wait_for(r"talker up: rate 40.0 names \['a', 'b', 'c'\]")


def test_remap_and_namespace_move_the_topic(procs: ProcessGroup) -> None:
    procs.python('talker', TALKER, '--ros-args', '-r', '__ns:=/robot', '-r',
                 'joint_states:=measured')
    listener = procs.python('listener', LISTENER, '--ros-args', '-r',
                            'joint_states:=/robot/measured')
    listener.wait_for('listener up on /robot/measured')
    listener.wait_for(r"heard \['joint_1'")


def test_reliable_listener_ignores_best_effort_talker(procs: ProcessGroup) -> None:
    procs.python('talker', TALKER, '--ros-args', '-p', 'reliable:=false')
    mismatched = procs.python('reliable', LISTENER, '--ros-args', '-r', '__node:=reliable')
    matched = procs.python('best_effort', LISTENER, '--ros-args', '-r', '__node:=best_effort',
                           '-p', 'reliable:=false')
    matched.wait_for(r'heard .* \[5\.0')
    assert not [line for line in mismatched.lines if line.startswith('heard')]


def test_transient_local_listener_gets_latched_history(procs: ProcessGroup) -> None:
    talker = procs.python('talker', TALKER, '--ros-args', '-p', 'latched:=true',
                          '-p', 'rate:=2.0')
    talker.wait_for('talker up')
    listener = procs.python('late', LISTENER, '--ros-args', '-p', 'latched:=true')
    listener.wait_for(r'heard .* \[0\.0')


def test_domains_are_isolated(procs: ProcessGroup) -> None:
    other = str(int(procs.env['ROS_DOMAIN_ID']) % 100 + 101)
    procs.python('talker', TALKER, ROS_DOMAIN_ID=other)
    listener = procs.python('listener', LISTENER)
    same = procs.python('same', LISTENER, '--ros-args', '-r', '__node:=same',
                        ROS_DOMAIN_ID=other)
    same.wait_for('heard')
    assert not [line for line in listener.lines if line.startswith('heard')]


@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM])
def test_node_exits_zero_on_signal_after_shutdown_hooks(procs: ProcessGroup, sig: int) -> None:
    talker = procs.python('talker', TALKER)
    procs.python('listener', LISTENER).wait_for('heard')  # the talker is spinning
    talker.signal(sig)
    assert talker.wait() == 0
    assert 'talker shutting down after' in talker.output
    assert 'Traceback' not in talker.output


NODE_LISTER = '''
import time
from worm_common import ros
ros.init(args=[])
node = ros.Node('lister')
end = time.monotonic() + 15
while time.monotonic() < end:
    names = node.get_node_names_and_namespaces()
    if ('talker', '/robot') in names:
        break
    ros.spin_once(node, timeout_sec=0.1)
print('nodes', sorted(names))
node.destroy_node()
ros.try_shutdown()
'''


def test_nodes_of_another_process_are_listed_from_ros_discovery_info(
        procs: ProcessGroup) -> None:
    procs.python('talker', TALKER, '--ros-args', '-r', '__ns:=/robot').wait_for('talker up')
    lister = procs.start('lister', [sys.executable, '-c', NODE_LISTER])
    lister.wait_for(r"nodes .*\('talker', '/robot'\)")
