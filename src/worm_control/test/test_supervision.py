"""The rules around the controller core: stamp trust, clock jumps, status and health."""

from __future__ import annotations

import numpy as np
import pytest

from worm_control.config import ControllerConfig
from worm_control.controller import Controller, ControlOutput
from worm_control.errors import InputError
from worm_control.supervision import (
    control_health,
    failed_status,
    STAMP_TRUST,
    STARTING,
    Status,
    status_after,
    trusted_stamp,
)
from worm_description.health import Level
from worm_description.robot import default_robot


NAMES = default_robot().joint_names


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
    assert ctl.reconfigure({'kp': 1.0}) == (True, '')
    assert ctl.observe_clock(9.0) is not None


def _output(waiting: bool = False, stale: bool = False, ready: bool = False,
            reason: str = '') -> ControlOutput:
    command = None if waiting else np.zeros(5)
    return ControlOutput(NAMES, command, stale=stale, ready=ready, reason=reason)


def test_status_follows_the_updates() -> None:
    waiting = status_after(_output(waiting=True, reason='no setpoint yet for joint_1'), STARTING)
    assert waiting == Status(Level.WARN, 'waiting: no setpoint yet for joint_1')
    stale = status_after(_output(stale=True, reason='measurement is 0.6 s old'), waiting)
    assert stale == Status(Level.WARN, 'measurement is 0.6 s old')
    assert status_after(_output(ready=True), stale) == Status(Level.OK, 'running')


def test_a_held_command_that_is_not_stale_keeps_the_status() -> None:
    running = Status(Level.OK, 'running')
    assert status_after(_output(reason='time did not advance (dt = 0.0)'), running) is running


def test_a_failed_step_is_an_error_naming_it() -> None:
    status = failed_status(InputError('update: now nan is not a finite time'))
    assert status == Status(Level.ERROR,
                            'control step failed: update: now nan is not a finite time')


def test_health_reports_law_mode_rate_and_refusals() -> None:
    config = ControllerConfig.create(law='pid', mode='torque', period=0.01)
    health = control_health(Status(Level.WARN, 'waiting: x'), config, 3, 0, '/worm/controller')
    assert (health.name, health.level, health.message, health.hardware_id) == (
        'joint control', Level.WARN, 'waiting: x', '/worm/controller')
    assert health.values == (('law', 'pid'), ('mode', 'torque'), ('rate [Hz]', '100'),
                             ('refused setpoints', '3'), ('refused states', '0'))
