import math

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from worm_description.robot import default_robot
from worm_gait.cycle import plan_cycle
from worm_gait.errors import GaitParameterError
from worm_gait.gaits import Direction, pose_a
from worm_gait.planner import Action, GaitPlanner, GaitRequest, PlannerState, Setpoint


ROBOT = default_robot()
ETA, PHASE = 0.02, 0.5
DT = 0.01
START = GaitRequest(Action.START, step_length=ETA, phase_time=PHASE, cycles=1)


def run_until(planner: GaitPlanner, state: PlannerState, limit: float = 30.0,
              dt: float = DT) -> list[Setpoint]:
    out = []
    for _ in range(int(limit / dt)):
        out.append(planner.step(dt))
        if planner.status().state is state:
            return out
    raise AssertionError(f'never reached {state.name}: {planner.status()}')


def q_of(setpoints: list[Setpoint]) -> np.ndarray:
    return np.array([s.positions for s in setpoints])


def assert_smooth(setpoints: list[Setpoint], dt: float = DT) -> None:
    q = q_of(setpoints)
    qd = np.array([s.velocities for s in setpoints])
    assert np.abs(qd).max() <= ROBOT.servo.max_speed * (1 + 1e-9)
    # position steps bounded by the rated speed: no jumps
    assert np.abs(np.diff(q, axis=0)).max() <= ROBOT.servo.max_speed * dt * 1.01


def test_start_yields_a_full_cycle_that_matches_the_trajectory_functions() -> None:
    planner = GaitPlanner(ROBOT)
    assert planner.command(START).accepted
    traj = plan_cycle(ETA, PHASE, ROBOT).trajectory
    assert traj is not None
    setpoints = run_until(planner, PlannerState.IDLE)
    assert len(setpoints) == pytest.approx(traj.duration / DT, abs=1)
    for k, sp in enumerate(setpoints[:-1], start=1):
        q, qd, _ = traj.sample(k * DT)
        np.testing.assert_allclose(sp.positions, q, atol=1e-9)
        np.testing.assert_allclose(sp.velocities, qd, atol=1e-8)
    assert setpoints[-1].positions == (0.0,) * 5
    assert planner.status().cycle == 1 and planner.status().cycles_requested == 1


def test_status_names_the_phase_and_its_progress() -> None:
    planner = GaitPlanner(ROBOT)
    planner.command(START)
    planner.step(0.25)
    status = planner.status()
    assert status.state is PlannerState.RUNNING
    assert (status.phase, status.phase_progress) == ('home->A', pytest.approx(0.5))
    assert status.hump_angle == pytest.approx(math.radians(29.6844), abs=1e-5)
    assert status.step_length == ETA
    planner.step(0.5)
    assert (planner.status().phase, planner.status().phase_progress) == (
        'A->B', pytest.approx(0.5))


def test_tail_forward_plays_the_reverse_cycle() -> None:
    planner = GaitPlanner(ROBOT)
    planner.command(GaitRequest(Action.START, ETA, PHASE, 1, Direction.TAIL_FORWARD))
    assert planner.status().phase == 'home->B'


def test_cycles_zero_runs_until_stopped() -> None:
    planner = GaitPlanner(ROBOT)
    planner.command(GaitRequest(Action.START, ETA, PHASE, cycles=0))
    for _ in range(int(5 * 3 * PHASE / DT) + 5):
        planner.step(DT)
    assert planner.status().state is PlannerState.RUNNING
    assert planner.status().cycle == 5


def test_one_large_dt_crosses_several_phases_exactly() -> None:
    planner = GaitPlanner(ROBOT)
    planner.command(GaitRequest(Action.START, ETA, PHASE, cycles=0))
    sp = planner.step(3 * PHASE + 0.2)
    traj = plan_cycle(ETA, PHASE, ROBOT).trajectory
    assert traj is not None
    np.testing.assert_allclose(sp.positions, traj.sample(0.2)[0], atol=1e-12)
    assert planner.status().cycle == 1


@pytest.mark.parametrize('when', [0.13, 0.61, 1.07, 1.42])
def test_stop_returns_home_smoothly_from_anywhere(when: float) -> None:
    planner = GaitPlanner(ROBOT)
    planner.command(GaitRequest(Action.START, ETA, PHASE, cycles=0))
    before = [planner.step(DT) for _ in range(round(when / DT))]
    result = planner.command(GaitRequest(Action.STOP))
    assert result.accepted and result.state is PlannerState.STOPPING
    assert planner.status().phase == 'stop->home'
    after = run_until(planner, PlannerState.IDLE)
    assert_smooth(before + after)
    vel = np.array([s.velocities for s in before[-1:] + after[:1]])
    assert np.abs(np.diff(vel, axis=0)).max() < 0.2    # velocity continuous too
    assert after[-1].positions == (0.0,) * 5 and after[-1].velocities == (0.0,) * 5


def test_stop_when_idle_is_accepted_and_stays_idle() -> None:
    planner = GaitPlanner(ROBOT)
    result = planner.command(GaitRequest(Action.STOP))
    assert result.accepted and result.note == 'already idle at home'
    assert planner.status().state is PlannerState.IDLE


def test_obstacle_halts_at_the_end_of_the_current_phase() -> None:
    planner = GaitPlanner(ROBOT)
    planner.command(GaitRequest(Action.START, ETA, PHASE, cycles=0, stop_distance=0.10))
    planner.step(0.3)                                 # in home->A
    planner.update_range(0.08)
    assert planner.status().state is PlannerState.RUNNING
    run_until(planner, PlannerState.HALTED)
    status = planner.status()
    assert status.reason == 'obstacle at 0.08 m < stop distance 0.1 m'
    assert (status.phase, status.phase_progress) == ('home->A', 1.0)
    held = planner.step(1.0)
    np.testing.assert_allclose(held.positions, pose_a(status.hump_angle), atol=1e-12)
    assert held.velocities == (0.0,) * 5


def test_range_above_stop_distance_does_not_halt() -> None:
    planner = GaitPlanner(ROBOT)
    planner.command(GaitRequest(Action.START, ETA, PHASE, cycles=1, stop_distance=0.10))
    for reading in (0.5, math.inf, math.nan, -1.0, 0.11):
        planner.update_range(reading)
    run_until(planner, PlannerState.IDLE)
    assert planner.status().reason == ''


def test_start_after_halt_returns_home_then_runs_the_new_gait() -> None:
    planner = GaitPlanner(ROBOT)
    planner.command(GaitRequest(Action.START, ETA, PHASE, cycles=0, stop_distance=0.10))
    planner.update_range(0.05)
    run_until(planner, PlannerState.HALTED)
    planner.update_range(1.0)
    result = planner.command(GaitRequest(Action.START, 0.01, PHASE, cycles=1))
    assert result.accepted and planner.status().phase == 'A->home'
    setpoints = run_until(planner, PlannerState.IDLE)
    assert_smooth(setpoints)
    assert planner.status().step_length == 0.01 and planner.status().cycle == 1


def test_start_is_refused_while_an_obstacle_is_within_the_stop_distance() -> None:
    planner = GaitPlanner(ROBOT)
    planner.update_range(0.05)
    result = planner.command(GaitRequest(Action.START, ETA, PHASE, stop_distance=0.10))
    assert not result.accepted
    assert result.reason == 'obstacle at 0.05 m < stop distance 0.1 m'


@pytest.mark.parametrize(('request_', 'match'), [
    (GaitRequest(Action.START, math.nan, PHASE), 'η = nan is not finite'),
    (GaitRequest(Action.START, -0.01, PHASE), 'η = -0.01 m must be > 0'),
    (GaitRequest(Action.START, 0.2, PHASE), 'joint_2 at +108.20°'),
    (GaitRequest(Action.START, ETA, 0.1), 'joint_2 needs 15.543 rad/s'),
    (GaitRequest(Action.START, ETA, 0.0), 'phase time 0.0 s'),
    (GaitRequest(Action.START, ETA, PHASE, cycles=-1), 'cycles -1'),
    (GaitRequest(Action.START, ETA, PHASE, direction=3), 'direction 3'),
    (GaitRequest(Action.START, ETA, PHASE, stop_distance=math.nan), 'stop distance nan'),
    (GaitRequest(9), 'unknown action 9'),
    (GaitRequest(Action.RESUME), 'RESUME refused: the planner is RUNNING'),
])
def test_bad_commands_are_refused_and_the_running_gait_kept(request_, match: str) -> None:
    planner = GaitPlanner(ROBOT)
    planner.command(GaitRequest(Action.START, ETA, PHASE, cycles=0))
    planner.step(0.3)
    twin = GaitPlanner(ROBOT)
    twin.command(GaitRequest(Action.START, ETA, PHASE, cycles=0))
    twin.step(0.3)
    result = planner.command(request_)
    assert not result.accepted and match in result.reason
    assert match in planner.status().reason
    assert planner.status().state is PlannerState.RUNNING
    for _ in range(100):
        np.testing.assert_array_equal(planner.step(DT).positions, twin.step(DT).positions)


def test_pause_holds_the_setpoint_and_resume_continues() -> None:
    planner = GaitPlanner(ROBOT)
    planner.command(GaitRequest(Action.START, ETA, PHASE, cycles=1))
    planner.step(0.7)
    held = planner.setpoint()
    assert planner.command(GaitRequest(Action.PAUSE)).accepted
    for _ in range(50):
        sp = planner.step(DT)
        assert sp.positions == held.positions and sp.velocities == (0.0,) * 5
    assert planner.status().state is PlannerState.PAUSED
    assert planner.command(GaitRequest(Action.RESUME)).accepted
    traj = plan_cycle(ETA, PHASE, ROBOT).trajectory
    assert traj is not None
    np.testing.assert_allclose(planner.step(0.1).positions, traj.sample(0.8)[0], atol=1e-12)


def test_pause_when_idle_is_refused() -> None:
    planner = GaitPlanner(ROBOT)
    result = planner.command(GaitRequest(Action.PAUSE))
    assert not result.accepted and 'the planner is IDLE' in result.reason


def test_stop_while_paused_starts_from_rest() -> None:
    planner = GaitPlanner(ROBOT)
    planner.command(GaitRequest(Action.START, ETA, PHASE, cycles=0))
    planner.step(0.6)
    planner.command(GaitRequest(Action.PAUSE))
    held = planner.step(DT)
    planner.command(GaitRequest(Action.STOP))
    after = run_until(planner, PlannerState.IDLE)
    assert_smooth([held, *after])
    assert np.abs(after[0].velocities).max() < 0.2


def test_start_while_running_replaces_the_gait_at_the_next_home_pose() -> None:
    planner = GaitPlanner(ROBOT)
    planner.command(GaitRequest(Action.START, ETA, PHASE, cycles=0))
    planner.step(0.6)
    result = planner.command(GaitRequest(Action.START, 0.01, PHASE, cycles=2))
    assert result.accepted and 'next home pose' in result.note
    assert planner.status().step_length == ETA
    while planner.status().step_length == ETA:
        planner.step(DT)
    status = planner.status()
    assert (status.phase, status.cycle, status.cycles_requested) == ('home->A', 0, 2)
    assert status.phase_progress < 0.05


def test_start_while_stopping_runs_after_reaching_home() -> None:
    planner = GaitPlanner(ROBOT)
    planner.command(GaitRequest(Action.START, ETA, PHASE, cycles=0))
    planner.step(0.4)
    planner.command(GaitRequest(Action.STOP))
    assert planner.command(GaitRequest(Action.START, 0.01, PHASE, cycles=1)).accepted
    assert planner.status().state is PlannerState.STOPPING
    run_until(planner, PlannerState.IDLE)
    assert planner.status().step_length == 0.01 and planner.status().cycle == 1


def test_step_refuses_negative_dt() -> None:
    with pytest.raises(GaitParameterError, match='dt -0.1 s'):
        GaitPlanner(ROBOT).step(-0.1)


def test_planner_refuses_bad_stop_time() -> None:
    with pytest.raises(GaitParameterError, match='stop_time 0.0 s'):
        GaitPlanner(ROBOT, stop_time=0.0)


commands = st.sampled_from([
    GaitRequest(Action.START, 0.02, 0.5, 0), GaitRequest(Action.START, 0.05, 0.8, 1),
    GaitRequest(Action.START, 0.01, 0.4, 2, Direction.TAIL_FORWARD, 0.1),
    GaitRequest(Action.STOP), GaitRequest(Action.PAUSE), GaitRequest(Action.RESUME),
    GaitRequest(Action.START, math.nan, 0.5)])


@settings(max_examples=40, deadline=None)
@given(st.lists(st.tuples(commands, st.integers(0, 120), st.floats(0.0, 0.2)), max_size=8))
def test_no_command_sequence_makes_the_setpoint_jump(script) -> None:
    planner = GaitPlanner(ROBOT)
    previous = np.array(planner.setpoint().positions)
    for request, steps, reading in script:
        planner.command(request)
        planner.update_range(reading)
        for _ in range(steps):
            sp = planner.step(DT)
            q = np.array(sp.positions)
            assert np.abs(q - previous).max() <= ROBOT.servo.max_speed * DT * (1 + 1e-6)
            assert np.abs(sp.velocities).max() <= ROBOT.servo.max_speed * (1 + 1e-6)
            previous = q
    if planner.status().state is PlannerState.IDLE:
        assert planner.setpoint().positions == (0.0,) * 5
