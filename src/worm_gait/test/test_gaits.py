import math

import numpy as np
import pytest

from worm_description.robot import default_robot
from worm_gait.errors import GaitParameterError
from worm_gait.gaits import (
    cycle_poses,
    Direction,
    displacement_per_cycle,
    displacement_upper_bound,
    hump_poses,
    phase_names,
    pose_a,
    pose_b,
    shift_extension,
)
from worm_gait.kinematics import body_length, fk_closed_form
from worm_gait.trajectory import Segment


PITCH = default_robot().pitch


def test_pose_a_and_b_are_the_thesis_gaits() -> None:
    t = 0.3
    np.testing.assert_array_equal(pose_a(t), [0, t, -t, -t, t])
    np.testing.assert_array_equal(pose_b(t), [t, -t, -t, t, 0])


def test_head_forward_cycle_is_home_a_b_home() -> None:
    poses = cycle_poses(0.3, 5, Direction.HEAD_FORWARD)
    assert phase_names(poses) == ('home->A', 'A->B', 'B->home')


def test_tail_forward_cycle_is_the_reverse() -> None:
    poses = cycle_poses(0.3, 5, Direction.TAIL_FORWARD)
    assert phase_names(poses) == ('home->B', 'B->A', 'A->home')


def test_hump_travels_from_tail_to_head_for_seven_joints() -> None:
    poses = hump_poses(0.2, 7)
    assert [p.name for p in poses] == ['A', 'B', 'C', 'D']
    starts = [int(np.flatnonzero(p.array())[0]) for p in poses]
    assert starts == [3, 2, 1, 0]
    for p in poses:
        assert body_length(fk_closed_form(p.angles, PITCH)) == pytest.approx(
            6 * PITCH + 2 * PITCH * math.cos(0.2))


def test_gait_refuses_fewer_than_five_joints() -> None:
    with pytest.raises(GaitParameterError, match='at least 5 joints, got 4'):
        hump_poses(0.2, 4)


def test_home_to_a_pulls_the_tail_by_eta() -> None:
    theta = 0.5
    eta = 2 * PITCH * (1 - math.cos(theta))
    home = body_length(fk_closed_form(np.zeros(5), PITCH))
    assert home - body_length(fk_closed_form(pose_a(theta), PITCH)) == pytest.approx(eta)
    assert displacement_per_cycle(eta, Direction.TAIL_FORWARD) == -eta


@pytest.mark.parametrize('theta', [0.2, 0.8, 1.5])
def test_shift_extension_is_the_largest_length_gain_along_a_to_b(theta: float) -> None:
    seg = Segment.cubic(pose_a(theta), pose_b(theta), 1.0)
    lengths = [body_length(fk_closed_form(seg.sample(t)[0], PITCH))
               for t in np.linspace(0, 1, 401)]
    base = 4 * PITCH + 2 * PITCH * math.cos(theta)
    assert max(lengths) - base == pytest.approx(shift_extension(theta, PITCH), rel=1e-6)


def test_upper_bound_adds_one_extension_per_hump_shift() -> None:
    eta = 0.02
    theta = math.acos(1 - eta / (2 * PITCH))
    ext = shift_extension(theta, PITCH)
    assert displacement_upper_bound(eta, PITCH, 5) == pytest.approx(eta + ext)
    assert displacement_upper_bound(eta, PITCH, 7) == pytest.approx(eta + 3 * ext)
