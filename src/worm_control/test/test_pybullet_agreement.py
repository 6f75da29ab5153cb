"""Both models against PyBullet on the project URDF (worm_sim.urdf) with the head link fixed."""

from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pybullet as p
from pybullet_utils.bullet_client import BulletClient
import pytest

from worm_control.dynamics import ChainParameters, lagrange, screw
from worm_description.robot import default_robot
from worm_sim.urdf import robot_urdf


ROBOT = default_robot()
CHAIN = ChainParameters.from_robot(ROBOT)


@pytest.fixture(scope='module')
def bullet(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[BulletClient, int]]:
    path = Path(tmp_path_factory.mktemp('urdf')) / 'worm.urdf'
    path.write_text(robot_urdf(ROBOT), encoding='utf-8')
    client = BulletClient(connection_mode=p.DIRECT)
    client.setGravity(0, 0, -ROBOT.gravity)
    body = client.loadURDF(str(path), useFixedBase=True, flags=p.URDF_USE_INERTIA_FROM_FILE)
    for j in range(client.getNumJoints(body)):
        client.changeDynamics(body, j, jointDamping=0.0, linearDamping=0.0, angularDamping=0.0)
    movable = [j for j in range(client.getNumJoints(body))
               if client.getJointInfo(body, j)[2] == p.JOINT_REVOLUTE]
    assert [client.getJointInfo(body, j)[1].decode() for j in movable] == list(ROBOT.joint_names)
    yield client, body
    client.disconnect()


STATES = [np.random.default_rng(seed).uniform(-1.5, 1.5, size=(3, 5)) for seed in range(6)]


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


@pytest.mark.parametrize('state', STATES)
def test_mass_matrix_matches_pybullet(bullet, state):
    client, body = bullet
    q = state[0]
    reference = np.array(client.calculateMassMatrix(body, q.tolist()))
    assert _rel(lagrange.joint_mass_matrix(CHAIN, q), reference) <= 1e-6
    assert _rel(screw.mass_matrix(CHAIN, q), reference) <= 1e-6


@pytest.mark.parametrize('state', STATES)
def test_inverse_dynamics_matches_pybullet(bullet, state):
    client, body = bullet
    q, qd, qdd = state
    reference = np.array(client.calculateInverseDynamics(body, q.tolist(), qd.tolist(),
                                                         qdd.tolist()))
    assert _rel(lagrange.joint_inverse_dynamics(CHAIN, q, qd, qdd), reference) <= 1e-6
    assert _rel(screw.inverse_dynamics(CHAIN, q, qd, qdd), reference) <= 1e-6


def test_gravity_torque_sign_lifts_with_positive_angles(bullet):
    client, body = bullet
    zero = [0.0] * 5
    reference = np.array(client.calculateInverseDynamics(body, zero, zero, zero))
    assert np.all(reference > 0)   # holding the horizontal chain up needs positive torques
    np.testing.assert_allclose(lagrange.joint_inverse_dynamics(CHAIN, np.zeros(5), np.zeros(5),
                                                               np.zeros(5)), reference, rtol=1e-6)
