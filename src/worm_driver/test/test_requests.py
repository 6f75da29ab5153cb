"""The bus node's requests in the core: torque on/off, motor mode, re-homing (virtual bus)."""

from __future__ import annotations

import logging
import math
import threading
import time

import pytest

from worm_description.robot import RAD_PER_UNIT, ServoSpec
from worm_driver.driver import DriverState
from worm_driver.errors import CommandError, RequestError
from worm_driver.handover import ConfigHandover
from worm_driver.health import Level
from worm_driver.mapping import JointMapping
from worm_driver.motor import describe_speeds, FULL_SPEED, motor_units
from worm_driver.protocol import ServoMode
from worm_driver.worker import BusWorker


NAMES = ('joint_1', 'joint_2', 'joint_3', 'joint_4', 'joint_5')
MAX = ServoSpec().max_speed


def test_motor_units_follow_the_rated_speed_and_the_joint_direction() -> None:
    mapping = JointMapping.from_robot()
    units = motor_units(mapping, [MAX, -MAX / 2, 0.0, 0.0, 0.0], MAX)
    dirs = [j.direction for j in mapping.joints]
    assert units == {1: dirs[0] * FULL_SPEED, 2: -dirs[1] * FULL_SPEED // 2, 3: 0, 4: 0, 5: 0}
    assert describe_speeds(mapping, units, [MAX, -MAX / 2, 0, 0, 0]).startswith(
        f'motor mode: joint_1 +{MAX:.3f} rad/s (speed {units[1]}), joint_2')
    assert describe_speeds(mapping, dict.fromkeys(units, 0), [0] * 5) == (
        'motor mode off: every joint in position mode')


@pytest.mark.parametrize(('speeds', 'match'), [
    ([1.0, 0.0], r'motor_speeds has 2 values for 5 joints \(joint_1, .*\): \[1.0, 0.0\]'),
    ([0.0, 0.0, 3.0, 0.0, 0.0], r'motor_speeds: joint_3 = 3.0 rad/s is outside ±2 rad/s'),
    ([0.0, math.nan, 0.0, 0.0, 0.0], 'motor_speeds: joint_2 = nan rad/s is outside'),
    ([0.0, -math.inf, 0.0, 0.0, 0.0], 'motor_speeds: joint_2 = -inf rad/s is outside'),
])
def test_motor_speeds_are_refused_naming_the_value(speeds, match) -> None:
    with pytest.raises(RequestError, match=match):
        motor_units(JointMapping.from_robot(), speeds, 2.0)


def loaded(vbus) -> list[bool]:
    with vbus.lock:
        return [vbus.servo(i).loaded for i in range(1, 6)]


def test_torque_off_unloads_every_servo_and_refuses_commands_until_on(rig, spin,
                                                                      wait_for) -> None:
    driver, vbus = rig()
    spin(driver)
    driver.command(NAMES, [0.1] * 5)
    assert wait_for(lambda: all(loaded(vbus)))
    assert driver.set_torque(False).startswith('torque off: every servo unloaded')
    assert wait_for(lambda: not any(loaded(vbus)))
    assert driver.state is DriverState.TORQUE_OFF
    assert driver.diagnostics()[0].message.startswith('torque off (enable_torque false)')
    with pytest.raises(CommandError, match=r'torque is off \(enable_torque false\)'):
        driver.command(NAMES, [0.2] * 5)
    spin(driver)                                        # a read after it: nothing reloaded
    assert not any(loaded(vbus))
    assert driver.set_torque(True) == 'torque on: every servo loaded, holding where it is'
    assert wait_for(lambda: all(loaded(vbus)))
    assert driver.state is DriverState.IDLE
    driver.command(NAMES, [0.2] * 5)          # accepted again, a first move
    assert driver.state is DriverState.ACTIVE


def test_torque_on_is_refused_while_a_servo_is_unloaded_for_safety(rig, spin) -> None:
    driver, vbus = rig(telemetry_rate=50.0)
    spin(driver)
    with vbus.lock:
        vbus.servo(3).supply_mv = 5500
    spin(driver, until=lambda s: driver.statuses()[2].safe, timeout=5.0)
    with pytest.raises(RequestError, match=r'unloaded for safety, torque not enabled: servo 3 '
                                           r'\(joint_3\): temperature \d+ °C, voltage 5.\d\d V'):
        driver.set_torque(True)


def test_requests_without_a_port_are_refused(rig) -> None:
    driver, vbus = rig()
    vbus.unplug()
    driver.update()
    for call, what in ((lambda: driver.set_torque(False), 'torque not changed'),
                       (lambda: driver.set_motor_speeds([0.0] * 5), 'motor speeds not applied'),
                       (lambda: driver.home_here('joint_1'), 'home not changed')):
        with pytest.raises(RequestError, match=rf'(unavailable|port lost).*{what}'):
            call()


def test_motor_mode_turns_a_joint_and_position_commands_leave_it(rig, spin, wait_for) -> None:
    driver, vbus = rig()
    spin(driver)
    line = driver.set_motor_speeds([0.0, 0.0, 1.0, 0.0, 0.0])
    assert line.startswith('motor mode: joint_3 +1.000 rad/s')
    servo = vbus.servo(3)
    assert wait_for(lambda: servo.mode is ServoMode.MOTOR and servo.motor_speed != 0)
    assert [s.motor for s in driver.statuses()] == [False, False, True, False, False]
    start = servo.position
    spin(driver, until=lambda s: abs(vbus.servo(3).position - start) > 20)   # it turns
    driver.command(NAMES, [0.1] * 5)                    # joint_3 is not moved to 0.1
    spin(driver)
    assert vbus.servo(3).mode is ServoMode.MOTOR
    with pytest.raises(RequestError, match='joint_3 is in motor mode'):
        driver.home_here('joint_3')
    assert driver.set_motor_speeds([0.0] * 5) == 'motor mode off: every joint in position mode'
    assert wait_for(lambda: vbus.servo(3).mode is ServoMode.SERVO)
    assert not driver.take_motors_stopped()              # asked for: not stopped by the driver


def test_motor_speeds_stop_after_motor_timeout_unless_set_again(rig, spin, wait_for) -> None:
    driver, vbus = rig(motor_timeout=0.3)
    spin(driver)
    driver.set_motor_speeds([0.5, 0.0, 0.0, 0.0, 0.0])
    assert wait_for(lambda: vbus.servo(1).mode is ServoMode.MOTOR)
    events: list[tuple[Level, str]] = []
    deadline = time.monotonic() + 3.0
    while vbus.servo(1).mode is ServoMode.MOTOR:        # each update reads the bus (~8 ms)
        assert time.monotonic() < deadline, 'the motor was not stopped'
        events += driver.update().events
    assert any(level is Level.WARN and 'motor_speeds not set again within motor_timeout 0.3 s: '
               'stopped joint_1' in text for level, text in events), events
    assert driver.take_motors_stopped() and not driver.take_motors_stopped()
    assert not any(s.motor for s in driver.statuses())


def test_motor_speeds_are_refused_with_torque_off_or_for_a_missing_servo(rig, spin) -> None:
    driver, vbus = rig(vbus_kwargs={'ids': [1, 2, 3, 4]})
    spin(driver, until=lambda s: driver.statuses()[4].missing, timeout=5.0)
    with pytest.raises(RequestError, match=r'servo 5 \(joint_5\) is not answering'):
        driver.set_motor_speeds([0.0, 0.0, 0.0, 0.0, 1.0])
    driver.set_torque(False)
    with pytest.raises(RequestError, match=r'torque is off \(enable_torque false\)'):
        driver.set_motor_speeds([1.0, 0.0, 0.0, 0.0, 0.0])


def test_home_here_reads_where_the_joint_is_and_refuses_while_commands_arrive(rig, spin) -> None:
    driver, vbus = rig()
    spin(driver)
    driver.command(['joint_2'], [0.2])
    spin(driver, until=lambda s: s is not None and abs(s.positions[1] - 0.2) < RAD_PER_UNIT)
    with pytest.raises(RequestError, match=r'joint commands are arriving \(the last \d.\d\d s '
                                           r'ago\): stop them first'):
        driver.home_here('joint_2')
    driver.set_torque(False)                            # or after the watchdog
    assert driver.home_here('joint_2') == round(vbus.servo(2).position)
    with pytest.raises(RequestError, match="unknown joint 'joint_9'"):
        driver.home_here('joint_9')


def test_worker_calls_run_on_its_thread_and_answer_refusals() -> None:
    class Outputs:
        def __getattr__(self, name):
            return lambda *args: True

    class Driver:
        config = type('C', (), {'read_rate': 50.0, 'telemetry_rate': 1.0})()
        stopping = None

        def ask(self, value):
            if value < 0:
                raise RequestError(f'value {value} refused')
            return threading.current_thread().name, value

        def take_motors_stopped(self):
            return False

        def reconfigure(self, config):
            raise AssertionError('no config in this test')

        def update(self):
            return type('U', (), {'joint_state': None, 'events': ()})()

        def shutdown(self):
            return type('R', (), {'line': lambda self: (True, 'done')})()

    worker = BusWorker(Driver(), Outputs(), logging.getLogger('test'))  # type: ignore[arg-type]
    worker._publish = lambda update, now: None  # type: ignore[method-assign]
    worker.start()
    try:
        assert worker.call(Driver.ask, 3) == (True, ('bus-worker', 3))
        assert worker.call(Driver.ask, -1) == (False, 'value -1 refused')
    finally:
        worker.stop()
    assert worker.call(Driver.ask, 3) == (False, 'the bus worker is not running')


def test_a_job_nobody_takes_is_withdrawn() -> None:
    handover = ConfigHandover(threading.Condition(), wait=0.05)
    assert handover.submit_job(lambda: 1, lambda: True) == (
        False, 'the bus worker was busy for 0.05 s; not applied')
    assert not handover.pending
