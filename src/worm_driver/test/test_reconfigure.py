"""BusDriver.reconfigure on the virtual bus: what applies live, reconnects, or is refused."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

import pytest

from worm_description.robot import RAD_PER_UNIT
from worm_driver.errors import DriverConfigError, MappingError, ReconfigureError
from worm_driver.virtual import VirtualBus


NAMES = ('joint_1', 'joint_2', 'joint_3', 'joint_4', 'joint_5')


def test_run_time_fields_apply_at_once_and_the_changed_names_are_returned(rig, wait_for, spin):
    driver, _ = rig(watchdog_timeout=0.5, telemetry_rate=0.1)
    spin(driver)
    # The start-up sweep may still be under way (positions go first on a busy machine).
    def swept() -> bool:
        driver.update()
        return driver.diagnostics()[0].as_dict()['telemetry_age'] != 'unknown'
    assert wait_for(swept, timeout=2.0)
    assert not driver.update().telemetry  # the next telemetry is 10 s away
    changed = driver.reconfigure(replace(driver.config, watchdog_timeout=2.0, telemetry_rate=20.0,
                                         retries=0, timeout=0.01))
    assert changed == ('telemetry_rate', 'watchdog_timeout', 'timeout', 'retries')
    assert driver.config.watchdog_timeout == 2.0
    assert driver.bus is not None and (driver.bus.settings.timeout,
                                       driver.bus.settings.retries) == (0.01, 0)
    assert wait_for(lambda: driver.update().telemetry, timeout=1.0)  # not in 10 s: the new rate
    assert driver.reconfigure(driver.config) == ()


def test_new_limits_and_homes_apply_to_the_next_command_and_read(rig, wait_for, spin):
    driver, vbus = rig()
    before = spin(driver).positions
    with pytest.raises(MappingError, match='outside'):
        driver.command(['joint_1'], [1.7])
    c = driver.config
    driver.reconfigure(replace(c, clamp=True, homes=(c.homes[0] + 10, *c.homes[1:]),
                               upper_limits=(0.5, *c.upper_limits[1:])))
    assert c.directions[0] == 1
    assert spin(driver).positions[0] == pytest.approx(before[0] - 10 * RAD_PER_UNIT)
    driver.command(['joint_1'], [1.7])  # clamped to the new upper limit, from the new home
    target = round(c.homes[0] + 10 + 0.5 / RAD_PER_UNIT)
    assert wait_for(lambda: vbus.servo(1).preset[0] == target)


def test_a_new_echo_mode_applies_to_the_next_transaction(rig, spin):
    driver, _ = rig(vbus_kwargs={'echo': True}, echo='off')
    spin(driver)
    assert driver.bus is not None and driver.bus.counters.echoes == 0
    driver.reconfigure(replace(driver.config, echo='on'))
    spin(driver)
    assert driver.bus.counters.echoes >= 5


def test_the_joint_set_cannot_change_and_nothing_else_is_applied_with_it(rig):
    driver, _ = rig()
    old = driver.config
    with pytest.raises(ReconfigureError, match=r'ids \[1, 2, 3, 4, 5\] -> \[1, 2, 3, 4, 6\].*'
                                               r'joint set cannot change'):
        driver.reconfigure(replace(old, ids=(1, 2, 3, 4, 6), watchdog_timeout=3.0))
    assert driver.config is old
    with pytest.raises(DriverConfigError, match='needs a BusConfig'):
        driver.reconfigure({'watchdog_timeout': 3.0})  # type: ignore[arg-type]


@pytest.mark.parametrize('action', ['hold', 'unload'])
def test_a_port_change_reconnects_and_leaves_the_old_bus_with_on_shutdown(
        rig, make_vbus: Callable[..., VirtualBus], wait_for, action, spin):
    driver, first = rig(on_shutdown=action, move_time='fixed', move_time_ms=3000)
    second = make_vbus()
    second.servo(1).position = 600
    spin(driver)
    driver.command(NAMES, [0.3] * 5)  # a 3 s move
    assert wait_for(lambda: all(s.loaded and s.moving for s in first.servos))
    changed = driver.reconfigure(replace(driver.config, port=str(second.link)))
    assert changed == ('port',) and driver.reconnects == 1
    # hold: MOVE_STOP stops the move and keeps torque; unload: no torque
    assert wait_for(lambda: not any(s.moving for s in first.servos))
    assert all(s.loaded is (action == 'hold') for s in first.servos)
    assert driver.statuses()[0].position != 600
    spin(driver)
    assert driver.statuses()[0].position == 600  # read from the new port
    assert driver.bus is not None and driver.bus.counters.writes == 0
    driver.command(NAMES, [0.1] * 5)
    assert driver.bus.counters.writes == 5 + 5 + 1  # LOAD again, the presets, MOVE_START


def test_a_port_that_cannot_be_opened_is_refused_and_the_old_one_kept(rig, tmp_path, spin):
    driver, _ = rig()
    spin(driver)
    old = driver.config
    absent = tmp_path / 'absent'
    with pytest.raises(ReconfigureError, match=rf"port '{absent}' at 115200 Bd cannot be opened"):
        driver.reconfigure(replace(old, port=str(absent), watchdog_timeout=3.0))
    assert driver.config is old and driver.reconnects == 0
    spin(driver)


def test_a_shut_down_driver_refuses_a_new_config(rig):
    driver, _ = rig()
    driver.shutdown()
    with pytest.raises(ReconfigureError, match='shut down'):
        driver.reconfigure(replace(driver.config, watchdog_timeout=3.0))
