from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from worm_control.dynamics import ChainParameters, JointModel, lagrange, screw
from worm_control.errors import ModelError
from worm_description.robot import default_robot


ROBOT = ChainParameters.from_robot(default_robot())
angles = st.lists(st.floats(-3.0, 3.0), min_size=5, max_size=5).map(np.array)


def test_uniform_rod_mass_matrix_follows_from_the_energies():
    chain = ChainParameters.uniform_rods(5, 1.0, 1.0)
    m = lagrange.mass_matrix(chain, np.zeros(5))
    for p in range(1, 6):                  # the thesis' 1-based link numbers
        for q in range(1, 6):
            expected = 5 - p + 1 / 3 if p == q else 5 - max(p, q) + 0.5
            assert m[p - 1, q - 1] == pytest.approx(expected)
    # the printed (4.10) diagonal and the first two off-diagonals of row 1 agree; M_14 does not
    assert 6 * m[0, 0] == pytest.approx(26) and 6 * m[0, 1] == pytest.approx(21)
    assert 6 * m[0, 3] == pytest.approx(9)


def test_uniform_rod_gravity_matches_printed_eq_4_12():
    chain = ChainParameters.uniform_rods(5, 2.0, 0.5, gravity=9.81)
    phi = np.array([0.1, -0.2, 0.3, 0.4, -0.5])
    expected = 2.0 * 9.81 * 0.5 / 2 * np.array([9, 7, 5, 3, 1]) * np.cos(phi)
    np.testing.assert_allclose(lagrange.gravity_vector(chain, phi), expected)


@given(angles)
@settings(max_examples=30, deadline=None)
def test_mass_matrix_is_symmetric_positive_definite(q):
    m = lagrange.joint_mass_matrix(ROBOT, q)
    np.testing.assert_allclose(m, m.T, atol=1e-15)
    assert np.all(np.linalg.eigvalsh(m) > 0)


@given(angles, angles)
@settings(max_examples=30, deadline=None)
def test_mdot_minus_two_c_is_skew_symmetric(phi, phid):
    eps = 1e-6
    mdot = (lagrange.mass_matrix(ROBOT, phi + eps * phid)
            - lagrange.mass_matrix(ROBOT, phi - eps * phid)) / (2 * eps)
    n = mdot - 2 * lagrange.coriolis_matrix(ROBOT, phi, phid)
    np.testing.assert_allclose(n, -n.T, atol=1e-8)


@given(angles, angles, angles)
@settings(max_examples=30, deadline=None)
def test_lagrange_and_screw_models_agree(q, qd, qdd):
    np.testing.assert_allclose(lagrange.joint_mass_matrix(ROBOT, q), screw.mass_matrix(ROBOT, q),
                               rtol=0, atol=1e-12)
    np.testing.assert_allclose(lagrange.joint_inverse_dynamics(ROBOT, q, qd, qdd),
                               screw.inverse_dynamics(ROBOT, q, qd, qdd), rtol=0, atol=1e-9)


def test_models_agree_for_unequal_links():
    chain = ChainParameters((0.3, 0.1, 0.5), (0.2, 0.4, 0.1), (0.05, 0.3, 0.02),
                            (0.01, 0.002, 0.0))
    q, qd, qdd = np.array([0.3, -1.0, 2.0]), np.array([1.0, 2.0, -3.0]), np.array([4, 0, -1.0])
    np.testing.assert_allclose(lagrange.joint_inverse_dynamics(chain, q, qd, qdd),
                               screw.inverse_dynamics(chain, q, qd, qdd), atol=1e-9)


def test_torque_map_is_the_inverse_transpose_of_the_selector():
    np.testing.assert_allclose(lagrange.torque_map(5) @ lagrange.selector(5).T, np.eye(5))


def test_forward_dynamics_conserves_energy_without_damping():
    model = JointModel(ROBOT)
    q0 = np.radians([10.0, 45.0, -45.0, -45.0, 45.0])

    def f(_t: float, x: np.ndarray) -> np.ndarray:
        return np.concatenate([x[5:], model.forward(x[:5], x[5:], np.zeros(5))])

    sol = solve_ivp(f, (0.0, 0.5), np.concatenate([q0, np.zeros(5)]), method='DOP853',
                    rtol=1e-11, atol=1e-12)
    e = [model.energy(x[:5], x[5:]) for x in sol.y.T]
    assert sol.success and np.ptp(sol.y[0]) > 0.1          # it really moved
    assert max(abs(v - e[0]) for v in e) < 1e-8 * max(1.0, abs(e[0]))


def test_screw_forward_dynamics_matches_the_joint_model():
    q, qd, tau = np.full(5, 0.2), np.full(5, -0.5), np.arange(5) * 0.01
    np.testing.assert_allclose(screw.forward_dynamics(ROBOT, q, qd, tau),
                               JointModel(ROBOT).forward(q, qd, tau), rtol=1e-9)


def test_coriolis_off_drops_only_velocity_products():
    on, off = JointModel(ROBOT, damping=0.5), JointModel(ROBOT, damping=0.5, coriolis_on=False)
    q, qd = np.full(5, 0.3), np.full(5, 2.0)
    np.testing.assert_allclose(off.bias(q, qd), on.bias(q, np.zeros(5)) + 0.5 * qd)
    assert not np.allclose(on.bias(q, qd), off.bias(q, qd))


def test_tip_force_matches_virtual_work():
    phi, eps = np.array([0.2, -0.4, 0.1, 0.6, -0.3]), 1e-7
    length = np.array(ROBOT.lengths)

    def tip(p: np.ndarray) -> np.ndarray:
        return np.array([-np.sum(length * np.cos(p)), np.sum(length * np.sin(p))])

    jac = np.array([(tip(phi + eps * e) - tip(phi - eps * e)) / (2 * eps) for e in np.eye(5)])
    np.testing.assert_allclose(lagrange.tip_generalized_force(ROBOT, phi, (1.5, -2.0)),
                               jac @ np.array([1.5, -2.0]), atol=1e-7)


def test_chain_refuses_bad_parameters():
    with pytest.raises(ModelError, match=r'masses\[1\] = -1'):
        ChainParameters((1.0, -1.0), (1.0, 1.0), (0.5, 0.5), (0.1, 0.1))
    with pytest.raises(ModelError, match='lengths has 1 values for 2 links'):
        ChainParameters((1.0, 1.0), (1.0,), (0.5, 0.5), (0.1, 0.1))
    with pytest.raises(ModelError, match='damping'):
        JointModel(ROBOT, damping=(0.1, 0.2))
    with pytest.raises(ModelError, match='q must be finite'):
        JointModel(ROBOT).mass_matrix(np.array([0, 0, np.nan, 0, 0]))
