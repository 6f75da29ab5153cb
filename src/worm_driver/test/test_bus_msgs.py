"""The bus node's glue: parameter table, config building and message conversion."""

from __future__ import annotations

import logging
import math

import pytest

from worm_driver.bus_msgs import (
    config_from,
    diagnostic_array,
    ForwardHandler,
    joint_state_msg,
    PARAMETERS,
    reconfigure,
    RUNTIME,
    servo_states_msg,
)
from worm_driver.config import DriverConfig, SafeAction
from worm_driver.driver_types import JointStateSample
from worm_driver.errors import DriverConfigError
from worm_driver.health import Health, Level, ServoStatus


def _values() -> dict[str, object]:
    return {p.name: p.default for p in PARAMETERS}


def test_parameter_defaults_build_the_default_config() -> None:
    assert config_from(_values()) == DriverConfig()
    assert RUNTIME <= {p.name for p in PARAMETERS}
    assert not {p.name for p in PARAMETERS if p.runtime} ^ RUNTIME


def test_config_from_names_a_bad_value() -> None:
    with pytest.raises(DriverConfigError, match=r'homes has 4 values for 5 servo ids'):
        config_from(dict(_values(), homes=[498, 415, 548, 476]))
    with pytest.raises(DriverConfigError, match=r'unknown bus parameter\(s\): speed'):
        config_from(dict(_values(), speed=1))


def test_reconfigure_accepts_every_field_but_the_joint_set() -> None:
    config = DriverConfig()
    new = reconfigure(config, {'on_timeout': 'unload', 'watchdog_timeout': 1.0})
    assert (new.on_timeout, new.watchdog_timeout) == (SafeAction.UNLOAD, 1.0)
    moved = reconfigure(config, {'port': '/dev/ttyUSB1', 'retries': 1, 'homes': [500] * 5})
    assert (moved.port, moved.retries, moved.homes) == ('/dev/ttyUSB1', 1, (500,) * 5)
    with pytest.raises(DriverConfigError,
                       match=r'ids, joint_names are read-only at run time'):
        reconfigure(config, {'joint_names': list('abcde'), 'ids': [1, 2, 3, 4, 6]})
    with pytest.raises(DriverConfigError, match=r'read_rate = 0.0 is out of range'):
        reconfigure(config, {'read_rate': 0.0})


def test_joint_state_is_stamped_at_the_read() -> None:
    sample = JointStateSample(1.0, ('joint_1', 'joint_2'), (0.1, -0.2), (0.0, 1.5))
    msg = joint_state_msg(sample, 12_345_678_901)
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (12, 345_678_901)
    assert list(msg.name) == ['joint_1', 'joint_2']
    assert list(msg.position) == [0.1, -0.2] and list(msg.velocity) == [0.0, 1.5]


def test_servo_states_report_unknown_values_and_faults() -> None:
    config = DriverConfig()
    ok = ServoStatus(1, 'joint_1', position=508, temperature=30.0, voltage=7.4, loaded=True,
                     last_reply=9.9)
    gone = ServoStatus(2, 'joint_2', consecutive_failures=3, failures=4, timeouts=7,
                       bad_replies=2, missing=True)
    msg = servo_states_msg([ok, gone], config.mapping(), config.health_limits(), 10.0, 5)
    first, second = msg.servos
    assert (first.id, first.position_units, first.temperature, first.loaded) == (1, 508, 30, True)
    assert first.position == pytest.approx(10 * math.radians(0.24))
    assert (first.responding, first.fault, first.mode) == (True, '', 0)
    assert (second.position_units, second.temperature) == (0, 0)
    assert (first.timeouts, first.bad_replies, second.timeouts, second.bad_replies) == (0, 0, 7, 2)
    assert math.isnan(second.position) and math.isnan(second.voltage)
    assert not second.responding and 'not answering' in second.fault


def test_diagnostics_carry_levels_and_hardware_ids() -> None:
    healths = [Health('bus', Level.WARN, 'watchdog', (('state', 'watchdog'),)),
               Health('bus: servo 1 (joint_1)', Level.ERROR, 'not answering'),
               Health('bus: servo 7 (joint_2)', Level.OK, 'OK')]
    msg = diagnostic_array(healths, '/dev/ttyUSB0', (1, 7), {'refused_commands': '2'}, 0)
    bus, one, seven = msg.status
    assert [int(s.level[0] if isinstance(s.level, bytes) else s.level)
            for s in msg.status] == [1, 2, 0]
    assert (bus.hardware_id, one.hardware_id, seven.hardware_id) == (
        '/dev/ttyUSB0', '/dev/ttyUSB0/1', '/dev/ttyUSB0/7')
    assert {kv.key: kv.value for kv in bus.values} == {'state': 'watchdog',
                                                       'refused_commands': '2'}
    with pytest.raises(ValueError):
        diagnostic_array(healths, '/dev/ttyUSB0', (1,), {}, 0)


class _Recorder:
    def __init__(self) -> None:
        self.lines: list[tuple[str, str]] = []

    def __getattr__(self, level: str):
        return lambda text: self.lines.append((level, text))


def test_core_log_records_reach_the_ros_logger_at_their_level() -> None:
    ros_logger = _Recorder()
    log = logging.getLogger('test_bus_msgs.forward')
    log.propagate = False
    log.setLevel(logging.INFO)
    log.addHandler(ForwardHandler(ros_logger))
    log.info('connected')
    log.warning('watchdog %s', 'hold')
    log.error('port lost')
    assert ros_logger.lines == [('info', 'connected'), ('warning', 'watchdog hold'),
                                ('error', 'port lost')]
