"""The planner's rules outside the motion: REP 117 range readings, health, clock steps."""

import math

import pytest

from worm_description.health import Level
from worm_gait.clock import clock_step, ClockStep
from worm_gait.health import planner_health
from worm_gait.planner import Action, GaitPlanner, GaitRequest, PlannerState, PlannerStatus


S = PlannerState
GUARDED = GaitRequest(Action.START, 0.02, 0.5, cycles=0, stop_distance=0.10)


def status(state: PlannerState = S.IDLE, reason: str = '', cycle: int = 0,
           phase: str = '', progress: float = 0.0) -> PlannerStatus:
    return PlannerStatus(state, cycle, 0, phase, progress, 0.0, 0.0, reason)


# --- range readings (REP 117) -----------------------------------------------------------------

def test_minus_infinity_counts_as_an_obstacle_at_zero_metres() -> None:
    planner = GaitPlanner()
    assert planner.update_range(-math.inf) == ''
    refused = planner.command(GUARDED)
    assert not refused.accepted
    assert refused.reason == 'obstacle at 0 m < stop distance 0.1 m'


def test_plus_infinity_clears_an_earlier_obstacle() -> None:
    planner = GaitPlanner()
    planner.update_range(0.05)
    assert not planner.command(GUARDED).accepted
    assert planner.update_range(math.inf) == ''
    assert planner.command(GUARDED).accepted


@pytest.mark.parametrize(('reading', 'text'), [(math.nan, 'nan'), (-0.5, '-0.5')])
def test_nan_and_negative_readings_are_refused_with_the_reason_and_change_nothing(
        reading: float, text: str) -> None:
    planner = GaitPlanner()
    planner.update_range(0.05)
    assert planner.update_range(reading) == f'range reading {text} m ignored (NaN or negative)'
    assert planner.command(GUARDED).reason == 'obstacle at 0.05 m < stop distance 0.1 m'


def test_minus_infinity_halts_a_running_guarded_gait() -> None:
    planner = GaitPlanner()
    assert planner.command(GUARDED).accepted
    planner.step(0.1)
    planner.update_range(-math.inf)
    for _ in range(200):
        planner.step(0.01)
    assert planner.status().state is S.HALTED
    assert planner.status().reason == 'obstacle at 0 m < stop distance 0.1 m'


# --- health -----------------------------------------------------------------------------------

def test_health_is_ok_and_names_the_state_with_its_key_values() -> None:
    health = planner_health(status(S.RUNNING, cycle=2, phase='A->B'))
    assert (health.name, health.level, health.message, health.hardware_id) == (
        'gait planner', Level.OK, 'running', 'worm_gait')
    assert health.values == (('state', 'RUNNING'), ('cycle', '2'), ('phase', 'A->B'),
                             ('reason', ''))


def test_health_warns_when_halted_with_the_reason() -> None:
    health = planner_health(status(S.HALTED, reason='obstacle at 0.05 m'))
    assert (health.level, health.message) == (Level.WARN, 'halted: obstacle at 0.05 m')


def test_health_warns_after_a_refused_command() -> None:
    health = planner_health(status(S.IDLE, reason='unknown action 9'))
    assert (health.level, health.message) == (Level.WARN,
                                              'last command refused: unknown action 9')
    assert health.as_dict()['reason'] == 'unknown action 9'


def test_health_is_an_error_with_the_node_error_whatever_the_state() -> None:
    health = planner_health(status(S.HALTED, reason='obstacle'), 'planner step failed: x')
    assert (health.level, health.message) == (Level.ERROR, 'planner step failed: x')


def test_milestone_ignores_only_the_phase_progress() -> None:
    base = status(S.RUNNING, phase='home->A', progress=0.25)
    assert base.milestone() == status(S.RUNNING, phase='home->A', progress=0.75).milestone()
    assert base.milestone() != status(S.RUNNING, phase='A->B', progress=0.25).milestone()
    assert base.milestone() != status(S.RUNNING, phase='home->A', cycle=1).milestone()


# --- clock steps ------------------------------------------------------------------------------

def test_clock_step_is_the_elapsed_node_clock_time() -> None:
    assert clock_step(100_000_000_000, 100_020_000_000) == ClockStep(pytest.approx(0.02))


def test_clock_step_before_the_first_clock_reading_is_zero() -> None:
    assert clock_step(0, 100_000_000_000) == ClockStep(0.0)      # sim time: first /clock


def test_clock_step_back_in_time_is_zero_with_a_warning() -> None:
    step = clock_step(5_000_000_000, 3_750_000_000)
    assert step.dt == 0.0
    assert step.warning == 'clock jumped back by 1.250 s; planner not advanced'


def test_clock_step_of_a_standing_clock_is_zero_without_warning() -> None:
    assert clock_step(7, 7) == ClockStep(0.0)
