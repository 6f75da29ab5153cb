"""The controller's outputs as joint_commands and controller/state messages."""

from __future__ import annotations

import numpy as np

from worm_control.config import ControllerConfig
from worm_control.controller import Controller
from worm_control.controller_messages import command_msg, state_msg
from worm_description.robot import default_robot


NAMES = default_robot().joint_names
SETPOINT = [0.1, 0.2, -0.2, -0.2, 0.2]


def step(mode: str) -> Controller:
    ctl = Controller(ControllerConfig.create(mode=mode, kp=0.5, kd=0.0))
    ctl.set_setpoint(NAMES, SETPOINT, stamp=1.0)
    ctl.set_measurement(NAMES, [0.0] * 5, [0.0] * 5, stamp=1.0)
    return ctl


def test_servo_commands_are_positions_stamped_with_the_node_clock() -> None:
    out = step('servo').update(1.01)
    msg = command_msg(out, 12_345_678_901)
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (12, 345_678_901)
    assert list(msg.name) == list(NAMES) and list(msg.effort) == []
    np.testing.assert_allclose(msg.position, 1.5 * np.array(SETPOINT))


def test_torque_commands_are_efforts() -> None:
    msg = command_msg(step('torque').update(1.01), 1)
    assert list(msg.position) == []
    np.testing.assert_allclose(msg.effort, 0.5 * np.array(SETPOINT))


def test_state_carries_the_law_error_and_components() -> None:
    out = step('servo').update(1.01)
    msg = state_msg(out, 2_000_000_000)
    assert (msg.law, msg.mode, msg.stale, msg.header.stamp.sec) == ('pd', 'servo', False, 2)
    np.testing.assert_allclose(msg.error, SETPOINT)
    np.testing.assert_allclose(np.subtract(msg.desired, msg.measured), msg.error)
    np.testing.assert_allclose(msg.output, out.command)
    parts = {c.name: list(c.values) for c in msg.components}
    assert sorted(parts) == ['d', 'p']
    np.testing.assert_allclose(parts['p'], 0.5 * np.array(SETPOINT))


def test_state_before_every_input_has_empty_arrays() -> None:
    ctl = Controller(ControllerConfig.create())
    msg = state_msg(ctl.update(1.0), 1)
    assert (list(msg.output), list(msg.error), list(msg.components)) == ([], [], [])
