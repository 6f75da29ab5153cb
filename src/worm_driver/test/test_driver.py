import math
import time

import pytest

from worm_description.robot import RAD_PER_UNIT
from worm_driver.driver import DriverState
from worm_driver.errors import CommandError, MappingError
from worm_driver.health import Level


NAMES = ('joint_1', 'joint_2', 'joint_3', 'joint_4', 'joint_5')


def test_commands_move_the_virtual_servos_and_joint_states_track_them(rig, spin, complete):
    driver, vbus = rig()
    spin(driver)
    targets = [0.2, -0.1, 0.3, -0.25, 0.15]
    driver.command(NAMES, targets)
    sample = spin(driver, lambda s: complete(s) and all(
        abs(p - t) < RAD_PER_UNIT for p, t in zip(s.positions, targets, strict=True)))
    assert sample is not None and driver.state is DriverState.ACTIVE
    units = [driver.mapping.to_units(n, t) for n, t in zip(NAMES, targets, strict=True)]
    spin(driver, lambda s: [vbus.servo(i).position for i in range(1, 6)] == units)


def test_all_five_servos_start_their_move_at_the_same_instant(rig, spin):
    driver, vbus = rig()
    spin(driver)
    driver.command(NAMES, [0.1] * 5)
    assert len({vbus.servo(i).last_start for i in range(1, 6)}) == 1


def test_joints_left_out_of_a_command_hold_their_position(rig, spin, complete):
    driver, vbus = rig()
    spin(driver)
    driver.command(['joint_3'], [0.2])
    spin(driver, lambda s: complete(s) and abs(s.positions[2] - 0.2) < RAD_PER_UNIT)
    assert [vbus.servo(i).position for i in (1, 2, 4, 5)] == [498, 415, 476, 366]


def test_move_time_is_the_time_since_the_last_command_clamped(rig, wait_for, spin):
    driver, vbus = rig(move_time_min_ms=20, move_time_max_ms=500, move_time_ms=300)
    spin(driver)
    driver.command(NAMES, [0.0] * 5)
    assert wait_for(lambda: vbus.servo(1).preset[1] == 300)  # first command: move_time_ms
    t0 = time.monotonic()
    while time.monotonic() - t0 < 0.1:
        driver.update()
    driver.command(NAMES, [0.01] * 5)
    assert wait_for(lambda: vbus.servo(1).preset[1] != 300)
    assert 100 <= vbus.servo(1).preset[1] <= 150
    driver.command(NAMES, [0.02] * 5)
    assert wait_for(lambda: vbus.servo(1).preset[1] == 20)


def test_fixed_move_time_policy_always_uses_move_time_ms(rig, wait_for, spin):
    driver, vbus = rig(move_time='fixed', move_time_ms=250)
    spin(driver)
    driver.command(NAMES, [0.0] * 5)
    driver.command(NAMES, [0.1] * 5)
    want = (driver.mapping.to_units('joint_5', 0.1), 250)
    assert wait_for(lambda: vbus.servo(5).preset == want)


@pytest.mark.parametrize(('names', 'positions', 'error', 'match'), [
    (NAMES, [0.0] * 4, CommandError, '5 joint names but 4 positions'),
    (['joint_1', 'joint_1'], [0.0, 0.0], CommandError, 'joint names repeat'),
    (['elbow'], [0.0], CommandError, "unknown joint 'elbow'"),
    (['joint_2'], [math.nan], CommandError, 'joint_2: position nan is not a finite number'),
    (['joint_2'], [math.inf], CommandError, 'position inf'),
    (['joint_2'], [3.0], MappingError, r'joint_2: position 3.0000 rad is outside'),
])
def test_invalid_commands_are_refused_naming_the_value(rig, names, positions, error, match):
    driver, vbus = rig()
    with pytest.raises(error, match=match):
        driver.command(names, positions)
    assert vbus.requests == 0


def test_velocity_is_estimated_from_successive_reads(rig, spin, complete):
    driver, vbus = rig()
    spin(driver)
    driver.command(['joint_1'], [0.0])
    driver.command(['joint_1'], [1.0])  # 0.02 s min move time: runs at the rated speed
    sample = spin(driver, lambda s: complete(s) and 0.3 < s.positions[0] < 0.7)
    rated = driver.config.robot().servo.max_speed
    assert sample.velocities[0] == pytest.approx(rated, rel=0.2)


def test_watchdog_holds_the_servos_when_commands_stop(rig, spin):
    driver, vbus = rig(watchdog_timeout=0.1)
    spin(driver)
    driver.command(NAMES, [1.0, 0.0, 0.0, 0.0, 0.0])
    events = []
    deadline = time.monotonic() + 2.0
    while driver.state is not DriverState.WATCHDOG and time.monotonic() < deadline:
        events += driver.update().events
    assert driver.state is DriverState.WATCHDOG
    assert any(level is Level.WARN and 'hold' in msg for level, msg in events)
    assert not vbus.servo(1).moving and vbus.servo(1).loaded
    assert 498 < vbus.servo(1).position < 498 + 1.0 / RAD_PER_UNIT - 1
    bus = driver.diagnostics()[0]
    assert bus.level is Level.WARN
    assert bus.message == 'no joint command within the watchdog timeout: hold applied'
    driver.command(NAMES, [0.0] * 5)
    assert driver.state is DriverState.ACTIVE


def test_watchdog_unloads_the_servos_when_told_to(rig, wait_for, spin):
    driver, vbus = rig(watchdog_timeout=0.05, on_timeout='unload')
    spin(driver)
    driver.command(NAMES, [0.1] * 5)
    spin(driver, lambda s: driver.state is DriverState.WATCHDOG)
    assert wait_for(lambda: not any(s.loaded for s in vbus.servos))
    driver.command(NAMES, [0.0] * 5)  # a new command loads them again
    assert wait_for(lambda: all(s.loaded for s in vbus.servos))


def test_unplug_and_replug_recovers_within_one_second(rig, spin, complete):
    driver, vbus = rig()
    spin(driver)
    vbus.unplug()
    spin(driver, lambda s: driver.state is DriverState.DISCONNECTED)
    assert driver.diagnostics()[0].level is Level.ERROR
    for _ in range(20):  # keeps running while the port is gone
        assert driver.update().joint_state is None
    # The port stays away for a while, as a person replugs it, and the driver keeps retrying
    # (its backoff grows from 0.05 s); no joint state meanwhile.
    away = time.monotonic() + 0.3
    spin(driver, lambda s: s is None and time.monotonic() > away and 'cannot open'
         in driver.last_error)
    vbus.replug()
    t0 = time.monotonic()
    spin(driver, timeout=1.0)
    recovery = time.monotonic() - t0
    assert recovery < 1.0
    assert driver.reconnects == 1 and driver.state is not DriverState.DISCONNECTED
    driver.command(NAMES, [0.05] * 5)
    spin(driver, lambda s: complete(s) and abs(s.positions[0] - 0.05) < RAD_PER_UNIT)


def test_a_servo_that_stops_answering_is_reported_while_the_others_keep_working(rig, spin):
    driver, vbus = rig(missing_after=2, missing_retry=0.05)
    spin(driver)
    vbus.faults.missing.add(3)
    sample = spin(driver, lambda s: s is not None and 'joint_3' not in s.names
                   and driver.statuses()[2].missing)
    assert sample.names == ('joint_1', 'joint_2', 'joint_4', 'joint_5')
    health = driver.diagnostics()[3]
    assert health.level is Level.ERROR and 'not answering' in health.message
    vbus.faults.missing.clear()
    spin(driver)
    assert not driver.statuses()[2].missing


def test_an_overheating_servo_is_unloaded_and_reported_as_error(rig, wait_for, spin):
    driver, vbus = rig(telemetry_rate=50.0)
    spin(driver)
    driver.command(NAMES, [0.0] * 5)
    vbus.servo(2).temperature = 80.0
    spin(driver, lambda s: driver.statuses()[1].safe)
    assert wait_for(lambda: not vbus.servo(2).loaded)
    health = driver.diagnostics()[2]
    assert health.level is Level.ERROR and 'temperature 80' in health.message
    driver.command(NAMES, [0.1] * 5)
    target = driver.mapping.to_units('joint_1', 0.1)
    assert wait_for(lambda: vbus.servo(1).preset[0] == target)
    assert not vbus.servo(2).loaded and vbus.servo(2).preset[0] != driver.mapping.to_units(
        'joint_2', 0.1)


def test_a_servo_outside_the_voltage_range_is_made_safe(rig, spin):
    driver, vbus = rig(telemetry_rate=50.0)
    vbus.servo(4).supply_mv = 5500
    spin(driver, lambda s: driver.statuses()[3].safe)
    assert 'voltage 5.50 V outside' in driver.diagnostics()[4].message


def test_bus_errors_never_escape_update(rig):
    from worm_driver.virtual import Faults
    driver, vbus = rig(vbus_kwargs={'faults': Faults(corrupt=1.0)})
    for _ in range(5):
        result = driver.update()
        assert result.joint_state is None
    assert driver.statuses()[0].failures > 0
    assert driver.diagnostics()[0].level in (Level.OK, Level.WARN)


def test_failed_attempts_are_counted_per_servo_as_timeouts_or_bad_replies(rig):
    from worm_driver.virtual import Faults
    # min_timeout = timeout: a slow host must not turn a corrupt reply into a timeout here
    driver, vbus = rig(vbus_kwargs={'faults': Faults(corrupt=1.0, missing={3})}, min_timeout=0.02)
    driver.update()  # every reply corrupt, servo 3 silent; retries=1: two attempts a read
    for s in driver.statuses():
        assert s.failures > 0 and s.timeouts + s.bad_replies == 2 * s.failures, s
        assert (s.timeouts > 0, s.bad_replies > 0) == ((True, False) if s.servo_id == 3
                                                        else (False, True)), s
    vbus.faults.missing.clear()
    vbus.faults.corrupt = 0.5
    before = driver.statuses()
    for _ in range(10):
        driver.update()
    failures, bad, timeouts = (
        sum(getattr(a, f) - getattr(b, f) for a, b in zip(driver.statuses(), before,
                                                          strict=True))
        for f in ('failures', 'bad_replies', 'timeouts'))
    # A read that a retry saved still counts its bad reply: more than two per failed read.
    assert bad > 2 * failures and timeouts == 0


def test_health_is_ok_for_a_quiet_bus_and_stale_before_any_reply(rig, spin):
    driver, _ = rig()
    assert all(h.level is Level.STALE for h in driver.diagnostics()[1:])
    spin(driver)
    assert [h.level for h in driver.diagnostics()] == [Level.OK] * 6


@pytest.mark.parametrize(('action', 'loaded'), [('hold', True), ('unload', False)])
def test_shutdown_holds_or_unloads_by_parameter(rig, action, loaded, spin, wait_for):
    driver, vbus = rig(on_shutdown=action)
    spin(driver)
    driver.command(NAMES, [0.1] * 5)
    bus = driver.bus
    driver.shutdown()
    assert driver.state is DriverState.SHUTDOWN and driver.bus is None
    sent = bus.counters.requests + bus.counters.writes  # the last one: on_shutdown's broadcast
    assert wait_for(lambda: vbus.requests == sent), (vbus.requests, sent)
    assert all(s.loaded is loaded and not s.moving for s in vbus.servos)
    assert driver.update().joint_state is None
