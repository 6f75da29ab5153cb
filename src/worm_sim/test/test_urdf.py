import math
from pathlib import Path
import xml.etree.ElementTree as ET

import pybullet
from pybullet_utils.bullet_client import BulletClient
import pytest

from worm_description.robot import default_robot, RobotParameters
from worm_sim.urdf import box_inertia, FRAME_MASS, robot_urdf, source_urdf_path, write_urdf


def _tree(robot: RobotParameters | None = None) -> ET.Element:
    return ET.fromstring(robot_urdf(robot))


def test_checked_in_urdf_equals_generator_output() -> None:
    assert source_urdf_path().read_text(encoding='utf-8') == robot_urdf(), (
        'src/worm_sim/urdf/worm.urdf is stale: run `worm sim urdf`')


def test_urdf_has_six_links_five_pitch_joints_and_range_link() -> None:
    root = _tree()
    links = [e.get('name') for e in root.findall('link')]
    assert links == [f'link_{i}' for i in range(1, 7)] + ['range_link']
    joints = root.findall('joint')
    revolute = [j for j in joints if j.get('type') == 'revolute']
    assert [j.get('name') for j in revolute] == list(default_robot().joint_names)
    for j in revolute:
        assert j.find('axis').get('xyz') == '0 1 0'
        assert [float(x) for x in j.find('origin').get('xyz').split()] == [-0.0762, 0, 0]


def test_urdf_inertials_limits_follow_robot_parameters() -> None:
    robot = default_robot()
    root = _tree(robot)
    for spec, link in zip(robot.links, root.findall('link')[:6], strict=True):
        inertial = link.find('inertial')
        assert float(inertial.find('mass').get('value')) == pytest.approx(spec.mass)
        xyz = [float(x) for x in inertial.find('origin').get('xyz').split()]
        assert xyz == pytest.approx([-robot.pitch / 2, 0, 0])
        moments = [float(inertial.find('inertia').get(k)) for k in ('ixx', 'iyy', 'izz')]
        assert moments == pytest.approx(box_inertia(spec.mass, spec.size), rel=1e-8)
    revolute = root.findall("joint[@type='revolute']")
    for (lower, upper), joint in zip(robot.limits(), revolute, strict=True):
        limit = joint.find('limit')
        assert float(limit.get('lower')) == pytest.approx(lower, abs=1e-8)
        assert float(limit.get('upper')) == pytest.approx(upper, abs=1e-8)
        assert float(limit.get('effort')) == pytest.approx(robot.servo.stall_torque, rel=1e-8)
        assert float(limit.get('velocity')) == pytest.approx(robot.servo.max_speed, rel=1e-8)


def test_urdf_follows_changed_parameters() -> None:
    robot = default_robot().with_overrides({'pitch': 0.1, 'sensor_height': 0.04})
    root = _tree(robot)
    assert root.find("joint[@name='joint_3']/origin").get('xyz') == '-0.1 0 0'
    assert root.find("joint[@name='range_joint']/origin").get('xyz') == '0 0 0.04'


def test_box_inertia_of_a_cube_is_m_a2_over_6() -> None:
    assert box_inertia(0.6, (0.1, 0.1, 0.1)) == pytest.approx((1e-3, 1e-3, 1e-3))


def test_pybullet_loads_urdf_with_thesis_masses_and_frames(tmp_path: Path) -> None:
    robot = default_robot()
    path = write_urdf(tmp_path / 'worm.urdf', robot)
    client = BulletClient(pybullet.DIRECT)
    try:
        body = client.loadURDF(str(path), basePosition=[0, 0, 0.5])
        masses = [client.getDynamicsInfo(body, i)[0] for i in range(-1, client.getNumJoints(body))]
        assert masses[:6] == pytest.approx(robot.link_masses)
        assert masses[6] == pytest.approx(FRAME_MASS)
        tail = client.getLinkState(body, 4, computeForwardKinematics=1)[4]
        assert tail == pytest.approx((-5 * robot.pitch, 0, 0.5), abs=1e-6)
        sensor = client.getLinkState(body, 5, computeForwardKinematics=1)[4]
        assert sensor == pytest.approx((0, 0, 0.5 + robot.sensor_height), abs=1e-6)
        client.resetJointState(body, 0, math.radians(30))
        link2 = client.getLinkState(body, 1, computeForwardKinematics=1)[4]
        assert link2[2] > 0.5, 'a positive joint_1 angle must lift the tailward links'
    finally:
        client.disconnect()


def test_no_ament_index_means_no_installed_urdf_not_an_error(monkeypatch) -> None:
    from worm_sim.urdf import installed_urdf_path
    monkeypatch.delenv('AMENT_PREFIX_PATH', raising=False)
    assert installed_urdf_path() is None
