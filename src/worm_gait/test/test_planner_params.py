"""The planner node's parameter table, its config builder and its run-time update rules."""

from dataclasses import fields

import pytest

from worm_description.errors import ParameterError
from worm_gait.config import PlannerConfig
from worm_gait.errors import GaitParameterError
from worm_gait.planner import Action, GaitRequest, PlannerState
from worm_gait.planner_params import (
    config_from,
    DESCRIPTIONS,
    make_planner,
    PARAMETERS,
    READ_ONLY,
    rebuilds,
    reconfigure,
)


S = PlannerState
CONFIG = PlannerConfig()


def test_table_has_one_row_per_config_field_with_its_default() -> None:
    assert [s.name for s in PARAMETERS] == [f.name for f in fields(PlannerConfig)]
    by_name = {s.name: s for s in PARAMETERS}
    assert by_name['rate'].default == 50.0
    assert by_name['joint_names'].default == list(CONFIG.joint_names)
    assert {s.name for s in PARAMETERS if s.read_only} == set(READ_ONLY)
    assert all(s.description == DESCRIPTIONS[s.name] for s in PARAMETERS)
    assert all(s.range is None for s in PARAMETERS)  # the config's checks give the reasons


def test_config_from_the_declared_defaults_is_the_default_config() -> None:
    assert config_from({s.name: s.default for s in PARAMETERS}) == CONFIG


def test_config_from_refuses_a_bad_value_with_the_reason() -> None:
    with pytest.raises(GaitParameterError, match=r'rate -5.0 Hz must be in \(0, 1000\]'):
        config_from({'rate': -5.0})


def test_rates_change_while_running_without_a_rebuild() -> None:
    config = reconfigure(CONFIG, {'rate': 100.0, 'status_rate': 2.0})
    assert (config.rate, config.status_rate) == (100.0, 2.0)
    assert not rebuilds(CONFIG, config, S.RUNNING)


def test_a_bad_run_time_value_is_refused_with_the_reason() -> None:
    with pytest.raises(GaitParameterError, match=r'^stop_time 0.0 s must be finite and > 0$'):
        reconfigure(CONFIG, {'stop_time': 0.0})


def test_the_start_up_gait_is_read_only_at_run_time() -> None:
    with pytest.raises(GaitParameterError, match=(
            r'^parameter\(s\) step_length, cycles are read-only at run time')):
        reconfigure(CONFIG, {'cycles': 3, 'step_length': 0.05, 'rate': 10.0})


def test_an_unknown_parameter_is_refused_naming_it() -> None:
    with pytest.raises(GaitParameterError, match=r'bad planner parameter: .*speed'):
        reconfigure(CONFIG, {'speed': 1.0})


@pytest.mark.parametrize('state', [S.RUNNING, S.PAUSED, S.STOPPING, S.HALTED])
def test_rebuilding_parameters_are_refused_unless_idle(state: PlannerState) -> None:
    config = reconfigure(CONFIG, {'trajectory': 'quintic', 'stop_time': 2.0})
    with pytest.raises(GaitParameterError, match=(
            rf'^trajectory, stop_time can change only while the planner is IDLE; '
            rf'it is {state.name}$')):
        rebuilds(CONFIG, config, state)


def test_an_unchanged_rebuilding_parameter_is_accepted_while_running() -> None:
    config = reconfigure(CONFIG, {'trajectory': 'cubic'})
    assert config == CONFIG and not rebuilds(CONFIG, config, S.RUNNING)


def test_idle_rebuild_gives_a_core_for_the_new_joint_names() -> None:
    names = tuple(f'j{i}' for i in range(5))
    config = reconfigure(CONFIG, {'joint_names': names})
    assert rebuilds(CONFIG, config, S.IDLE)
    assert make_planner(config).robot.joint_names == names == config.joint_names


def test_joint_names_that_do_not_fit_the_robot_are_refused() -> None:
    with pytest.raises(ParameterError, match=r'joint_names has 2 values for 5 joints'):
        make_planner(reconfigure(CONFIG, {'joint_names': ('a', 'b')}))


def test_startup_request_is_a_start_of_the_startup_gait() -> None:
    config = PlannerConfig(start=True, step_length=0.03, cycles=2, stop_distance=0.1)
    assert config.startup_request() == GaitRequest(Action.START, 0.03, 1.0, 2, 1, 0.1)
