import math

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from worm_description.robot import default_robot
from worm_gait.cycle import check_speed, min_phase_time, plan_cycle
from worm_gait.errors import TrajectoryError
from worm_gait.gaits import Direction
from worm_gait.trajectory import Profile, Segment, Trajectory


ROBOT = default_robot()
vals = st.lists(st.floats(-2, 2), min_size=5, max_size=5)


@settings(max_examples=30, deadline=None)
@given(vals, vals, vals, st.floats(0.05, 5.0))
def test_cubic_meets_its_boundary_conditions(q0, qf, v0, duration: float) -> None:
    seg = Segment.cubic(q0, qf, duration, v0=v0)
    q, qd, _ = seg.sample(0.0)
    np.testing.assert_allclose(q, q0, atol=1e-12)
    np.testing.assert_allclose(qd, v0, atol=1e-9)
    q, qd, _ = seg.sample(duration)
    np.testing.assert_allclose(q, qf, atol=1e-9)
    np.testing.assert_allclose(qd, 0.0, atol=1e-9)


def test_rest_to_rest_cubic_has_craigs_coefficients() -> None:
    seg = Segment.cubic([0.1], [0.7], 2.0)
    np.testing.assert_allclose(seg.coeffs[:, 0], [0.1, 0.0, 3 * 0.6 / 4, -2 * 0.6 / 8])


@settings(max_examples=30, deadline=None)
@given(vals, vals, vals, vals, st.floats(0.05, 5.0))
def test_quintic_meets_position_velocity_and_acceleration(q0, qf, v0, a0, duration) -> None:
    seg = Segment.quintic(q0, qf, duration, v0=v0, a0=a0)
    q, qd, qdd = seg.sample(0.0)
    np.testing.assert_allclose(np.concatenate([q, qd, qdd]), np.concatenate([q0, v0, a0]),
                               atol=1e-9)
    q, qd, qdd = seg.sample(duration)
    np.testing.assert_allclose(q, qf, atol=1e-7)
    np.testing.assert_allclose(np.concatenate([qd, qdd]), 0.0, atol=1e-6)


@pytest.mark.parametrize(('profile', 'factor'), [(Profile.CUBIC, 1.5), (Profile.QUINTIC, 1.875)])
def test_peak_speed_of_rest_to_rest_segment(profile: Profile, factor: float) -> None:
    seg = Segment.between([0.0, 0.0], [0.3, -1.2], 0.8, profile)
    speed, joint = seg.peak_speed()
    assert joint == 1
    assert speed == pytest.approx(factor * 1.2 / 0.8)


@pytest.mark.parametrize('profile', list(Profile))
def test_cycle_is_continuous_at_every_phase_boundary(profile: Profile) -> None:
    plan = plan_cycle(0.02, 0.7, ROBOT, Direction.HEAD_FORWARD, profile)
    assert plan.success and plan.trajectory is not None
    traj = plan.trajectory
    eps = 1e-7
    for edge in traj.boundaries[1:-1]:
        before, after = traj.sample(edge - eps), traj.sample(edge + eps)
        for k in range(2 if profile is Profile.CUBIC else 3):
            assert np.abs(before[k] - after[k]).max() < 1e-4 * (10 ** k)
        np.testing.assert_allclose(traj.sample(edge)[1], 0.0, atol=1e-12)


def test_cycle_visits_its_key_poses_at_phase_boundaries() -> None:
    plan = plan_cycle(0.02, 0.5, ROBOT)
    assert plan.trajectory is not None
    for pose, edge in zip(plan.poses, plan.trajectory.boundaries, strict=True):
        np.testing.assert_allclose(plan.trajectory.sample(edge)[0], pose.angles, atol=1e-12)


def test_sample_at_rate_includes_both_ends() -> None:
    plan = plan_cycle(0.02, 1.0, ROBOT)
    assert plan.trajectory is not None
    samples = plan.trajectory.sample_at_rate(50.0)
    assert samples.t.shape == (151,) and samples.q.shape == (151, 5)
    assert samples.t[-1] == pytest.approx(3.0)
    assert list(np.unique(samples.phase)) == [0, 1, 2]


def test_speed_check_refuses_a_phase_too_short_with_the_numbers() -> None:
    plan = plan_cycle(0.02, 0.1, ROBOT)
    assert not plan.success
    assert 'joint_2 needs 15.543 rad/s in A->B (phase time 0.1 s)' in plan.reason
    assert f'rated {ROBOT.servo.max_speed:.3f} rad/s' in plan.reason
    assert 'phase time must be ≥ 0.282 s' in plan.reason


def test_min_phase_time_is_exactly_at_the_rated_speed() -> None:
    plan = plan_cycle(0.02, 1.0, ROBOT)
    t_min = min_phase_time(plan.hump_angle, ROBOT)
    fast = Trajectory.through([p.angles for p in plan.poses], ['a', 'b', 'c'], t_min)
    assert check_speed(fast, ROBOT).ok
    assert not check_speed(Trajectory.through([p.angles for p in plan.poses], ['a', 'b', 'c'],
                                              t_min * 0.99), ROBOT).ok


def test_plan_refuses_bad_phase_time_and_direction() -> None:
    assert 'phase time nan s' in plan_cycle(0.02, math.nan, ROBOT).reason
    assert 'direction 2 must be' in plan_cycle(0.02, 1.0, ROBOT, direction=2).reason


def test_segment_refuses_zero_duration() -> None:
    with pytest.raises(TrajectoryError, match='duration 0.0 s'):
        Segment.cubic([0.0], [1.0], 0.0)


def test_segment_refuses_mismatched_end_pose() -> None:
    with pytest.raises(TrajectoryError, match='end pose must be 2 finite values'):
        Segment.cubic([0.0, 0.0], [1.0], 1.0)


def test_trajectory_refuses_name_count_mismatch() -> None:
    with pytest.raises(TrajectoryError, match='1 names for 2 segments'):
        Trajectory.through([[0.0], [1.0], [0.0]], ['x'], 1.0)
