from dataclasses import replace
import re

import pytest

from worm_driver.config import BusConfig
from worm_driver.errors import DriverConfigError
from worm_driver.health import bus_health, BusStatus, Level, servo_health, ServoStatus


LIMITS = BusConfig().health_limits()
FRESH = ServoStatus(1, 'joint_1', position=500, temperature=30.0, voltage=7.4, loaded=True,
                    last_reply=10.0, last_telemetry=10.0)


@pytest.mark.parametrize(('changes', 'level', 'text'), [
    ({}, Level.OK, 'OK'),
    ({'temperature': 66.0}, Level.WARN, 'temperature 66 °C >= 65'),
    ({'temperature': 76.0}, Level.ERROR, 'temperature 76 °C >= 75'),
    ({'voltage': 6.1}, Level.WARN, 'voltage 6.10 V is low'),
    ({'voltage': 5.5}, Level.ERROR, r'voltage 5.50 V outside \[6.00, 8.40\]'),
    ({'voltage': 9.0}, Level.ERROR, 'voltage 9.00 V outside'),
    ({'missing': True, 'consecutive_failures': 3}, Level.ERROR, 'not answering'),
    ({'consecutive_failures': 1}, Level.WARN, '1 failed read'),
    ({'safe': True}, Level.ERROR, 'unloaded for safety'),
    ({'last_reply': 5.0}, Level.STALE, r'last reply 5.0 s ago'),
    ({'last_reply': None}, Level.STALE, 'never'),
])
def test_servo_health_levels_follow_the_thresholds(changes, level, text):
    health = servo_health(replace(FRESH, **changes), LIMITS, now=10.0)
    assert health.level is level
    assert health.as_dict()['temperature']
    assert re.search(text, health.message)


def test_bus_health_reports_disconnection_watchdog_and_failures():
    ok = BusStatus('/dev/ttyUSB0', 'active', True)
    assert bus_health(ok).level is Level.OK
    lost = bus_health(BusStatus('/dev/ttyUSB0', 'disconnected', False, last_error='gone'))
    assert lost.level is Level.ERROR and 'gone' in lost.message
    assert bus_health(BusStatus('p', 'watchdog', True)).level is Level.WARN
    flaky = bus_health(BusStatus('p', 'active', True, failure_ratio=0.2))
    assert flaky.level is Level.WARN and '20% of transactions failed' in flaky.message


@pytest.mark.parametrize('action', ['hold', 'unload'])
def test_the_watchdog_warning_names_the_action_applied(action):
    health = bus_health(BusStatus('p', 'watchdog', True, on_timeout=action))
    assert health.level is Level.WARN
    assert health.message == f'no joint command within the watchdog timeout: {action} applied'
    assert bus_health(BusStatus('p', 'active', True, on_timeout=action)).message == 'active'


@pytest.mark.parametrize(('kwargs', 'match'), [
    ({'homes': (1, 2, 3)}, 'homes has 3 values for 5 servo ids'),
    ({'directions': (1, 1, 2, 1, 1)}, 'joint_3: direction 2 must be 1 or -1'),
    ({'ids': (1, 1, 3, 4, 5)}, r'servo IDs must be unique'),
    ({'on_timeout': 'panic'}, "on_timeout 'panic' must be one of hold|unload"),
    ({'echo': 'maybe'}, "echo 'maybe' must be one of off|on|auto"),
    ({'read_rate': 0.0}, 'read_rate = 0.0 is out of range'),
    ({'telemetry_rate': 100.0}, 'telemetry_rate = 100.0 is out of range'),
    ({'move_time_max_ms': 40000}, 'move_time_max_ms = 40000'),
    ({'timeout': 0.0}, 'bus timeout 0.0 s'),
    ({'lower_limits': (0.0,) * 5, 'upper_limits': (float('nan'),) * 5}, 'finite and ordered'),
])
def test_driver_config_refuses_bad_parameters_naming_them(kwargs, match):
    with pytest.raises(DriverConfigError, match=match):
        BusConfig(**kwargs)


def test_driver_config_from_parameters_refuses_unknown_names_and_takes_lists():
    cfg = BusConfig.from_parameters({'homes': [500, 500, 500, 500, 500], 'echo': 'off'})
    assert cfg.homes == (500,) * 5 and cfg.mapping().to_units('joint_1', 0.0) == 500
    with pytest.raises(DriverConfigError, match='unknown bus parameter.*: speed'):
        BusConfig.from_parameters({'speed': 1})
