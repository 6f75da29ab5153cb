import logging
import math

import pytest

from worm_description.robot import default_robot, RAD_PER_UNIT
from worm_driver.errors import MappingError
from worm_driver.mapping import JointMap, JointMapping


def test_default_mapping_uses_the_robot_homes_and_ids():
    m = JointMapping.from_robot()
    assert m.ids == (1, 2, 3, 4, 5)
    assert [j.home for j in m.joints] == [j.home_units for j in default_robot().joints]
    assert m.to_units('joint_2', 0.0) == 415
    assert m.to_radians(3, 548) == 0.0


def test_direction_flips_the_sign_and_round_trips():
    j = JointMap('joint_1', 1, 498, -1, -1.0, 1.0)
    assert j.to_units(10 * RAD_PER_UNIT) == 488
    assert j.to_radians(j.to_units(0.3)) == pytest.approx(0.3, abs=RAD_PER_UNIT / 2)


def test_mapping_refuses_nan_and_out_of_range_with_the_numbers():
    m = JointMapping.from_robot()
    with pytest.raises(MappingError, match='joint_1: position nan is not a finite number'):
        m.to_units('joint_1', math.nan)
    with pytest.raises(MappingError, match=r'joint_1: position 2.0000 rad is outside \[-1.5'):
        m.to_units('joint_1', 2.0)
    with pytest.raises(MappingError, match="unknown joint 'joint_9'"):
        m.to_units('joint_9', 0.0)
    with pytest.raises(MappingError, match='no joint is driven by servo ID 9'):
        m.to_radians(9, 500)


def test_limits_are_the_joint_limits_intersected_with_the_servo_range():
    m = JointMapping.from_robot()
    j5 = m.joint('joint_5')  # home 366: 0 units is -87.84 degrees, inside -90
    assert j5.lower == pytest.approx(-366 * RAD_PER_UNIT)
    assert j5.upper == pytest.approx(math.pi / 2)


def test_clamping_happens_only_when_asked_and_warns(caplog):
    m = JointMapping.from_robot(clamp=True)
    with caplog.at_level(logging.WARNING, logger='worm_driver.mapping'):
        assert m.to_units('joint_1', 5.0) == 498 + 375
    assert 'joint_1: position 5.0000 rad clamped to 1.5708' in caplog.text


def test_mapping_refuses_repeated_ids():
    j = JointMap('a', 1, 500, 1, -1.0, 1.0)
    with pytest.raises(MappingError, match='must be unique'):
        JointMapping([j, JointMap('b', 1, 500, 1, -1.0, 1.0)])
