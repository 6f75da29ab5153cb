"""The controller node's parameter table, its config builder and its run-time update (no node)."""

from __future__ import annotations

from array import array
from typing import Any

import pytest

from worm_control.config import ControllerConfig
from worm_control.controller_params import (
    config_from,
    config_value,
    GAINS,
    LIMITS,
    make_controller,
    PARAMETERS,
    READ_ONLY,
    reconfigure,
)
from worm_control.errors import ConfigError
from worm_description.robot import default_robot


DEFAULTS = ControllerConfig.create()


def start_values(**overrides: Any) -> dict[str, Any]:
    values = {s.name: s.default for s in PARAMETERS}
    values.update(overrides)
    return values


def test_table_defaults_are_the_config_defaults() -> None:
    rows = {s.name: s for s in PARAMETERS}
    assert list(rows) == ['law', 'mode', 'rate', *GAINS, 'boundary', 'memory', *LIMITS,
                          'stale_timeout', 'use_model', 'joint_names']
    assert rows['rate'].default == 1.0 / DEFAULTS.period and rows['rate'].range == (0.1, 1000.0)
    for name in GAINS:
        assert rows[name].default == getattr(DEFAULTS, name)[0] and rows[name].dynamic
    for name in LIMITS:
        assert rows[name].default == 0.0 and rows[name].dynamic
    assert rows['joint_names'].default == list(default_robot().joint_names)
    assert [s.name for s in PARAMETERS if s.read_only] == list(READ_ONLY) == ['joint_names']
    assert not any(s.dynamic for s in PARAMETERS if s.name not in GAINS + LIMITS)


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
    config = reconfigure(DEFAULTS.with_update({'output_limit': 0.5}),
                         {'rate': 40.0, 'output_limit': 0.0, 'kp': 2})
    assert (config.period, config.output_limit, config.kp) == (0.025, (), (2.0,) * 5)
    with pytest.raises(ConfigError, match=r'^parameter\(s\) joint_names are read-only'):
        reconfigure(DEFAULTS, {'joint_names': ('a', 'b', 'c', 'd', 'e')})


@pytest.mark.parametrize(('changes', 'match'), [
    ({'kp': -1.0}, r'kp\[0\] = -1.0'),
    ({'kd': [0.1, 0.2]}, 'kd has 2 values for 5 joints'),
    ({'law': 'lqr'}, "law 'lqr' is not one of"),
    ({'mode': 'velocity'}, "mode 'velocity'"),
    ({'stale_timeout': 0.0}, 'stale_timeout 0.0'),
    ({'memory': 1}, 'memory 1'),
    ({'rate': 0.0}, r'rate 0.0 must be a finite number > 0 \[Hz\]'),
    ({'gain': 1.0}, 'unknown controller parameter'),
    ({'kp': True}, r'bad controller parameter: .*bool'),
])
def test_a_bad_run_time_change_is_refused_naming_it(changes: dict[str, Any], match: str) -> None:
    with pytest.raises(ConfigError, match=match):
        reconfigure(DEFAULTS, changes)


def test_default_values_build_the_default_config() -> None:
    assert config_from(start_values()) == DEFAULTS


def test_start_values_build_per_joint_gains_and_the_period() -> None:
    config = config_from(start_values(law='pid', rate=100.0, ki=(1, 2, 3, 4, 5),
                                      output_limit=0.3))
    assert (config.law, config.period, config.ki) == ('pid', 0.01, (1.0, 2.0, 3.0, 4.0, 5.0))
    assert config.output_limit == (0.3,) * 5 and config.integral_limit == ()


def test_other_joint_names_rename_the_robot_joints() -> None:
    names = ('a', 'b', 'c', 'd', 'e')
    config = config_from(start_values(joint_names=names))
    assert config.joint_names == names and config.joint_limits == DEFAULTS.joint_limits
    assert make_controller(config).config == config


def test_joint_names_of_another_count_are_refused() -> None:
    with pytest.raises(ConfigError, match=r'joint_names has 2 values for 5 joints'):
        config_from(start_values(joint_names=('a', 'b')))


@pytest.mark.parametrize(('name', 'value', 'match'), [
    ('law', 'foo', "law 'foo' is not one of pd, pid, fpid, smc"),
    ('kp', -1.0, r'kp\[0\] = -1.0 must be a finite number >= 0'),
    ('ki', (1.0, 2.0, 3.0), 'ki has 3 values for 5 joints'),
])
def test_a_bad_start_value_is_refused_naming_it(name: str, value: Any, match: str) -> None:
    with pytest.raises(ConfigError, match=match):
        config_from(start_values(**{name: value}))
