import math

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from worm_description.robot import default_robot
from worm_gait.errors import KinematicsError
from worm_gait.gaits import pose_a, pose_b
from worm_gait.kinematics import (
    body_length,
    fk_closed_form,
    FkMethod,
    forward_kinematics,
    link_poses,
    to_thesis_plane,
)
from worm_gait.kinematics.motor import link_motors, point, point_coords, translator


PITCH = default_robot().pitch
angles = st.floats(-math.pi, math.pi, allow_nan=False)


@settings(max_examples=40, deadline=None)
@given(st.integers(5, 8).flatmap(lambda n: st.lists(angles, min_size=n, max_size=n)))
def test_four_fk_methods_agree_to_1e_12(q: list[float]) -> None:
    ref = fk_closed_form(q, PITCH)
    for method in (FkMethod.ROTOR, FkMethod.MOTOR, FkMethod.SCREW):
        assert np.abs(forward_kinematics(q, PITCH, method) - ref).max() < 1e-12, method


def test_fk_returns_head_tip_joints_and_tail_tip() -> None:
    pts = fk_closed_form(np.zeros(5), PITCH)
    assert pts.shape == (7, 3)
    np.testing.assert_allclose(pts[:, 0], -PITCH * np.arange(7))
    assert np.all(pts[:, 1:] == 0.0)


def test_positive_joint_angle_lifts_the_tailward_link() -> None:
    a = 0.4
    pts = fk_closed_form([a, 0, 0, 0, 0], PITCH)
    np.testing.assert_allclose(pts[2] - pts[1], PITCH * np.array([-math.cos(a), 0, math.sin(a)]))


@pytest.mark.parametrize('theta', [0.1, math.radians(29.68), 1.2, math.pi / 2])
@pytest.mark.parametrize('pose', [pose_a, pose_b])
def test_pose_a_and_b_body_length_is_4l_plus_2l_cos_theta(pose, theta: float) -> None:
    for method in FkMethod:
        pts = forward_kinematics(pose(theta), PITCH, method)
        assert body_length(pts) == pytest.approx(4 * PITCH + 2 * PITCH * math.cos(theta))
        assert pts[-1, 2] == pytest.approx(0.0, abs=1e-15)


def test_pose_a_points_match_the_thesis_gait_1_coordinates() -> None:
    t, length = 0.5, PITCH
    thesis = np.array([(0, 0), (length, 0), (2 * length, 0),
                       (2 * length + length * math.cos(t), length * math.sin(t)),
                       (3 * length + length * math.cos(t), length * math.sin(t)),
                       (3 * length + 2 * length * math.cos(t), 0),
                       (4 * length + 2 * length * math.cos(t), 0)])
    np.testing.assert_allclose(to_thesis_plane(fk_closed_form(pose_a(t), PITCH)), thesis,
                               atol=1e-15)


def test_link_poses_put_link_frames_at_head_tip_and_joints() -> None:
    q = [0.3, -0.2, 0.5, 0.1, -0.4]
    poses = link_poses(q, PITCH)
    pts = fk_closed_form(q, PITCH)
    assert poses.names == tuple(f'link_{i}' for i in range(1, 7))
    np.testing.assert_allclose(poses.origins, pts[:-1])
    np.testing.assert_allclose(poses.pitches, np.concatenate([[0], np.cumsum(q)]))
    for i in range(6):     # each link's −x end, l away, is the next point
        far = poses.transform(i) @ np.array([-PITCH, 0, 0, 1])
        np.testing.assert_allclose(far[:3], pts[i + 1], atol=1e-15)


def test_link_motors_agree_with_link_poses() -> None:
    q = [0.7, -1.1, 0.2, 0.9, -0.3, 0.4]
    poses = link_poses(q, PITCH)
    frames = link_motors(q, PITCH)
    unit_x = np.array([1.0, 0, 0])
    for i in range(len(q) + 1):
        origin = point_coords(frames[i].sandwich(point(np.zeros(3))))
        tip = point_coords(frames[i].sandwich(point(unit_x)))
        np.testing.assert_allclose(origin, poses.origins[i], atol=1e-14)
        np.testing.assert_allclose(tip - origin, poses.rotation(i) @ unit_x, atol=1e-14)


def test_translator_moves_a_point_by_its_vector() -> None:
    t = np.array([0.1, -0.2, 0.3])
    moved = point_coords(translator(t).sandwich(point([1.0, 2.0, 3.0])))
    np.testing.assert_allclose(moved, [1.1, 1.8, 3.3])


def test_fk_rejects_nan_joint_angles() -> None:
    with pytest.raises(KinematicsError, match='non-finite'):
        fk_closed_form([0, math.nan, 0, 0, 0], PITCH)


def test_fk_rejects_non_positive_pitch() -> None:
    with pytest.raises(KinematicsError, match='pitch -1'):
        forward_kinematics([0.0] * 5, -1.0, FkMethod.SCREW)


def test_fk_rejects_a_2d_joint_array() -> None:
    with pytest.raises(KinematicsError, match=r'shape \(2, 2\)'):
        fk_closed_form(np.zeros((2, 2)), PITCH)


def test_link_poses_reject_wrong_number_of_names() -> None:
    with pytest.raises(KinematicsError, match='2 link names for 6 links'):
        link_poses([0.0] * 5, PITCH, names=['a', 'b'])
