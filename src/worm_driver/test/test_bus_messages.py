"""The bus node's message glue: core values → messages, the core's log → the ROS logger."""

from __future__ import annotations

import math

import pytest

from worm_driver.bus_messages import (
    bus_diagnostics,
    forwarding_logger,
    joint_state_msg,
    servo_states_msg,
)
from worm_driver.config import BusConfig
from worm_driver.driver import JointStateSample
from worm_driver.health import Health, Level, ServoStatus


def test_joint_state_is_stamped_at_the_read() -> None:
    sample = JointStateSample(1.0, ('joint_1', 'joint_2'), (0.1, -0.2), (0.0, 1.5))
    msg = joint_state_msg(sample, 12_345_678_901)
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (12, 345_678_901)
    assert list(msg.name) == ['joint_1', 'joint_2']
    assert list(msg.position) == [0.1, -0.2] and list(msg.velocity) == [0.0, 1.5]


def test_servo_states_report_unknown_values_and_faults() -> None:
    config = BusConfig()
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
    msg = bus_diagnostics(healths, '/dev/ttyUSB0', (1, 7), {'refused_commands': '2'},
                          3_000_000_007)
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (3, 7)
    assert [s.name for s in msg.status] == [h.name for h in healths]
    assert [s.message for s in msg.status] == ['watchdog', 'not answering', 'OK']
    bus, one, seven = msg.status
    assert [int(s.level[0] if isinstance(s.level, bytes) else s.level)
            for s in msg.status] == [1, 2, 0]
    assert (bus.hardware_id, one.hardware_id, seven.hardware_id) == (
        '/dev/ttyUSB0', '/dev/ttyUSB0/1', '/dev/ttyUSB0/7')
    assert [(kv.key, kv.value) for kv in bus.values] == [('state', 'watchdog'),
                                                         ('refused_commands', '2')]
    assert not one.values and not seven.values
    with pytest.raises(ValueError, match='shorter'):
        bus_diagnostics(healths, '/dev/ttyUSB0', (1,), {}, 0)


class _Recorder:
    def __init__(self) -> None:
        self.lines: list[tuple[str, str]] = []

    def __getattr__(self, level: str):
        return lambda text: self.lines.append((level, text))


def test_core_log_records_reach_the_ros_logger_at_their_level() -> None:
    ros_logger = _Recorder()
    log = forwarding_logger('test_bus_messages.forward', ros_logger)
    log.debug('not forwarded')
    log.info('connected')
    log.warning('watchdog %s', 'hold')
    log.error('port lost')
    log.critical('worker failed')
    assert ros_logger.lines == [('info', 'connected'), ('warning', 'watchdog hold'),
                                ('error', 'port lost'), ('fatal', 'worker failed')]
