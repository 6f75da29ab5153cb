"""
The RViz view (view.launch.yaml, worm.rviz) shows the topics the nodes publish.

On a workstation beside the robot's container: the model from the URDF in the ``worm``
namespace, TF, the range and the odometry in ``odom``. The view launch needs ROS 2's own
launcher; ours refuses it and says why.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
import yaml

from tests.container_files import LAUNCH, ROOT
from worm_cli.launch import find_package_prefix, find_package_share, load_launch_file
from worm_cli.launch.substitutions import SubstitutionContext
from worm_common.errors import WormError


def _read_yaml(path: Path) -> Any:
    return yaml.safe_load(path.read_text(encoding='utf-8'))


def _display(config: dict[str, Any], plugin: str) -> dict[str, Any]:
    displays = config['Visualization Manager']['Displays']
    found = [d for d in displays if d['Class'] == f'rviz_default_plugins/{plugin}']
    assert len(found) == 1, plugin
    assert found[0]['Enabled'] is True, plugin
    return found[0]


def test_rviz_view_shows_model_tf_range_and_odometry_in_odom() -> None:
    config = _read_yaml(ROOT / 'src' / 'worm_bringup' / 'config' / 'worm.rviz')
    assert config['Visualization Manager']['Global Options']['Fixed Frame'] == 'odom'
    model = _display(config, 'RobotModel')
    assert model['Description Source'] == 'Topic'
    assert model['Description Topic']['Value'] == '/worm/robot_description'
    assert model['Description Topic']['Durability Policy'] == 'Transient Local'
    _display(config, 'TF')
    rng = _display(config, 'Range')
    assert rng['Topic']['Value'] == '/worm/range'
    assert rng['Topic']['Reliability Policy'] == 'Best Effort'  # sensor-data QoS
    assert _display(config, 'Odometry')['Topic']['Value'] == '/worm/odom'


def _view_actions() -> tuple[list[Any], list[Any]]:
    actions = _read_yaml(LAUNCH / 'view.launch.yaml')['launch']
    group = next(a['group']['children'] for a in actions if 'group' in a)
    return actions, group


def test_view_launch_publishes_the_urdf_in_the_worm_namespace() -> None:
    actions, group = _view_actions()
    defaults = {a['arg']['name']: a['arg']['default'] for a in actions if 'arg' in a}
    assert defaults['namespace'] == 'worm'
    assert group[0] == {'push-ros-namespace': {'namespace': '$(var namespace)'}}
    rsp = next(a['node'] for a in group if a.get('node', {}).get('pkg') == 'robot_state_publisher')
    description = next(p for p in rsp['param'] if p.get('name') == 'robot_description')
    assert description['type'] == 'str'
    assert description['value'] == "$(command 'cat $(find-pkg-share worm_sim)/urdf/worm.urdf')"
    assert (ROOT / 'src' / 'worm_sim' / 'urdf' / 'worm.urdf').is_file()
    assert rsp['remap'] == [{'from': 'joint_states', 'to': '$(var joint_states)'}]
    assert defaults['joint_states'] == 'joint_states'


def test_view_launch_joins_base_link_to_the_urdf_root_and_starts_rviz_with_the_config() -> None:
    actions, group = _view_actions()
    static = next(a['node'] for a in group if a.get('node', {}).get('pkg') == 'tf2_ros')
    assert static['args'] == '--frame-id base_link --child-frame-id link_1'
    assert '<link name="link_1">' in (ROOT / 'src' / 'worm_sim' / 'urdf' / 'worm.urdf').read_text()
    rviz = next(a['node'] for a in actions if a.get('node', {}).get('pkg') == 'rviz2')
    assert rviz['args'] == '-d $(var rviz_config)'
    defaults = {a['arg']['name']: a['arg']['default'] for a in actions if 'arg' in a}
    assert defaults['rviz_config'] == '$(find-pkg-share worm_bringup)/config/worm.rviz'


def test_view_launch_is_ros_only_and_our_launcher_says_why() -> None:
    context = SubstitutionContext(find_share=find_package_share, find_prefix=find_package_prefix)
    with pytest.raises(WormError, match="unknown substitution 'command'"):
        load_launch_file(LAUNCH / 'view.launch.yaml', {}, context=context)
