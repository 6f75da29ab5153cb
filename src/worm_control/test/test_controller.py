import math

import numpy as np
import pytest

from worm_control.config import ControllerConfig
from worm_control.controller import Controller, STAMP_TRUST, trusted_stamp
from worm_control.errors import ConfigError, InputError
from worm_description.robot import default_robot


NAMES = default_robot().joint_names


def ready(law='pd', mode='servo', **values):
    ctl = Controller(ControllerConfig.create(law=law, mode=mode, **values))
    ctl.set_setpoint(NAMES, [0.1, 0.2, -0.2, -0.2, 0.2], stamp=0.0)
    ctl.set_measurement(NAMES, [0.0] * 5, [0.0] * 5, stamp=0.0)
    return ctl


def test_servo_mode_commands_setpoint_plus_correction():
    out = ready(kp=0.5, kd=0.0).update(0.01)
    assert out.ready and not out.stale
    np.testing.assert_allclose(out.command, 1.5 * np.array([0.1, 0.2, -0.2, -0.2, 0.2]))
    np.testing.assert_allclose(out.components['p'], 0.5 * np.array([0.1, 0.2, -0.2, -0.2, 0.2]))
    np.testing.assert_allclose(out.error, [0.1, 0.2, -0.2, -0.2, 0.2])


def test_servo_command_is_clamped_to_the_joint_limits():
    ctl = ready(kp=100.0, kd=0.0)
    out = ctl.update(0.01)
    limits = np.array(default_robot().limits())
    assert np.all(out.command <= limits[:, 1]) and np.all(out.command >= limits[:, 0])
    assert out.command[1] == pytest.approx(limits[1, 1])


def test_torque_mode_outputs_the_law_with_its_output_limit():
    out = ready(mode='torque', kp=10.0, kd=0.0, output_limit=1.0).update(0.01)
    np.testing.assert_allclose(out.command, [1.0, 1.0, -1.0, -1.0, 1.0])


def test_setpoints_are_matched_by_name_not_order():
    ctl = ready(kp=1.0, kd=0.0)
    ctl.set_setpoint(['joint_5', 'joint_1'], [0.5, -0.5], stamp=0.0)
    out = ctl.update(0.01)
    assert out.command[0] == pytest.approx(-1.0) and out.command[4] == pytest.approx(1.0)


def test_stale_measurement_holds_the_last_command():
    ctl = ready(kp=1.0, kd=0.0, stale_timeout=0.1)
    first = ctl.update(0.05)
    ctl.set_setpoint(NAMES, [0.0] * 5, stamp=0.2)
    held = ctl.update(0.3)
    assert held.stale and not held.ready and 'old' in held.reason
    np.testing.assert_array_equal(held.command, first.command)


def test_no_command_before_every_joint_is_measured():
    ctl = Controller(ControllerConfig.create())
    ctl.set_setpoint(NAMES, [0.0] * 5, stamp=0.0)
    ctl.set_measurement(NAMES[:3], [0.0] * 3, stamp=0.0)
    out = ctl.update(0.01)
    assert out.command is None and 'joint_4, joint_5' in out.reason


@pytest.mark.parametrize(('names', 'positions', 'velocities', 'match'), [
    (NAMES, [0.0, math.nan, 0.0, 0.0, 0.0], (), 'position of joint_2 is nan'),
    (NAMES, [0.0] * 5, [0.0, 0.0, math.inf, 0.0, 0.0], 'velocity of joint_3 is inf'),
    (('joint_1', 'joint_9'), [0.0, 0.0], (), "unknown joint 'joint_9'"),
    (NAMES, [0.0] * 4, (), '4 positions for 5 names'),
    (NAMES, [0.0] * 5, [0.0] * 2, '2 velocities for 5 names'),
    (('joint_1', 'joint_1'), [0.0, 0.0], (), 'repeated joint names'),
])
def test_bad_measurements_are_refused_and_never_reach_the_output(names, positions, velocities,
                                                                 match):
    ctl = ready(kp=1.0, kd=0.0)
    before = ctl.update(0.01)
    with pytest.raises(InputError, match=match):
        ctl.set_measurement(names, positions, velocities, stamp=0.02)
    after = ctl.update(0.02)
    np.testing.assert_allclose(after.command, before.command)
    assert np.all(np.isfinite(after.command))


def test_bad_setpoint_stamp_is_refused():
    with pytest.raises(InputError, match='stamp nan'):
        ready().set_setpoint(NAMES, [0.0] * 5, stamp=math.nan)


def test_missing_velocities_are_estimated_from_stamps():
    ctl = ready(kp=0.0, kd=1.0)
    ctl.set_measurement(NAMES, [0.0] * 5, stamp=1.0)
    ctl.set_measurement(NAMES, [0.1] * 5, stamp=1.1)
    out = ctl.update(1.1)
    np.testing.assert_allclose(out.components['d'], [-1.0] * 5)


def test_update_with_time_not_advancing_holds():
    ctl = ready()
    ctl.update(0.01)
    out = ctl.update(0.01)
    assert not out.ready and 'did not advance' in out.reason


@pytest.mark.parametrize(('changes', 'match'), [
    ({'kp': -1.0}, r'kp\[0\] = -1.0'),
    ({'kd': [0.1, 0.2]}, 'kd has 2 values for 5 joints'),
    ({'law': 'lqr'}, "law 'lqr' is not one of"),
    ({'mode': 'velocity'}, "mode 'velocity'"),
    ({'stale_timeout': 0.0}, 'stale_timeout 0.0'),
    ({'memory': 1}, 'memory 1'),
    ({'gain': 1.0}, 'unknown controller parameter'),
    ({'ki': math.nan}, r'ki\[0\] = nan'),
])
def test_invalid_updates_are_rejected_with_the_reason(changes, match):
    with pytest.raises(ConfigError, match=match):
        ControllerConfig.create().with_update(changes)


def test_valid_update_applies_and_keeps_the_inputs():
    ctl = ready(kp=1.0, kd=0.0)
    ctl.reconfigure(ctl.config.with_update({'kp': 2.0}))
    assert ctl.config.kp == (2.0,) * 5
    assert ctl.update(0.01).ready


def test_a_config_whose_law_cannot_be_built_is_refused_and_the_old_one_kept():
    config = ControllerConfig.create(joint_names=('a', 'b', 'c'), joint_limits=[(-1.0, 1.0)] * 3)
    ctl = Controller(config)
    with pytest.raises(ConfigError, match='smc model needs 5 joints, config has 3'):
        ctl.reconfigure(config.with_update({'law': 'smc', 'mode': 'torque'}))
    assert ctl.config == config


def test_every_law_runs_in_both_modes():
    for law in ('pd', 'pid', 'fpid', 'smc'):
        for mode in ('servo', 'torque'):
            out = ready(law=law, mode=mode).update(0.01)
            assert out.ready and np.all(np.isfinite(out.command)), (law, mode)
            assert set(out.components) >= ({'s', 'equivalent', 'switching'} if law == 'smc'
                                            else {'p', 'd'})


def test_config_refuses_bad_limits():
    with pytest.raises(ConfigError, match='joint_limits'):
        ControllerConfig.create(joint_limits=[(0.0, -1.0)] * 5)


def test_output_carries_the_inputs_the_law_used_setpoint_at_the_measurement_stamp():
    ctl = Controller(ControllerConfig.create(law='pd', kp=0.5, kd=0.0))
    setpoint, velocity = np.array([0.1, 0.2, -0.2, -0.2, 0.2]), np.full(5, 0.4)
    ctl.set_setpoint(NAMES, setpoint, velocity, stamp=1.00)
    ctl.set_measurement(NAMES, [0.05] * 5, [0.0] * 5, stamp=1.03)
    out = ctl.update(1.04)
    np.testing.assert_allclose(out.desired, setpoint + 0.4 * 0.03)
    np.testing.assert_allclose(out.measured, 0.05)
    np.testing.assert_allclose(out.error, out.desired - out.measured)
    np.testing.assert_allclose(out.components['p'], 0.5 * out.error)
    held = ctl.update(1.04)  # time did not advance: held, with the same inputs shown
    assert not held.ready
    np.testing.assert_allclose(held.error, out.error)


# --- input time: stamp trust and clock jumps --------------------------------------------------

@pytest.mark.parametrize('stamped', [99.5, 100.0, 100.0005, 100.0 - STAMP_TRUST + 1e-6])
def test_a_recent_stamp_of_the_node_clock_is_trusted(stamped: float) -> None:
    assert trusted_stamp(stamped, 100.0) == stamped


@pytest.mark.parametrize('stamped', [0.0, 100.0 - STAMP_TRUST, 5.0, 100.01, 1e9])
def test_a_zero_old_or_future_stamp_gives_the_receive_time(stamped: float) -> None:
    assert trusted_stamp(stamped, 100.0) == 100.0


def test_a_zero_stamp_is_not_trusted_right_after_the_clock_starts() -> None:
    # Sim time 0.5 s: a zero stamp is within a second of it, yet it means "not stamped".
    assert trusted_stamp(0.0, 0.5) == 0.5
    assert trusted_stamp(0.2, 0.5) == 0.2


def ready_controller() -> Controller:
    ctl = Controller(ControllerConfig.create(kp=0.5, kd=0.0))
    ctl.set_setpoint(NAMES, [0.1] * 5, stamp=10.0)
    ctl.set_measurement(NAMES, [0.0] * 5, [0.0] * 5, stamp=10.0)
    return ctl


def test_a_clock_going_forward_is_not_a_jump() -> None:
    ctl = ready_controller()
    assert ctl.observe_clock(10.0) is None
    assert ctl.observe_clock(10.0) is None
    assert ctl.observe_clock(10.02) is None
    assert ctl.update(10.02).ready


def test_a_clock_jumping_back_resets_the_controller_and_says_by_how_much() -> None:
    ctl = ready_controller()
    ctl.observe_clock(10.02)
    assert ctl.update(10.02).ready
    reason = ctl.observe_clock(9.5)
    assert reason == 'clock jumped back by 0.520 s; controller reset, waiting for new inputs'
    out = ctl.update(9.5)
    assert out.command is None and out.reason.startswith('no setpoint yet')
    assert ctl.observe_clock(9.52) is None


def test_a_reconfigure_keeps_the_clock_it_observed() -> None:
    ctl = ready_controller()
    ctl.observe_clock(10.0)
    ctl.reconfigure(ctl.config.with_update({'kp': 1.0}))
    assert ctl.observe_clock(9.0) is not None
