"""worm_gait's FK against PyBullet on the project URDF (worm_sim.urdf.robot_urdf)."""

from __future__ import annotations

from collections.abc import Iterator
import math
from pathlib import Path

import numpy as np
import pytest

from worm_description.robot import default_robot
from worm_gait.kinematics import FkMethod, forward_kinematics, link_poses


pybullet = pytest.importorskip('pybullet')
urdf = pytest.importorskip('worm_sim.urdf')

TOL = 1e-9      # m, every link frame and chain point
#: PyBullet composes worldLinkFramePosition in single precision (measured: 2.9e-8 m worst over
#: 1000 random poses, while its COM poses are double); that output gets this tolerance.
SINGLE_TOL = 1e-7
ROBOT = default_robot()


class Body:
    """The URDF loaded in a DIRECT client with a fixed base at the world origin."""

    def __init__(self, client: int, body: int) -> None:
        self.client, self.body = client, body
        infos = [pybullet.getJointInfo(body, j, physicsClientId=client)
                 for j in range(pybullet.getNumJoints(body, physicsClientId=client))]
        self.joint_index = {info[1].decode(): info[0] for info in infos}
        self.link_index = {info[12].decode(): info[0] for info in infos}
        self.axes = {info[1].decode(): info[13] for info in infos}

    def set(self, q: np.ndarray) -> None:
        for name, angle in zip(ROBOT.joint_names, q, strict=True):
            pybullet.resetJointState(self.body, self.joint_index[name], float(angle),
                                     physicsClientId=self.client)

    def state(self, link: str) -> tuple[np.ndarray, ...]:
        """COM pose, local inertial frame and PyBullet's own link frame of ``link``."""
        state = pybullet.getLinkState(self.body, self.link_index[link],
                                      computeForwardKinematics=True,
                                      physicsClientId=self.client)
        return tuple(np.array(x, dtype=float) for x in state[:6])

    def frame(self, link: str) -> tuple[np.ndarray, np.ndarray]:
        """World position and rotation of ``link``'s URDF frame, composed in double precision.

        frame = COM ∘ inertial⁻¹ from the COM pose and the local inertial frame, which PyBullet
        returns in double precision; its own worldLinkFramePosition is single precision.
        """
        com, com_q, inertial, inertial_q, _, _ = self.state(link)
        rotation = quaternion_matrix(com_q) @ quaternion_matrix(inertial_q).T
        return com - rotation @ inertial, rotation


def quaternion_matrix(q: np.ndarray) -> np.ndarray:
    """Rotation matrix of a unit quaternion (x, y, z, w), PyBullet's order."""
    x, y, z, w = q / np.linalg.norm(q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


@pytest.fixture(scope='module')
def body(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Body]:
    path = Path(tmp_path_factory.mktemp('urdf')) / 'worm.urdf'
    path.write_text(urdf.robot_urdf(ROBOT), encoding='utf-8')
    client = pybullet.connect(pybullet.DIRECT)
    try:
        handle = pybullet.loadURDF(str(path), [0, 0, 0], [0, 0, 0, 1], useFixedBase=True,
                                   physicsClientId=client)
        yield Body(client, handle)
    finally:
        pybullet.disconnect(client)


def configurations(count: int, seed: int) -> np.ndarray:
    """Random joint vectors over the full circle, plus home and the joint limits."""
    rng = np.random.default_rng(seed)
    lower, upper = np.array(ROBOT.limits()).T
    return np.vstack([np.zeros(ROBOT.n_joints), lower, upper,
                      rng.uniform(-math.pi, math.pi, (count, ROBOT.n_joints))])


def test_urdf_has_the_agreed_joints_and_axes(body: Body) -> None:
    assert list(body.joint_index)[:ROBOT.n_joints] == list(ROBOT.joint_names)
    for name in ROBOT.joint_names:
        assert body.axes[name] == (0.0, 1.0, 0.0)


def test_every_link_frame_matches_link_poses(body: Body) -> None:
    names = [link.name for link in ROBOT.links]
    worst = 0.0
    for q in configurations(200, seed=7):
        body.set(q)
        poses = link_poses(q, ROBOT.pitch, names)
        for i, name in enumerate(names[1:], start=1):     # link_1 is the fixed base
            position, rotation = body.frame(name)
            worst = max(worst, float(np.abs(position - poses.origins[i]).max()))
            np.testing.assert_allclose(rotation, poses.rotation(i), rtol=0, atol=1e-12)
    assert worst <= TOL


def test_pybullet_own_link_frames_agree_to_single_precision(body: Body) -> None:
    names = [link.name for link in ROBOT.links]
    for q in configurations(50, seed=5):
        body.set(q)
        poses = link_poses(q, ROBOT.pitch, names)
        for i, name in enumerate(names[1:], start=1):
            own = body.state(name)[4]
            assert np.abs(own - poses.origins[i]).max() <= SINGLE_TOL, (name, q)


def test_inertial_frames_sit_mid_link_unrotated(body: Body) -> None:
    for link in ROBOT.links[1:]:
        _, _, inertial, inertial_q, _, _ = body.state(link.name)
        np.testing.assert_allclose(inertial, [-ROBOT.pitch / 2, 0, 0], rtol=0, atol=1e-15)
        np.testing.assert_allclose(inertial_q, [0, 0, 0, 1], rtol=0, atol=1e-15)


def test_tail_tip_and_joint_points_match_every_fk_method(body: Body) -> None:
    tail = np.array([-ROBOT.pitch, 0.0, 0.0])
    for q in configurations(50, seed=11):
        body.set(q)
        frames = [body.frame(link.name) for link in ROBOT.links[1:]]
        joints = np.array([p for p, _ in frames])
        tip = frames[-1][0] + frames[-1][1] @ tail
        for method in FkMethod:
            points = forward_kinematics(q, ROBOT.pitch, method)
            assert np.abs(points[1:-1] - joints).max() <= TOL, method
            assert np.abs(points[-1] - tip).max() <= TOL, method


def test_positive_angle_lifts_the_tailward_link_in_pybullet(body: Body) -> None:
    q = np.zeros(ROBOT.n_joints)
    q[0] = 0.3
    body.set(q)
    head, _ = body.frame(ROBOT.links[1].name)
    second, _ = body.frame(ROBOT.links[2].name)
    assert second[2] > head[2] + 0.01 and second[0] < head[0]
