import dataclasses
import math
import re

from hypothesis import given
from hypothesis import strategies as st
import pytest

from worm_description.robot import default_robot
from worm_gait.errors import GaitParameterError
from worm_gait.ik import hump_angle, max_step_length, solve_step, step_length
from worm_gait.table import reproduce_table, TABLE_6_1


ROBOT = default_robot()


def test_table_6_1_theta_column_is_reproduced_within_0_02_deg() -> None:
    rows = reproduce_table(ROBOT)
    assert len(rows) == len(TABLE_6_1) == 11
    for row in rows:
        assert abs(row.difference_deg) <= 0.02, row


def test_table_rows_beyond_the_joint_limits_are_marked_unreachable() -> None:
    rows = {round(r.step_length * 100, 1): r for r in reproduce_table(ROBOT)}
    assert rows[15.0].reachable
    assert not rows[20.0].reachable
    assert '108.20°' in rows[20.0].reason


@given(st.floats(1e-4, 0.15))
def test_ik_round_trips_step_length(eta: float) -> None:
    result = solve_step(eta, ROBOT)
    assert result.success
    assert step_length(result.hump_angle, ROBOT.pitch) == pytest.approx(eta, rel=1e-9)


@given(st.floats(1e-3, math.pi / 2))
def test_ik_round_trips_hump_angle(theta: float) -> None:
    assert hump_angle(step_length(theta, ROBOT.pitch), ROBOT.pitch) == pytest.approx(theta)


@pytest.mark.parametrize(('eta', 'match'), [
    (math.nan, 'η = nan is not finite'),
    (math.inf, 'η = inf is not finite'),
    (0.0, 'η = 0.0 m must be > 0'),
    (-0.01, 'η = -0.01 m must be > 0'),
    (0.4, 'η = 0.4 m is beyond the geometric limit 4l = 0.3048 m'),
    (0.2, r'η = 0.2 m: θ = 108.20° puts joint_2 at \+108.20° in pose A'),
])
def test_ik_refuses_with_a_reason_naming_the_value(eta: float, match: str) -> None:
    result = solve_step(eta, ROBOT)
    assert not result.success
    assert math.isnan(result.hump_angle)
    assert re.search(match, result.reason), result.reason


def test_ik_uses_the_home_offsets_of_the_servo_range() -> None:
    # joint_5 home 366 units: its servo range is −87.84° .. +152.16°; make it the one that binds
    # by widening its upper limit and flipping its direction so +θ needs the short side.
    joints = list(ROBOT.joints)
    joints[4] = dataclasses.replace(joints[4], direction=-1, upper=math.pi)
    robot = dataclasses.replace(ROBOT, joints=tuple(joints))
    assert solve_step(step_length(math.radians(87.0), robot.pitch), robot).success
    refused = solve_step(step_length(math.radians(88.0), robot.pitch), robot)
    assert not refused.success
    assert 'joint_5 at +88.00° in pose A' in refused.reason and '+87.84°' in refused.reason


def test_max_step_length_is_2l_for_the_90_deg_limits() -> None:
    assert max_step_length(ROBOT) == pytest.approx(2 * ROBOT.pitch)
    assert solve_step(max_step_length(ROBOT), ROBOT).success


def test_hump_angle_raises_outside_the_geometry() -> None:
    with pytest.raises(GaitParameterError, match='η = 0.5 m is outside'):
        hump_angle(0.5, ROBOT.pitch)


@pytest.mark.parametrize('eta', [0.15241, 0.1524001, 0.15240000001])
def test_ik_refusal_just_past_the_limit_prints_an_angle_outside_the_range(eta: float) -> None:
    reason = solve_step(eta).reason
    found = re.search(r'at ([+-][\d.]+)° in pose \w+, outside its range '
                      r'\[([+-][\d.]+)°, ([+-][\d.]+)°\]', reason)
    assert found is not None, reason
    angle, lo, hi = (float(g) for g in found.groups())
    assert not lo <= angle <= hi, reason
