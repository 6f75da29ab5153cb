"""Anchored transitions: footprint-keeping shifts, unrolling extensions, their trajectories."""

from __future__ import annotations

import dataclasses
import math
import re

import numpy as np
import pytest

from worm_description.robot import default_robot
from worm_gait.cycle import plan_cycle
from worm_gait.gaits import Direction, pose_a, pose_b
from worm_gait.ik import solve_step
from worm_gait.trajectory import Piecewise, Profile
from worm_gait.transitions import (
    footprint,
    footprint_path,
    limit_excess,
    shift_phase,
    Transition,
    unroll_phase,
)


ROBOT = default_robot()
L = ROBOT.pitch


def _theta(eta: float) -> float:
    return solve_step(eta, ROBOT).hump_angle


def _grid(phase, n: int = 401) -> np.ndarray:
    return np.array([phase.sample(t)[0] for t in np.linspace(0, phase.duration, n)])


@pytest.mark.parametrize('eta', [0.002, 0.02, 0.05, 0.10, 0.12])
def test_shift_keeps_the_footprint_within_the_limits(eta: float) -> None:
    theta = _theta(eta)
    phase = shift_phase(pose_a(theta), pose_b(theta), 1.0, L, ROBOT.limits())
    assert isinstance(phase, Piecewise)
    q = _grid(phase)
    marks = np.array([footprint(x, L) for x in q])
    np.testing.assert_allclose(marks, np.tile(footprint(pose_a(theta), L), (len(q), 1)),
                               atol=1e-5)
    lower, upper = np.array(ROBOT.limits()).T
    assert np.all(q >= lower - 1e-9) and np.all(q <= upper + 1e-9)
    np.testing.assert_allclose(q[0], pose_a(theta), atol=1e-12)
    np.testing.assert_allclose(q[-1], pose_b(theta), atol=1e-12)


def test_uniform_interpolation_does_not_keep_the_footprint() -> None:
    theta = _theta(0.10)
    middle = 0.5 * (pose_a(theta) + pose_b(theta))
    span = footprint(middle, L)[2] - footprint(pose_a(theta), L)[2]
    assert span > 0.04  # the ΔL the anchored shift removes


def test_footprint_jacobian_matches_finite_differences() -> None:
    from worm_gait.transitions import _footprint_jacobian
    q = np.array([0.3, -0.7, 0.2, 0.9, -0.4])
    numeric = np.array([(footprint(q + h, L) - footprint(q - h, L)) / 2e-7
                        for h in np.eye(5) * 1e-7]).T
    np.testing.assert_allclose(_footprint_jacobian(q, L), numeric, atol=1e-7)


def test_shift_beyond_the_joint_limits_is_refused_with_the_pose() -> None:
    theta = _theta(0.15)  # without limits the path takes joint_3 to -114.4°
    reason = shift_phase(pose_a(theta), pose_b(theta), 1.0, L, ROBOT.limits())
    assert isinstance(reason, str)
    assert 'no footprint-keeping path within the joint limits' in reason


def test_poses_of_different_footprints_are_refused() -> None:
    result = footprint_path(pose_a(0.5), pose_b(0.6), L, ROBOT.limits())
    assert not result.success and 'different footprints' in result.reason


@pytest.mark.parametrize('profile', [Profile.CUBIC, Profile.QUINTIC])
def test_unroll_keeps_the_end_link_level_and_moves_pairs_in_turn(profile: Profile) -> None:
    theta = _theta(0.10)
    phase = unroll_phase(pose_b(theta), 2.0, [(0, 1), (2, 3)], profile)
    q = _grid(phase)
    np.testing.assert_allclose(q.sum(axis=1), 0.0, atol=1e-12)
    np.testing.assert_allclose(q[-1], 0.0, atol=1e-12)
    early, late = phase.sample(0.7)[0], phase.sample(1.3)[0]  # u = 0.35 and 0.65
    assert early[2] == pytest.approx(pose_b(theta)[2])  # the second pair has not started
    assert late[0] == pytest.approx(0.0, abs=1e-12)     # the first pair is done


def _continuity(traj, accel: bool) -> None:
    times = np.concatenate([[0.0], np.cumsum([p.duration for s in traj.segments
                                              for p in getattr(s, 'pieces', (s,))])])
    for t in times[1:-1]:
        before, after = traj.sample(t - 1e-9), traj.sample(t + 1e-9)
        np.testing.assert_allclose(before[0], after[0], atol=1e-7)
        np.testing.assert_allclose(before[1], after[1], atol=1e-5)
        if accel:
            np.testing.assert_allclose(before[2], after[2], atol=1e-3)
    np.testing.assert_allclose(traj.sample(0.0)[1], 0.0, atol=1e-12)
    np.testing.assert_allclose(traj.sample(traj.duration)[1], 0.0, atol=1e-12)


@pytest.mark.parametrize('profile', [Profile.CUBIC, Profile.QUINTIC])
@pytest.mark.parametrize('direction', [Direction.HEAD_FORWARD, Direction.TAIL_FORWARD])
def test_anchored_cycle_is_continuous_and_meets_the_key_poses(profile, direction) -> None:
    plan = plan_cycle(0.05, 1.0, ROBOT, direction, profile, Transition.ANCHORED)
    assert plan.success, plan.reason
    _continuity(plan.trajectory, accel=profile is Profile.QUINTIC)
    for k, pose in enumerate(plan.poses):
        np.testing.assert_allclose(plan.trajectory.sample(float(k))[0], pose.angles, atol=1e-12)


def test_tail_forward_unrolls_from_the_tail() -> None:
    plan = plan_cycle(0.05, 1.0, ROBOT, Direction.TAIL_FORWARD, transition=Transition.ANCHORED)
    last = plan.trajectory.segments[-1]
    q = last.sample(0.35)[0]  # u = 0.35: the tail pair (joints 5, 4) moves, joints 2, 3 not yet
    start = last.start
    assert q[4] != pytest.approx(start[4]) and q[1] == pytest.approx(start[1])


def test_anchored_plan_checks_the_servo_speed() -> None:
    plan = plan_cycle(0.10, 0.3, ROBOT, transition=Transition.ANCHORED)
    assert not plan.success
    assert 'servo is rated 5.512 rad/s; phase time must be ≥' in plan.reason


def test_anchored_plan_refuses_a_step_its_shift_cannot_make() -> None:
    plan = plan_cycle(0.15, 1.0, ROBOT, transition=Transition.ANCHORED)
    assert not plan.success
    assert plan.reason.startswith('step length η = 0.15 m: pose A → B: no footprint')
    wide = dataclasses.replace(ROBOT, joints=tuple(
        dataclasses.replace(j, lower=-math.pi, upper=math.pi) for j in ROBOT.joints))
    assert plan_cycle(0.15, 1.0, wide, transition=Transition.ANCHORED).success


def test_joint_transition_is_the_thesis_uniform_interpolation() -> None:
    plan = plan_cycle(0.05, 1.0, ROBOT, transition=Transition.JOINT)
    middle = plan.trajectory.sample(1.5)[0]
    theta = plan.hump_angle
    np.testing.assert_allclose(middle, 0.5 * (pose_a(theta) + pose_b(theta)), atol=1e-12)


@pytest.mark.parametrize('direction', [Direction.HEAD_FORWARD, Direction.TAIL_FORWARD])
def test_anchored_refusal_names_the_joint_and_its_angle_in_degrees(direction: Direction) -> None:
    plan = plan_cycle(0.15, 1.0, ROBOT, direction=direction, transition=Transition.ANCHORED)
    found = re.search(r'its path takes (joint_\d) to ([+-][\d.]+)° \(range '
                      r'\[([+-][\d.]+)°, ([+-][\d.]+)°\]\)', plan.reason)
    assert found is not None, plan.reason
    joint, angle, lo, hi = found.group(1), *(float(g) for g in found.groups()[1:])
    assert joint == 'joint_3' and not lo <= angle <= hi
    assert angle == pytest.approx(-114.36, abs=0.05)


def test_limit_excess_is_empty_for_a_shift_within_the_limits() -> None:
    theta = _theta(0.05)  # at 10 cm the limit-free path already dips to -91.5°
    assert limit_excess(pose_a(theta), pose_b(theta), L, ROBOT.limits()) == []


@pytest.mark.parametrize(('lower_deg', 'found'), [(-103.0, True), (-102.6, False)])
def test_15_cm_shift_needs_a_joint_3_range_to_about_minus_102_8_deg(lower_deg: float,
                                                                     found: bool) -> None:
    # docs/gait.md: the planner finds the 15 cm shift once joint_3 may reach -102.8°.
    theta = _theta(0.15)
    limits = list(ROBOT.limits())
    limits[2] = (math.radians(lower_deg), limits[2][1])
    path = footprint_path(pose_a(theta), pose_b(theta), L, limits)
    assert path.success is found, path.reason
    if found:
        assert math.degrees(path.q[:, 2].min()) > lower_deg
