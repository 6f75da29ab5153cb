"""Joint trajectories from outside: validation, sampling, and how they drive the controller."""

from __future__ import annotations

import math

import numpy as np
import pytest

from worm_control.config import ControllerConfig
from worm_control.controller import Controller
from worm_control.errors import InputError, TrajectoryError
from worm_control.joint_trajectory import plan_trajectory, TrajectoryPoint
from worm_description.robot import default_robot


NAMES = tuple(default_robot().joint_names)
LIMITS = default_robot().limits()
P = TrajectoryPoint


def plan(names=('joint_1', 'joint_2'), points=None, start=10.0, now=10.0, current=None):
    points = points if points is not None else [P(0.0, [0.0, 0.0]), P(1.0, [0.4, -0.2])]
    return plan_trajectory(NAMES, LIMITS, names, points, start, now, current)


def test_points_without_velocities_are_passed_at_rest_on_a_cubic() -> None:
    traj = plan()
    assert (traj.start, traj.end) == (10.0, 11.0)
    mid = traj.sample(10.5)
    np.testing.assert_allclose(mid.positions, [0.2, -0.1])           # cubic: half way at T/2
    np.testing.assert_allclose(mid.velocities, [1.5 * 0.4, -1.5 * 0.2])  # 3Δ/(2T)
    quarter = traj.sample(10.25).positions[0]
    assert quarter == pytest.approx(0.4 * (3 * 0.25**2 - 2 * 0.25**3))
    for t in (10.0, 11.0):
        np.testing.assert_allclose(traj.sample(t).velocities, 0.0, atol=1e-12)


def test_given_velocities_and_accelerations_are_matched_at_the_points() -> None:
    cubic = plan(points=[P(0.0, [0.0, 0.0], [0.5, 0.0]), P(2.0, [0.4, 0.1], [0.0, 0.3])])
    np.testing.assert_allclose(cubic.sample(10.0).velocities, [0.5, 0.0], atol=1e-12)
    np.testing.assert_allclose(cubic.sample(11.999999).velocities, [0.0, 0.3], atol=1e-5)
    quintic = plan(points=[P(0.0, [0.0, 0.0], [0.0, 0.0], [1.0, 0.0]),
                   P(1.0, [0.3, 0.3], [0.0, 0.0], [0.0, 0.0])])
    coeffs = quintic.pieces[0]
    assert coeffs.shape == (6, 2)
    assert 2 * coeffs[2, 0] == pytest.approx(1.0)                     # q̈(0) = 1


def test_before_the_start_nothing_after_the_end_the_last_point_at_rest() -> None:
    traj = plan(start=12.0, now=10.0)
    assert traj.sample(11.9) is None
    late = traj.sample(20.0)
    assert late.done
    np.testing.assert_allclose(late.positions, [0.4, -0.2])
    np.testing.assert_allclose(late.velocities, 0.0)


def test_a_later_first_point_starts_from_the_current_setpoint() -> None:
    traj = plan(points=[P(1.0, [0.4, -0.2])], current=[0.1, 0.1])
    np.testing.assert_allclose(traj.sample(10.0).positions, [0.1, 0.1])
    np.testing.assert_allclose(traj.sample(11.0).positions, [0.4, -0.2])
    with pytest.raises(TrajectoryError, match='no setpoint of joint_2 to start from'):
        plan(points=[P(1.0, [0.4, -0.2])], current=[0.1, math.nan])


@pytest.mark.parametrize(('names', 'points', 'match'), [
    (('joint_1', 'joint_9'), None, "unknown joint 'joint_9'"),
    (('joint_1', 'joint_1'), None, r"repeated joint names in \['joint_1', 'joint_1'\]"),
    ((), None, 'no joint_names'),
    (('joint_1', 'joint_2'), [], 'no points for joint_1, joint_2'),
    (('joint_1', 'joint_2'), [P(0.0, [0.0])], 'point 0: 1 positions for 2 joint names'),
    (('joint_1', 'joint_2'), [P(0.0, [0.0, 0.0], [1.0])],
     'point 0: 1 velocities for 2 joint names'),
    (('joint_1', 'joint_2'), [P(0.0, [0.0, 0.0], [0.0, 0.0], [0.0, 0.0, 0.0])],
     'point 0: 3 accelerations for 2 joint names'),
    (('joint_1', 'joint_2'), [P(0.0, [0.0, math.nan])], 'point 0: position of joint_2 is nan'),
    (('joint_1', 'joint_2'), [P(0.0, [0.0, 0.0], [math.inf, 0.0])],
     'point 0: velocity of joint_1 is inf'),
    (('joint_1', 'joint_2'), [P(-0.5, [0.0, 0.0])],
     r'point 0: time_from_start -0.5 s is not a time >= 0'),
    (('joint_1', 'joint_2'), [P(1.0, [0.0, 0.0]), P(1.0, [0.1, 0.0])],
     r'point 1: time_from_start 1.0 s does not increase \(point 0 is at 1.0 s\)'),
    (('joint_1', 'joint_2'), [P(0.0, [0.0, 0.0], [0.0, 0.0]), P(1.0, [0.1, 0.0])],
     'velocities given for some points and not others'),
    (('joint_1', 'joint_2'), [P(0.0, [0.0, 3.0])],
     r'point 0: position of joint_2 = 3 rad is outside its limits \[-1.\d+, 1.\d+\]'),
])
def test_bad_trajectories_are_refused_naming_the_value(names, points, match) -> None:
    with pytest.raises(TrajectoryError, match=match):
        plan(names=names, points=points, current=[0.0] * len(names))


def test_a_trajectory_over_before_now_is_refused() -> None:
    with pytest.raises(TrajectoryError, match=r'trajectory ended 4.000 s before now'):
        plan(start=5.0, now=10.0)
    assert issubclass(TrajectoryError, InputError)


def _controller() -> Controller:
    config = ControllerConfig.create(kp=0.0, kd=0.0, ki=0.0, period=0.02)
    ctl = Controller(config)
    ctl.set_setpoint(NAMES, [0.0] * 5, stamp=0.0)
    ctl.set_measurement(NAMES, [0.0] * 5, [0.0] * 5, stamp=0.0)
    return ctl


def _command(ctl: Controller, now: float) -> np.ndarray:
    ctl.set_measurement(NAMES, [0.0] * 5, [0.0] * 5, stamp=now)
    out = ctl.update(now)
    assert out.command is not None
    return out.command


def test_a_trajectory_supplies_the_setpoints_of_its_joints_until_done() -> None:
    ctl = _controller()
    ctl.set_trajectory(['joint_2'], [P(1.0, [0.4])], start=0.0, now=0.0)
    np.testing.assert_allclose(_command(ctl, 0.5), [0, 0.2, 0, 0, 0], atol=1e-12)
    ctl.set_setpoint(NAMES, [0.1] * 5, stamp=0.75)     # the planner: joint_2 is not taken
    np.testing.assert_allclose(_command(ctl, 0.75), [0.1, 0.4 * (3 * 0.75**2 - 2 * 0.75**3),
                                                     0.1, 0.1, 0.1], atol=1e-12)
    np.testing.assert_allclose(_command(ctl, 1.2), [0.1, 0.4, 0.1, 0.1, 0.1], atol=1e-12)
    assert ctl.trajectory is None                       # done: the last point holds
    ctl.set_setpoint(NAMES, [0.1] * 5, stamp=1.3)       # until the next setpoint of joint_2
    np.testing.assert_allclose(_command(ctl, 1.3), [0.1] * 5, atol=1e-12)


def test_a_new_trajectory_replaces_the_old_one_from_its_start() -> None:
    ctl = _controller()
    ctl.set_trajectory(['joint_1'], [P(0.0, [0.0]), P(2.0, [0.4])], start=0.0, now=0.0)
    np.testing.assert_allclose(_command(ctl, 1.0)[0], 0.2)
    ctl.set_trajectory(['joint_1'], [P(0.0, [-0.3])], start=1.5, now=1.0)
    assert ctl.pending_trajectory is not None
    assert _command(ctl, 1.25)[0] == pytest.approx(0.4 * (3 * 0.625**2 - 2 * 0.625**3))
    assert _command(ctl, 1.5)[0] == pytest.approx(-0.3)
    assert ctl.trajectory is None and ctl.pending_trajectory is None


def test_a_refused_trajectory_leaves_the_running_one() -> None:
    ctl = _controller()
    ctl.set_trajectory(['joint_1'], [P(0.0, [0.0]), P(2.0, [0.4])], start=0.0, now=0.0)
    with pytest.raises(TrajectoryError, match='outside its limits'):
        ctl.set_trajectory(['joint_1'], [P(0.0, [9.0])], start=0.0, now=1.0)
    np.testing.assert_allclose(_command(ctl, 1.0)[0], 0.2)


def test_a_clock_jump_drops_the_trajectories() -> None:
    ctl = _controller()
    ctl.observe_clock(5.0)
    ctl.set_trajectory(['joint_1'], [P(0.0, [0.0]), P(2.0, [0.4])], start=5.0, now=5.0)
    assert ctl.observe_clock(1.0) is not None
    assert ctl.trajectory is None and ctl.pending_trajectory is None
