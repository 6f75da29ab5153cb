"""
Our DDS backend against real ROS 2 Jazzy (rclpy, rmw_cyclonedds_cpp, ros2 CLI, rosbag2).

These run where rclpy imports with worm_msgs built: the venv of ./dev with Jazzy's rclpy from PyPI
(rmw_fastrtps_cpp, so these cross vendors: Fast DDS against the backend's Cyclone DDS), or a
sourced ROS 2 Jazzy with this workspace built; elsewhere they skip. The DDS-side processes get
WORM_RUNTIME=dds and an LD_LIBRARY_PATH without ROS's own Cyclone DDS, so each side uses its own
library, as on two machines.
"""

from __future__ import annotations

import importlib.util
import json
import os
from pathlib import Path
import shutil
import signal
import subprocess
import sys

import pytest

from tests.support import ProcessGroup
from tests.system_support import record_a_talker_without_gaps
from worm_dds.typestore import WORM_MSGS


pytestmark = [pytest.mark.interop, pytest.mark.skipif(
    importlib.util.find_spec('rclpy') is None or importlib.util.find_spec('worm_msgs') is None,
    reason='needs rclpy with worm_msgs built (./dev on Linux x86_64, or a sourced ROS 2 Jazzy)')]
PEER = Path(__file__).parent / 'nodes' / 'interop_peer.py'
SAMPLES = {
    'sensor_msgs/msg/JointState': {'name': ['joint_1', 'joint_2'], 'position': [0.5, -0.25],
                                   'velocity': [1.0, 2.0], 'effort': []},
    'sensor_msgs/msg/Range': {'radiation_type': 0, 'field_of_view': 0.25, 'min_range': 0.02,
                              'max_range': 4.0, 'range': 1.5},
    'worm_msgs/msg/GaitCommand': {'action': 1, 'step_length': 0.02, 'phase_time': 1.0,
                                  'cycles': 3, 'direction': -1, 'stop_distance': 0.1},
    'worm_msgs/msg/GaitStatus': {'state': 1, 'cycle': 2, 'cycles_requested': 3,
                                 'phase': 'A->B', 'phase_progress': 0.5, 'hump_angle': 0.5,
                                 'step_length': 0.02, 'reason': 'ok'},
    'worm_msgs/msg/ControllerState': {
        'law': 'pid', 'mode': 'servo', 'name': ['joint_1'], 'desired': [0.1], 'measured': [0.05],
        'error': [0.05], 'output': [0.12], 'components': [{'name': 'p', 'values': [0.035]}],
        'stale': True},
    'worm_msgs/msg/ControlComponent': {'name': 'i', 'values': [1.0, -1.0]},
    'worm_msgs/msg/TwinDivergence': {'name': ['joint_1'], 'error': [0.01], 'rms': [0.02],
                                     'max_abs': [0.03], 'rms_total': 0.02, 'max_total': 0.03,
                                     'lag': 0.015, 'window': 2.0},
    'worm_msgs/msg/ServoState': {'id': 3, 'joint': 'joint_3', 'position_units': -12,
                                 'position': 0.5, 'temperature': 41, 'voltage': 7.5,
                                 'loaded': True, 'mode': 0, 'responding': True, 'timeouts': 2,
                                 'bad_replies': 1, 'fault': ''},
    'worm_msgs/msg/ServoStates': {'servos': [{'id': 1, 'joint': 'joint_1', 'voltage': 7.25}]},
}


def _dds_env() -> dict[str, str]:
    """Environment for a DDS-backend peer: no folder with ROS's own libddsc on its library path.

    (The PyPI wheels' library folders stay: a peer may hand over to rclpy, as ``worm param``
    does.)
    """
    keep = [p for p in os.environ.get('LD_LIBRARY_PATH', '').split(':')
            if p and not any(Path(p).glob('libddsc.so*'))]
    return {'WORM_RUNTIME': 'dds', 'LD_LIBRARY_PATH': ':'.join(keep)}


def _start(procs: ProcessGroup, name: str, runtime: str, *args: str):
    extra = _dds_env() if runtime == 'dds' else {'WORM_RUNTIME': 'rclpy'}
    proc = procs.start(name, [sys.executable, str(PEER), *args], **extra)
    proc.wait_for(f'ready on {runtime}')
    return proc


def _close(a: dict, b: dict) -> bool:
    if isinstance(a, dict):
        return all(_close(a[k], b[k]) for k in a)
    if isinstance(a, list):
        return len(a) == len(b) and all(_close(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, float):
        return abs(a - b) <= 1e-6 * max(1.0, abs(a))
    return a == b


@pytest.mark.parametrize('type_name', sorted(SAMPLES))
@pytest.mark.parametrize(('sender', 'receiver'), [('dds', 'rclpy'), ('rclpy', 'dds')])
def test_messages_cross_between_rclpy_and_the_dds_backend(
        procs: ProcessGroup, type_name: str, sender: str, receiver: str) -> None:
    topic = '/interop/' + type_name.rsplit('/', 1)[1].lower()
    sub = _start(procs, 'sub', receiver, 'sub', topic, type_name)
    _start(procs, 'pub', sender, 'pub', topic, type_name, json.dumps(SAMPLES[type_name]))
    got = json.loads(sub.wait_for(r'^got (.*)$').group(1))
    assert _close(SAMPLES[type_name], got), got


def test_best_effort_rclpy_writer_does_not_reach_a_reliable_dds_reader(
        procs: ProcessGroup) -> None:
    js = json.dumps(SAMPLES['sensor_msgs/msg/JointState'])
    strict = _start(procs, 'reliable', 'dds', 'sub', '/qos', 'sensor_msgs/msg/JointState')
    lenient = _start(procs, 'lenient', 'dds', 'sub', '/qos', 'sensor_msgs/msg/JointState',
                     '--best-effort')
    _start(procs, 'pub', 'rclpy', 'pub', '/qos', 'sensor_msgs/msg/JointState', js,
           '--best-effort')
    lenient.wait_for('^got ')
    assert not [line for line in strict.lines if line.startswith('got ')]


@pytest.mark.skipif(shutil.which('ros2') is None, reason='the ros2 command is not on PATH')
def test_ros2_cli_sees_a_dds_backend_node_and_echoes_its_topic(procs: ProcessGroup) -> None:
    _start(procs, 'pub', 'dds', 'pub', '/interop/echo', 'worm_msgs/msg/GaitStatus',
           json.dumps(SAMPLES['worm_msgs/msg/GaitStatus']))
    env = dict(procs.env, WORM_RUNTIME='rclpy')
    echo = subprocess.run(['ros2', 'topic', 'echo', '--once', '--no-daemon', '/interop/echo'],
                          env=env, capture_output=True, text=True, timeout=60)
    assert 'phase: A->B' in echo.stdout, echo.stderr
    nodes = subprocess.run(['ros2', 'node', 'list', '--no-daemon'], env=env,
                           capture_output=True, text=True, timeout=60)
    assert '/interop_pub' in nodes.stdout.split(), nodes.stdout
    info = subprocess.run(['ros2', 'topic', 'info', '-v', '/interop/echo', '--no-daemon'],
                          env=env, capture_output=True, text=True, timeout=60)
    assert 'Node name: interop_pub' in info.stdout, info.stdout


def _rosidl_type_hash(type_name: str) -> str:
    """The hash rosidl generated for ``pkg/msg/Name``, from its type description (share/)."""
    pkg, _, name = type_name.split('/')
    prefixes = [*os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep), sys.prefix]
    for prefix in filter(None, prefixes):
        path = Path(prefix) / 'share' / pkg / 'msg' / f'{name}.json'
        if path.is_file():
            return str(json.loads(path.read_text())['type_hashes'][0]['hash_string'])
    raise AssertionError(f'no type description of {type_name} under {prefixes}')


@pytest.mark.parametrize('type_name', [
    *(f'worm_msgs/msg/{name}' for name in WORM_MSGS), 'tf2_msgs/msg/TFMessage'])
def test_type_hashes_equal_the_ones_rosidl_generated(type_name: str) -> None:
    from worm_dds.typesupport import type_hash
    assert type_hash(type_name) == _rosidl_type_hash(type_name)


def test_tf2_msgs_built_here_has_jazzys_type_hash() -> None:
    # Jazzy's tf2_msgs/msg/TFMessage (geometry2 0.36), as ros2 topic info -v shows it.
    assert _rosidl_type_hash('tf2_msgs/msg/TFMessage').startswith('RIHS01_e369d0f0')


@pytest.mark.parametrize(('recorder', 'talker'), [('dds', 'rclpy'), ('rclpy', 'dds')])
def test_worm_bag_record_keeps_every_message_of_a_node_on_the_other_runtime(
        procs: ProcessGroup, tmp_path: Path, recorder: str, talker: str) -> None:
    env = {'rclpy': {'WORM_RUNTIME': 'rclpy'}, 'dds': _dds_env()}
    record_a_talker_without_gaps(procs, tmp_path / 'run', recorder_env=env[recorder],
                                 talker_env=env[talker])


def _maps(pid: int) -> str:
    return Path(f'/proc/{pid}/maps').read_text()


def test_a_mixed_launch_runs_each_node_on_its_runtime_and_they_talk(
        procs: ProcessGroup, tmp_path: Path) -> None:
    from rosbags.highlevel import AnyReader

    from worm_dds.typestore import typestore
    bag = tmp_path / 'bag'
    launch = procs.worm('launch', 'launch', str(Path(__file__).parent / 'launch' /
                                                'mixed.launch.yaml'), f'bag:={bag}',
                        WORM_RUNTIME='rclpy')
    twin = int(launch.wait_for(r'\[twin-1\]: process started with pid \[(\d+)\]').group(1))
    rec = int(launch.wait_for(r'\[record-2\]: process started with pid \[(\d+)\]').group(1))
    launch.wait_for(r'\(/worm/joint_states [1-9]\d{2,}\)', timeout=60)
    assert 'librmw_fastrtps_cpp' in _maps(twin) and 'libddsc' not in _maps(twin)
    assert 'libddsc' in _maps(rec) and 'librcl.so' not in _maps(rec)
    launch.signal(signal.SIGINT)
    assert launch.wait(30) == 0
    with AnyReader([bag], default_typestore=typestore()) as reader:
        names = [reader.deserialize(raw, conn.msgtype).name
                 for conn, _t, raw in reader.messages()]
    assert len(names) > 100 and names[0] == ['joint_1', 'joint_2', 'joint_3', 'joint_4',
                                              'joint_5']


@pytest.mark.parametrize(('node_runtime', 'verb_runtime', 'vendor'), [
    ('dds', 'rclpy', 'Cyclone DDS'), ('rclpy', 'dds', 'Fast DDS')])
def test_worm_param_gets_lists_and_sets_a_node_on_the_other_vendor(
        procs: ProcessGroup, node_runtime: str, verb_runtime: str, vendor: str) -> None:
    env = {'rclpy': {'WORM_RUNTIME': 'rclpy'}, 'dds': _dds_env()}
    ctl = procs.worm('controller', 'run', 'worm_control', 'controller', '--ros-args',
                     '-r', '__ns:=/worm', **env[node_runtime])
    ctl.wait_for('controller up')
    get = procs.worm('get', 'param', 'get', '/worm/controller', 'law', **env[verb_runtime])
    assert get.wait(60) == 0
    get.wait_for('String value is: pd')
    get.wait_for(f'node /worm/controller runs on {vendor}: asking it on the {node_runtime} '
                 'runtime')
    listed = procs.worm('list', 'param', 'list', '/worm/controller', **env[verb_runtime])
    assert listed.wait(60) == 0
    assert '  law' in listed.lines and '  kp' in listed.lines
    bad = procs.worm('bad', 'param', 'set', '/worm/controller', 'law', 'foo',
                     **env[verb_runtime])
    assert bad.wait(60) == 1
    bad.wait_for("Setting parameter failed: law 'foo' is not one of")
    good = procs.worm('good', 'param', 'set', '/worm/controller', 'law', 'pid',
                      **env[verb_runtime])
    assert good.wait(60) == 0
    ctl.wait_for('reconfigured: law')
