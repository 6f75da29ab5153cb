"""The planner node's glue: its parameter table, reconfiguration rule and message builders."""

from dataclasses import fields
import math

import pytest

from worm_description.errors import ParameterError
from worm_gait.errors import GaitParameterError
from worm_gait.planner import GaitPlanner
from worm_gait.planner_msgs import command_line, request_of, setpoint_msg, status_msg
from worm_gait.planner_params import (
    build,
    DESCRIPTIONS,
    PlannerNodeConfig,
    READ_ONLY,
    reconfigure,
    SPECS,
)
from worm_gait.planner_types import Action, GaitRequest, PlannerState, PlannerStatus, Setpoint


S = PlannerState
CONFIG = PlannerNodeConfig()


def test_table_has_one_row_per_config_field_with_its_default() -> None:
    assert [s.name for s in SPECS] == [f.name for f in fields(PlannerNodeConfig)]
    by_name = {s.name: s for s in SPECS}
    assert by_name['rate'].default == 50.0
    assert by_name['joint_names'].default == list(CONFIG.joint_names)
    assert {s.name for s in SPECS if s.read_only} == set(READ_ONLY)
    assert all(s.description == DESCRIPTIONS[s.name] for s in SPECS)
    assert all(s.range is None for s in SPECS)       # the config's checks give the reasons


def test_build_of_the_declared_defaults_is_the_default_config() -> None:
    assert build({s.name: s.default for s in SPECS}) == CONFIG


def test_build_refuses_a_bad_value_with_the_reason() -> None:
    with pytest.raises(GaitParameterError, match=r'rate -5.0 Hz must be in \(0, 1000\]'):
        build({'rate': -5.0})


def test_rate_changes_while_running_and_keeps_the_core() -> None:
    config, planner = reconfigure(CONFIG, {'rate': 100.0, 'status_rate': 2.0}, S.RUNNING)
    assert (config.rate, config.status_rate, planner) == (100.0, 2.0, None)


@pytest.mark.parametrize('state', [S.RUNNING, S.PAUSED, S.STOPPING, S.HALTED])
def test_rebuilding_parameters_are_refused_unless_idle(state: PlannerState) -> None:
    with pytest.raises(GaitParameterError, match=(
            rf'^trajectory, stop_time can change only while the planner is IDLE; '
            rf'it is {state.name}$')):
        reconfigure(CONFIG, {'trajectory': 'quintic', 'stop_time': 2.0}, state)


def test_an_unchanged_rebuilding_parameter_is_accepted_while_running() -> None:
    config, planner = reconfigure(CONFIG, {'trajectory': 'cubic'}, S.RUNNING)
    assert config == CONFIG and planner is None


def test_idle_rebuild_gives_a_core_for_the_new_joint_names() -> None:
    names = tuple(f'j{i}' for i in range(5))
    config, planner = reconfigure(CONFIG, {'joint_names': names}, S.IDLE)
    assert planner is not None and planner.robot.joint_names == names == config.joint_names


def test_joint_names_that_do_not_fit_the_robot_are_refused() -> None:
    with pytest.raises(ParameterError, match=r'joint_names has 2 values for 5 joints'):
        reconfigure(CONFIG, {'joint_names': ('a', 'b')}, S.IDLE)


def test_startup_request_is_a_start_of_the_startup_gait() -> None:
    config = PlannerNodeConfig(start=True, step_length=0.03, cycles=2, stop_distance=0.1)
    assert config.startup_request() == GaitRequest(Action.START, 0.03, 1.0, 2, 1, 0.1)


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
