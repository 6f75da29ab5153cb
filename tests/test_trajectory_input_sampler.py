"""The controller's trajectory sampler is the planner's interpolation (worm_gait's Segment)."""

from __future__ import annotations

import numpy as np

from worm_control.joint_trajectory import plan_trajectory, TrajectoryPoint
from worm_description.robot import default_robot
from worm_gait.trajectory import Segment


NAMES = tuple(default_robot().joint_names)
LIMITS = default_robot().limits()
Q0, Q1 = np.array([0.1, -0.2, 0.3, 0.0, -0.1]), np.array([0.4, 0.2, -0.3, 0.5, 0.2])


def _compare(points: list[TrajectoryPoint], segment: Segment) -> None:
    traj = plan_trajectory(NAMES, LIMITS, NAMES, points, 3.0, 3.0)
    for tau in np.linspace(0.0, segment.duration, 17):
        q, qd, _ = segment.sample(tau)
        got = traj.sample(3.0 + tau)
        assert got is not None
        np.testing.assert_allclose(got.positions, q, atol=1e-12)
        if tau < segment.duration:  # at the end the trajectory holds at rest
            np.testing.assert_allclose(got.velocities, qd, atol=1e-12)


def test_positions_only_sample_as_the_planners_rest_to_rest_cubic() -> None:
    _compare([TrajectoryPoint(0.0, Q0), TrajectoryPoint(0.8, Q1)], Segment.cubic(Q0, Q1, 0.8))


def test_velocities_sample_as_the_planners_cubic_hermite() -> None:
    v0, v1 = np.full(5, 0.3), np.full(5, -0.2)
    _compare([TrajectoryPoint(0.0, Q0, v0), TrajectoryPoint(1.2, Q1, v1)],
             Segment.cubic(Q0, Q1, 1.2, v0, v1))


def test_accelerations_sample_as_the_planners_quintic() -> None:
    v0, v1, a0, a1 = np.full(5, 0.3), np.zeros(5), np.full(5, 1.0), np.full(5, -0.5)
    _compare([TrajectoryPoint(0.0, Q0, v0, a0), TrajectoryPoint(1.0, Q1, v1, a1)],
             Segment.quintic(Q0, Q1, 1.0, v0, v1, a0, a1))
