"""The bus-node core under faults: safe targets, speed-limited first moves, positions first."""

from __future__ import annotations

import math
import time

import pytest

from worm_description.robot import RAD_PER_UNIT
from worm_driver.driver import BusDriver, DriverState
from worm_driver.health import Level


NAMES = ('joint_1', 'joint_2', 'joint_3', 'joint_4', 'joint_5')


def _settled(spin, driver: BusDriver, vbus, target_units: dict[int, int]) -> None:
    spin(driver, lambda s: all(abs(vbus.servo(i).position - u) < 1
                               for i, u in target_units.items()) and s is not None
         and s.names == NAMES)


def _units(driver: BusDriver, angle: float) -> dict[int, int]:
    return {j.servo_id: j.to_units(angle) for j in driver.mapping.joints}


def _measured(driver: BusDriver) -> dict[int, int]:
    return {s.servo_id: s.position for s in driver.statuses()}


def _command(wait_for, driver: BusDriver, vbus, names: list[str],
             positions: list[float]) -> None:
    """Send a command and wait until the virtual servos have started it (writes are async)."""
    starts = [s.last_start for s in vbus.servos]
    driver.command(names, positions)
    assert wait_for(lambda: all(s.last_start != t for s, t in zip(vbus.servos, starts,
                                                                   strict=True))), \
        'the move did not start'


def _no_snap(spin, driver: BusDriver, vbus, before: dict[int, int],
             ids: tuple[int, ...]) -> None:
    """Once the command's moves are over, the servos ``ids`` are where they measured before it."""
    spin(driver, lambda s: s is not None and s.names == NAMES
         and not any(v.moving for v in vbus.servos))
    for i in ids:
        assert abs(vbus.servo(i).position - before[i]) <= 8, (i, vbus.servo(i).position)


def test_after_a_watchdog_unload_unnamed_joints_hold_where_they_fell_or_were_pushed(
        rig, spin, complete, wait_for):
    driver, vbus = rig({'faults': _faults(limp=300.0)}, on_timeout='unload',
                       watchdog_timeout=0.5)
    spin(driver)
    driver.command(NAMES, [0.1] * 5)
    _settled(spin, driver, vbus, _units(driver, 0.1))
    spin(driver, lambda s: driver.state is DriverState.WATCHDOG)
    spin(driver, lambda s: complete(s) and abs(vbus.servo(5).position - 500) < 1)  # fell
    vbus.servo(4).push(-150)  # and a hand moves the limp joint 4 by 36 degrees
    driver.update()
    before = _measured(driver)
    old = _units(driver, 0.1)
    assert all(abs(before[i] - old[i]) > 40 for i in (2, 3, 4, 5))  # they moved away
    _command(wait_for, driver, vbus, ['joint_1'], [0.0])
    presets = {i: vbus.servo(i).preset[0] for i in (2, 3, 4, 5)}
    assert all(abs(presets[i] - before[i]) <= 8 for i in presets), (presets, before)
    assert all(vbus.servo(i).loaded for i in (2, 3, 4, 5))  # held there, with torque
    _no_snap(spin, driver, vbus, before, (2, 3, 4, 5))


def test_after_a_watchdog_hold_unnamed_joints_hold_where_they_stopped(
        rig, spin, complete, wait_for):
    driver, vbus = rig(move_time='fixed', move_time_ms=2000, watchdog_timeout=0.4)
    spin(driver)
    driver.command(NAMES, [0.5] * 5)  # 2 s moves, stopped by the hold after 0.4 s
    spin(driver, lambda s: driver.state is DriverState.WATCHDOG)
    spin(driver, lambda s: complete(s) and not any(v.moving for v in vbus.servos))
    driver.update()
    before = _measured(driver)
    old = _units(driver, 0.5)
    assert all(abs(before[i] - old[i]) > 50 for i in (2, 3, 4, 5))
    _command(wait_for, driver, vbus, ['joint_1'], [0.0])
    assert all(abs(vbus.servo(i).preset[0] - before[i]) <= 1 for i in (2, 3, 4, 5))
    _no_snap(spin, driver, vbus, before, (2, 3, 4, 5))


def test_after_a_replug_unnamed_joints_hold_their_measured_position(rig, spin, complete, wait_for):
    driver, vbus = rig({'faults': _faults(limp=300.0)})
    spin(driver)
    driver.command(NAMES, [0.1] * 5)
    _settled(spin, driver, vbus, _units(driver, 0.1))
    vbus.unplug()
    spin(driver, lambda s: driver.state is DriverState.DISCONNECTED)
    for servo in vbus.servos:
        servo.power_cycle()  # the adapter and the servos lost power: limp
    vbus.servo(2).push(80)
    vbus.replug()
    spin(driver, lambda s: complete(s) and abs(vbus.servo(5).position - 500) < 1)
    driver.update()
    before = _measured(driver)
    _command(wait_for, driver, vbus, ['joint_1'], [0.1])
    assert all(abs(vbus.servo(i).preset[0] - before[i]) <= 8 for i in (2, 3, 4, 5))
    assert all(s.loaded for s in vbus.servos)  # LOAD was sent again
    _no_snap(spin, driver, vbus, before, (2, 3, 4, 5))


@pytest.mark.parametrize('speed', [1.0, 2.0])
def test_a_first_move_after_idle_or_watchdog_runs_no_faster_than_first_move_speed(
        rig, speed, spin, wait_for):
    driver, vbus = rig(first_move_speed=speed, watchdog_timeout=1.0)
    spin(driver)
    distance = driver.mapping.to_units('joint_1', 0.6) - _measured(driver)[1]
    _command(wait_for, driver, vbus, ['joint_1'], [0.6])
    expected = math.ceil(distance * RAD_PER_UNIT / speed * 1000)
    assert vbus.servo(1).preset == (driver.mapping.to_units('joint_1', 0.6), expected)
    spin(driver, lambda s: driver.state is DriverState.WATCHDOG, timeout=5.0)
    _command(wait_for, driver, vbus, ['joint_1'], [0.0])  # after the watchdog: a first move again
    assert vbus.servo(1).preset[1] >= 0.59 / speed * 1000
    # streaming: the elapsed time, not the limit
    _command(wait_for, driver, vbus, ['joint_1'], [0.01])
    assert vbus.servo(1).preset[1] <= 100


def test_diagnostics_can_be_asked_twice_and_give_the_same_failure_ratio(rig):
    driver, vbus = rig({'faults': _faults(drop=0.5, seed=2)})
    for _ in range(20):
        driver.update()
    first = driver.diagnostics()[0].as_dict()
    second = driver.diagnostics()[0].as_dict()
    assert float(first['failure_ratio']) > 0.2
    assert second['failure_ratio'] == first['failure_ratio']


def _cycles(driver: BusDriver, seconds: float) -> tuple[float, int]:
    """Read cycles on absolute deadlines, as the node's worker runs them: messages/s, sweeps."""
    period = 1.0 / driver.config.read_rate
    messages = sweeps = 0
    start = next_tick = time.monotonic()
    while (now := time.monotonic()) < start + seconds:
        if now < next_tick:
            time.sleep(next_tick - now)
            continue
        next_tick = max(next_tick + period, time.monotonic() + 0.2 * period)
        update = driver.update()
        messages += update.joint_state is not None
        sweeps += update.telemetry
    return messages / (time.monotonic() - start), sweeps


@pytest.mark.parametrize('fault', ['drop=0.33', 'corrupt=0.25'])
def test_joint_states_keep_60_percent_of_their_rate_under_lost_or_corrupt_replies(
        rig, fault, spin):
    driver, vbus = rig(timeout=0.05, retries=2)  # the node's defaults
    spin(driver)
    clean, _ = _cycles(driver, 1.5)
    name, value = fault.split('=')
    setattr(vbus.faults, name, float(value))
    faulty, sweeps = _cycles(driver, 2.0)
    print(f'\n{fault}: joint_states {faulty:.1f}/s, fault-free {clean:.1f}/s, '
          f'{sweeps} telemetry sweeps in 2 s')
    assert faulty >= 0.6 * clean
    assert sweeps >= 1  # telemetry degrades, it does not stop


def test_skipped_telemetry_is_reported_on_the_bus_diagnostic(rig, spin):
    driver, vbus = rig(timeout=0.05, retries=2)
    spin(driver)
    vbus.faults.drop = 0.33
    _cycles(driver, 1.5)
    bus = driver.diagnostics()[0]
    skipped, cycles = int(bus.as_dict()['telemetry_skipped']), int(bus.as_dict()['read_cycles'])
    assert skipped > 0 and cycles > 0
    assert f'telemetry skipped in {skipped} of {cycles} read cycles, positions first' in \
        bus.message and bus.level is Level.WARN, bus.message


def _faults(**kwargs: object):
    from worm_driver.virtual import Faults
    return Faults(**kwargs)  # type: ignore[arg-type]
