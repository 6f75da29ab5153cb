"""The planner node's message glue: commands in, setpoints and status out, log lines."""

import math

from worm_gait.planner import (
    Action,
    GaitPlanner,
    GaitRequest,
    PlannerState,
    PlannerStatus,
    Setpoint,
)
from worm_gait.planner_messages import command_line, request_of, setpoint_msg, status_msg


S = PlannerState


class Command:
    action, step_length, phase_time, cycles, direction, stop_distance = 1, 0.02, 0.5, 3, -1, 0.1


def test_request_of_a_command_copies_its_fields() -> None:
    assert request_of(Command()) == GaitRequest(1, 0.02, 0.5, 3, -1, 0.1)


def test_command_line_names_the_action_and_the_outcome() -> None:
    planner = GaitPlanner()
    start, odd = GaitRequest(Action.START, 0.02, 0.5), GaitRequest(9)
    assert command_line('gait/command', start, planner.command(start)) == (
        'gait/command: START accepted')
    assert command_line('x', start, planner.command(start)) == (
        'x: START accepted (queued: replaces the running gait at the next home pose)')
    assert command_line('x', odd, planner.command(odd)) == (
        'x: action 9 refused: unknown action 9; expected 1..4 (START, STOP, PAUSE, RESUME)')


def test_setpoint_msg_carries_names_positions_velocities_and_the_stamp() -> None:
    sp = Setpoint(('a', 'b'), (0.5, -0.25), (1.0, 0.0), (0.0, 0.0))
    msg = setpoint_msg(sp, 100_020_000_001)
    assert (list(msg.name), list(msg.position), list(msg.velocity)) == (
        ['a', 'b'], [0.5, -0.25], [1.0, 0.0])
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (100, 20_000_001)


def test_status_msg_carries_every_field_and_the_stamp() -> None:
    status = PlannerStatus(S.HALTED, 2, 3, 'A->B', 1.0, math.radians(30), 0.02, 'obstacle')
    msg = status_msg(status, 5)
    assert (msg.state, msg.cycle, msg.cycles_requested, msg.phase, msg.phase_progress) == (
        4, 2, 3, 'A->B', 1.0)
    assert (msg.hump_angle, msg.step_length, msg.reason) == (math.radians(30), 0.02, 'obstacle')
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (0, 5)
