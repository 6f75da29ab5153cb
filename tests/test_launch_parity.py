"""
One launch file, one meaning: every shipped file read against what ros2 launch_yaml honours.

The table below is the YAML front end of launch and launch_ros (Jazzy: launch 3.4,
launch_ros 0.26): the actions it exposes and the attributes each one reads. Every action and
attribute a shipped file uses must be there, and our launcher must read the file (it refuses
any attribute it would otherwise ignore), so both launchers act on the same things. The
safety lines: every node that drives or talks to the servos ends the launch when it exits,
under both launchers (``on_exit: shutdown``), and a dead bus node does end ``worm launch``.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
import os
from pathlib import Path
import re
import signal
from typing import Any

import pytest
import yaml

from tests.support import ProcessGroup
from worm_cli.errors import LaunchError
from worm_cli.launch import find_package_prefix, find_package_share, load_launch_file
from worm_cli.launch.substitutions import SubstitutionContext, SUPPORTED


LAUNCH_DIR = Path(__file__).resolve().parent.parent / 'src' / 'worm_bringup' / 'launch'
FILES = sorted(LAUNCH_DIR.glob('*.launch.yaml'))
#: The actions of launch_yaml and the attributes it reads (``if``/``unless`` on all of them).
LAUNCH_YAML: dict[str, set[str]] = {
    'arg': {'name', 'default', 'description', 'choice'},
    'let': {'name', 'value'},
    'node': {'pkg', 'exec', 'name', 'namespace', 'exec_name', 'args', 'ros_args', 'param',
             'remap', 'output', 'respawn', 'respawn_delay', 'on_exit', 'launch-prefix', 'cwd',
             'env', 'emulate_tty', 'shell', 'sigterm_timeout', 'sigkill_timeout'},
    'group': {'children', 'scoped', 'forwarding', 'keep'},
    'include': {'file', 'arg'},
    'push-ros-namespace': {'namespace'},
    'push_ros_namespace': {'namespace'},
    'executable': {'cmd', 'cwd', 'name', 'launch-prefix', 'output', 'respawn', 'respawn_delay',
                   'shell', 'emulate_tty', 'sigterm_timeout', 'sigkill_timeout', 'env',
                   'on_exit'},
    'set_env': {'name', 'value'},
    'unset_env': {'name'},
    'set_parameter': {'name', 'value'},
    'set_remap': {'from', 'to'},
    'log': {'message'},
    'timer': {'period', 'children'},
}
#: Attributes launch_yaml reads as text and refuses as YAML booleans.
TEXT_ONLY = {'if', 'unless', 'respawn', 'scoped', 'forwarding', 'emulate_tty', 'shell'}
#: launch's substitutions; ours are SUPPORTED (``command`` is ROS-only: view.launch.yaml).
LAUNCH_SUBSTITUTIONS = {'var', 'env', 'optenv', 'find-pkg-share', 'find-pkg-prefix',
                        'dirname', 'filename', 'command', 'find-exec', 'anon', 'eval',
                        'exec-in-pkg', 'find-pkg'}
ROS_ONLY = {'view.launch.yaml'}
#: Executables whose exit must end the launch: the bus (hardware) and the controller.
SAFETY = {'bus', 'controller'}
ARGS = {'hardware.launch.yaml': {'port': '/dev/null'}, 'twin.launch.yaml': {'port': '/dev/null'}}


def actions(entries: Any) -> Iterator[tuple[str, Mapping[str, Any]]]:
    """Every (kind, body) of a launch list, groups' children included."""
    for entry in entries or ():
        (kind, body), = entry.items()
        yield kind, body or {}
        if kind in ('group', 'timer'):
            yield from actions(body.get('children'))


def file_actions(path: Path) -> list[tuple[str, Mapping[str, Any]]]:
    return list(actions(yaml.safe_load(path.read_text())['launch']))


def plan(path: Path) -> Any:
    context = SubstitutionContext(find_share=find_package_share, find_prefix=find_package_prefix)
    return load_launch_file(path, ARGS.get(path.name, {}), context=context)


def test_every_shipped_launch_file_is_checked() -> None:
    assert {p.name for p in FILES} >= {'emulated.launch.yaml', 'hardware.launch.yaml',
                                       'motion.launch.yaml', 'sim.launch.yaml',
                                       'twin.launch.yaml', 'view.launch.yaml'}


@pytest.mark.parametrize('path', FILES, ids=lambda p: p.name)
def test_actions_and_attributes_are_ones_launch_yaml_honours(path: Path) -> None:
    for kind, body in file_actions(path):
        assert kind in LAUNCH_YAML, f'{path.name}: launch_yaml has no action {kind!r}'
        unknown = set(body) - LAUNCH_YAML[kind] - {'if', 'unless'}
        assert not unknown, f'{path.name}: launch_yaml ignores or refuses {kind} {unknown}'
        for key in TEXT_ONLY & set(body):
            assert isinstance(body[key], str), f'{path.name}: {kind} {key} must be a string'
        if 'on_exit' in body:
            assert body['on_exit'] == 'shutdown', f'{path.name}: on_exit {body["on_exit"]!r}'


@pytest.mark.parametrize('path', FILES, ids=lambda p: p.name)
def test_substitutions_are_launch_ones_and_ours_read_them(path: Path) -> None:
    used = set(re.findall(r'\$\((\S+?)[\s)]', path.read_text()))
    assert used <= LAUNCH_SUBSTITUTIONS, used - LAUNCH_SUBSTITUTIONS
    assert used <= set(SUPPORTED) or path.name in ROS_ONLY, used - set(SUPPORTED)


@pytest.mark.parametrize('path', [p for p in FILES if p.name not in ROS_ONLY],
                         ids=lambda p: p.name)
def test_our_launcher_reads_the_file_and_keeps_on_exit(path: Path) -> None:
    nodes = plan(path).nodes
    for node in nodes:
        if node.executable in SAFETY:
            assert node.shutdown_on_exit, f'{path.name}: {node.executable} lacks on_exit'
    raw = {body.get('exec'): body.get('on_exit') for kind, body in file_actions(path)
           if kind == 'node'}
    for executable in SAFETY & set(raw):
        assert raw[executable] == 'shutdown', f'{path.name}: {executable} (ros2 launch)'


def test_the_safety_nodes_are_in_the_scenarios_that_drive_servos() -> None:
    for name in ('hardware.launch.yaml', 'twin.launch.yaml', 'emulated.launch.yaml'):
        started = {n.executable: n.shutdown_on_exit for n in plan(LAUNCH_DIR / name).nodes}
        assert started['bus'] and started['controller'], name
    assert plan(LAUNCH_DIR / 'sim.launch.yaml').nodes[-1].executable != 'bus'


def test_the_ros_only_file_is_refused_by_ours_with_the_reason() -> None:
    with pytest.raises(LaunchError, match=r"unknown substitution 'command'"):
        plan(LAUNCH_DIR / 'view.launch.yaml')


def test_a_dead_bus_node_ends_the_hardware_launch(procs: ProcessGroup, tmp_path: Path) -> None:
    link = tmp_path / 'ttyV0'
    procs.worm('virtual_bus', 'run', 'worm_driver', 'virtual_bus', '--link', str(link)
               ).wait_for(re.escape(str(link)))
    launch = procs.worm('launch', 'launch', 'worm_bringup', 'hardware.launch.yaml',
                        f'port:={link}')
    pid = int(launch.wait_for(r'\[bus-\d+\]: process started with pid \[(\d+)\]').group(1))
    for up in (r'\[controller-\d+\].*controller up', r'\[planner-\d+\].*planner up',
               r'\[bus-\d+\].*connected to'):
        launch.wait_for(up, timeout=30)
    os.kill(pid, signal.SIGKILL)
    assert launch.wait(timeout=20) == 1, launch.output   # the bus failed: the launch did
    assert re.search(r'\[ERROR\] \[bus-\d+\]: process has died', launch.output)
    for label in ('planner', 'controller'):
        assert re.search(rf'\[{label}-\d+\]: process has finished cleanly', launch.output), label
