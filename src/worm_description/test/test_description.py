"""The robot description: the thesis' robot, overrides that name bad values, health records."""

from __future__ import annotations

import math

import pytest

from worm_description.errors import ParameterError, WormError
from worm_description.health import Health, Level
from worm_description.robot import default_robot, RAD_PER_UNIT, surface, SURFACES


def test_the_default_robot_is_the_thesis_five_servo_chain() -> None:
    robot = default_robot()
    assert robot.n_joints == 5 and len(robot.links) == 6
    assert robot.joint_names == tuple(f'joint_{i}' for i in range(1, 6))
    assert robot.pitch == pytest.approx(0.0762)
    assert RAD_PER_UNIT == pytest.approx(math.radians(0.24))


def test_overrides_replace_per_joint_values_and_scalars() -> None:
    robot = default_robot().with_overrides({'joint_names': ['a', 'b', 'c', 'd', 'e'],
                                            'pitch': 0.08})
    assert robot.joint_names == ('a', 'b', 'c', 'd', 'e') and robot.pitch == 0.08


@pytest.mark.parametrize(('values', 'message'), [
    ({'wheels': 4}, 'unknown robot parameter\\(s\\): wheels'),
    ({'homes': [500, 500]}, 'homes has 2 values for 5 joints'),
    ({'servo_ids': [1, 1, 2, 3, 4]}, 'servo IDs must be unique'),
    ({'pitch': 0.0}, 'pitch 0.0 must be > 0'),
])
def test_bad_overrides_are_refused_naming_the_value(values: dict, message: str) -> None:
    with pytest.raises(ParameterError, match=message):
        default_robot().with_overrides(values)


def test_surfaces_are_table_6_2_and_unknown_names_list_the_presets() -> None:
    assert {n: (s.mu_static, s.mu_kinetic) for n, s in SURFACES.items()}['wood'] == (0.6, 0.5)
    with pytest.raises(ParameterError, match='presets: paper, rugged_fabric'):
        surface('ice')
    assert issubclass(ParameterError, WormError) and issubclass(ParameterError, ValueError)


def test_health_of_turns_values_into_text_in_order() -> None:
    health = Health.of('bus', Level.WARN, 'slow', {'rate': 40.5, 'port': '/dev/tty0'}, 'hw')
    assert health.values == (('rate', '40.5'), ('port', '/dev/tty0'))
    assert health.as_dict() == {'rate': '40.5', 'port': '/dev/tty0'}
    assert (health.level, health.hardware_id) == (Level.WARN, 'hw')
    assert [int(level) for level in Level] == [0, 1, 2, 3]


def test_shared_checks_name_the_bad_value_in_the_callers_error() -> None:
    from worm_description.checks import check_joint_names, check_rate
    check_rate('rate', 50.0, 100.0, ValueError)
    for bad in (0.0, -1.0, math.inf, math.nan, 101.0):
        with pytest.raises(KeyError, match=f'rate {bad} Hz must be in'):
            check_rate('rate', bad, 100.0, KeyError)
    check_joint_names(('a', 'b'), ValueError)
    for names in ((), ('a', 'a'), ('a', ''), ('a', 3)):
        with pytest.raises(ParameterError, match='must be unique non-empty names'):
            check_joint_names(names, ParameterError)
