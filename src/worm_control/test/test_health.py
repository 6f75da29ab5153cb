"""The controller's health rules: the control loop's status and its diagnostic."""

from __future__ import annotations

import numpy as np

from worm_control.config import ControllerConfig
from worm_control.controller import ControlOutput
from worm_control.errors import InputError
from worm_control.health import control_health, failed_status, STARTING, Status, status_after
from worm_description.health import Level
from worm_description.robot import default_robot


NAMES = default_robot().joint_names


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
                             ('refused setpoints', '3'), ('refused states', '0'),
                             ('refused trajectories', '0'), ('trajectory', 'none'))
