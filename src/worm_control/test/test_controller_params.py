"""The controller node's parameter table and the controller built from it (no ROS node)."""

from __future__ import annotations

from array import array
from typing import Any

import pytest

from worm_control.config import ControllerConfig
from worm_control.controller_params import (
    build_controller,
    config_changes,
    config_value,
    GAINS,
    LIMITS,
    SPECS,
)
from worm_control.errors import ConfigError
from worm_description.robot import default_robot


DEFAULTS = ControllerConfig.create()


def start_values(**overrides: Any) -> dict[str, Any]:
    values = {s.name: s.default for s in SPECS}
    values.update(overrides)
    return values


def test_table_defaults_are_the_config_defaults() -> None:
    rows = {s.name: s for s in SPECS}
    assert list(rows) == ['law', 'mode', 'rate', *GAINS, 'boundary', 'memory', *LIMITS,
                          'stale_timeout', 'use_model', 'joint_names']
    assert rows['rate'].default == 1.0 / DEFAULTS.period and rows['rate'].range == (0.1, 1000.0)
    for name in GAINS:
        assert rows[name].default == getattr(DEFAULTS, name)[0] and rows[name].dynamic
    for name in LIMITS:
        assert rows[name].default == 0.0 and rows[name].dynamic
    assert rows['joint_names'].default == list(default_robot().joint_names)
    assert [s.name for s in SPECS if s.read_only] == ['joint_names']
    assert not any(s.dynamic for s in SPECS if s.name not in GAINS + LIMITS)


def test_rate_converts_to_a_period() -> None:
    assert config_value('rate', 100.0) == ('period', pytest.approx(0.01))


@pytest.mark.parametrize('rate', [0.0, -5.0, float('inf'), float('nan'), 'fast'])
def test_a_rate_that_is_no_positive_number_is_refused_naming_it(rate: Any) -> None:
    with pytest.raises(ConfigError, match=r'rate .* must be a finite number > 0 \[Hz\]'):
        config_value('rate', rate)


@pytest.mark.parametrize('zero', [0, 0.0, [], ()])
def test_a_zero_limit_means_none(zero: Any) -> None:
    assert config_value('output_limit', zero) == ('output_limit', None)
    assert config_value('integral_limit', zero) == ('integral_limit', None)


def test_integer_arrays_become_float_lists() -> None:
    assert config_value('kp', array('q', [1, 2, 3, 4, 5])) == ('kp', [1.0, 2.0, 3.0, 4.0, 5.0])
    assert config_value('kp', 2) == ('kp', 2)


def test_run_time_changes_convert_and_joint_names_are_refused() -> None:
    assert config_changes({'rate': 50.0, 'output_limit': 0.0}) == {
        'period': pytest.approx(0.02), 'output_limit': None}
    with pytest.raises(ConfigError, match='joint_names is read-only'):
        config_changes({'joint_names': ('a', 'b', 'c', 'd', 'e')})


def test_default_values_build_the_default_controller() -> None:
    config = build_controller(start_values()).config
    assert config == DEFAULTS


def test_start_values_build_per_joint_gains_and_the_period() -> None:
    config = build_controller(start_values(law='pid', rate=100.0, ki=(1, 2, 3, 4, 5),
                                           output_limit=0.3)).config
    assert (config.law, config.period, config.ki) == ('pid', 0.01, (1.0, 2.0, 3.0, 4.0, 5.0))
    assert config.output_limit == (0.3,) * 5 and config.integral_limit == ()


def test_other_joint_names_rename_the_robot_joints() -> None:
    names = ('a', 'b', 'c', 'd', 'e')
    config = build_controller(start_values(joint_names=names)).config
    assert config.joint_names == names and config.joint_limits == DEFAULTS.joint_limits


@pytest.mark.parametrize(('name', 'value', 'match'), [
    ('law', 'foo', "law 'foo' is not one of pd, pid, fpid, smc"),
    ('kp', -1.0, r'kp\[0\] = -1.0 must be a finite number >= 0'),
    ('ki', (1.0, 2.0, 3.0), 'ki has 3 values for 5 joints'),
])
def test_a_bad_start_value_is_refused_naming_it(name: str, value: Any, match: str) -> None:
    with pytest.raises(ConfigError, match=match):
        build_controller(start_values(**{name: value}))
