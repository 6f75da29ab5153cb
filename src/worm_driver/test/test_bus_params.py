"""The bus node's parameter table and how its values become a validated config."""

from __future__ import annotations

import pytest

from worm_driver.bus_params import config_from, PARAMETERS, reconfigure, RUNTIME
from worm_driver.config import BusConfig, FIXED_WHILE_RUNNING, SafeAction
from worm_driver.errors import DriverConfigError


def _values() -> dict[str, object]:
    return {p.name: p.default for p in PARAMETERS}


def test_parameter_defaults_build_the_default_config() -> None:
    assert config_from(_values()) == BusConfig()
    assert RUNTIME <= {p.name for p in PARAMETERS}
    assert {p.name for p in PARAMETERS if p.read_only} == FIXED_WHILE_RUNNING
    assert all(p.description and not p.dynamic for p in PARAMETERS)
    assert [p.default for p in PARAMETERS if p.name in ('on_timeout', 'ids')] == [
        [1, 2, 3, 4, 5], 'hold']  # ROS values: lists, enums by value


def test_config_from_names_a_bad_value() -> None:
    with pytest.raises(DriverConfigError, match=r'homes has 4 values for 5 servo ids'):
        config_from(dict(_values(), homes=[498, 415, 548, 476]))
    with pytest.raises(DriverConfigError, match=r'unknown bus parameter\(s\): speed'):
        config_from(dict(_values(), speed=1))


def test_reconfigure_accepts_every_field_but_the_joint_set() -> None:
    config = BusConfig()
    new = reconfigure(config, {'on_timeout': 'unload', 'watchdog_timeout': 1.0})
    assert (new.on_timeout, new.watchdog_timeout) == (SafeAction.UNLOAD, 1.0)
    moved = reconfigure(config, {'port': '/dev/ttyUSB1', 'retries': 1, 'homes': [500] * 5})
    assert (moved.port, moved.retries, moved.homes) == ('/dev/ttyUSB1', 1, (500,) * 5)
    with pytest.raises(DriverConfigError,
                       match=r'ids, joint_names are read-only at run time'):
        reconfigure(config, {'joint_names': list('abcde'), 'ids': [1, 2, 3, 4, 6]})
    with pytest.raises(DriverConfigError, match=r'read_rate = 0.0 is out of range'):
        reconfigure(config, {'read_rate': 0.0})
