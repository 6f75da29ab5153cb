"""The gait planner node as a process: cycles, stop, obstacles, refusals, start-up parameters."""

from __future__ import annotations

from collections.abc import Callable, Iterator
import json
import math
import os
from pathlib import Path
import re
from typing import Any

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from tests.support import collect, json_records, Proc, ProcessGroup
from worm_description.robot import default_robot
from worm_gait.cycle import plan_cycle
from worm_gait.planner import Action, GaitPlanner, GaitRequest, PlannerState


ROOT = Path(__file__).resolve().parent.parent
PROBE = ROOT / 'tests' / 'nodes' / 'gait_probe.py'
CONFIG = ROOT / 'src' / 'worm_gait' / 'config' / 'planner.yaml'
RATE = 50.0
#: Received positions vs the core's trajectory at the received stamps [rad]. The stamps are
#: exact (ns); the only error is the fitted command instant t0 (xatol 1e-12 s × ≤ 6 rad/s).
POSITION_TOL = 1e-7
S = PlannerState
Record = dict[str, Any]


class Probe:
    """tests/nodes/gait_probe.py: JSON records out, orders in through a FIFO."""

    def __init__(self, procs: ProcessGroup, tmp_path: Path) -> None:
        fifo = tmp_path / 'orders'
        os.mkfifo(fifo)
        self._fd = os.open(fifo, os.O_RDWR)     # never blocks; the probe reads when it is up
        self.proc: Proc = procs.python('probe', PROBE, str(fifo))
        self.cursor = 0

    def close(self) -> None:
        os.close(self._fd)

    def send(self, **order: Any) -> None:
        os.write(self._fd, (json.dumps(order) + '\n').encode())

    def command(self, action: int, **fields: Any) -> None:
        self.send(command={'action': action, **fields})

    def records(self, topic: str, start: int = 0) -> list[Record]:
        return [rec for _, rec in json_records(self.proc, start, topic)]

    def wait(self, topic: str, pred: Callable[[Record], object], timeout: float = 10.0,
             every: Callable[[], None] | None = None) -> Record:
        """The first new ``topic`` record matching ``pred``; moves the cursor past it."""
        found, self.cursor = collect(self.proc, topic, 1, pred, self.cursor, timeout, every)
        return found[0]

    def status(self, state: PlannerState, timeout: float = 10.0, **fields: Any) -> Record:
        """Wait for a new status with ``state`` and the given field values."""
        return self.wait('gait/status', lambda r: r['state'] == state and all(
            r[k] == v for k, v in fields.items()), timeout)


@pytest.fixture
def probe(procs: ProcessGroup, tmp_path: Path) -> Iterator[Probe]:
    p = Probe(procs, tmp_path)
    yield p
    p.close()


def start_planner(procs: ProcessGroup, *params: str) -> Proc:
    args = [a for p in params for a in ('-p', p)]
    return procs.worm('planner', 'run', 'worm_gait', 'planner', '--ros-args',
                      '-p', f'rate:={RATE}', *args)


def start(eta: float = 0.02, phase_time: float = 0.4, cycles: int = 0,
          stop_distance: float = 0.0) -> dict[str, Any]:
    return {'step_length': eta, 'phase_time': phase_time, 'cycles': cycles, 'direction': 1,
            'stop_distance': stop_distance}


def arrays(setpoints: list[Record]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    t = np.array([r['stamp'] for r in setpoints], dtype=np.int64)
    return (t, np.array([r['position'] for r in setpoints]),
            np.array([r['velocity'] for r in setpoints]))


def test_start_plays_one_cycle_equal_to_the_core_trajectory(procs, probe) -> None:
    start_planner(procs)
    probe.status(S.IDLE)
    probe.wait('joint_setpoints', lambda r: True)      # the setpoint stream is matched
    first = len(probe.proc.lines)
    probe.command(Action.START, **start(cycles=1))
    probe.status(S.RUNNING, phase='home->A')
    probe.status(S.IDLE, cycle=1)
    t_ns, q, qd = arrays(probe.records('joint_setpoints', first))
    traj = plan_cycle(0.02, 0.4, default_robot()).trajectory
    assert traj is not None
    moving = np.flatnonzero(np.abs(q).max(axis=1) > 0)
    assert moving.size > 0
    base = t_ns[moving[0]]
    t = (t_ns - base) * 1e-9            # relative seconds keep the fit precise

    def error(t0: float) -> float:
        return max(np.abs(traj.sample(tk - t0)[0] - qk).max() for tk, qk in zip(t, q, strict=True))

    lo = -1.0 / RATE if moving[0] == 0 else (t_ns[moving[0] - 1] - base) * 1e-9
    t0 = minimize_scalar(error, bounds=(lo, 0.0), method='bounded',
                         options={'xatol': 1e-12}).x
    assert error(t0) < POSITION_TOL
    expected_qd = np.array([traj.sample(tk - t0)[1] if 0 <= tk - t0 <= traj.duration
                            else np.zeros(5) for tk in t])
    assert np.abs(expected_qd - qd).max() < 1e-5
    inside = t[(t >= t0) & (t <= t0 + traj.duration)]
    assert inside.size >= round(traj.duration * RATE) - 2, 'setpoints lost'   # 1.2 s: 58.000…01
    span = t[-1] - t[0]
    assert abs((t.size - 1) / span - RATE) < 0.1 * RATE and np.diff(t).max() < 4 / RATE
    assert probe.records('joint_setpoints', first)[0]['name'] == list(
        default_robot().joint_names)
    np.testing.assert_array_equal(q[-1], np.zeros(5))      # IDLE at exactly home


def test_stop_returns_home_continuously_and_ends_idle(procs, probe) -> None:
    start_planner(procs)
    probe.status(S.IDLE)
    probe.command(Action.START, **start(phase_time=0.6))
    probe.wait('gait/status', lambda r: r['phase'] == 'A->B' and r['phase_progress'] > 0.2)
    first = len(probe.proc.lines)
    probe.command(Action.STOP)
    probe.status(S.STOPPING, phase='stop->home')
    probe.status(S.IDLE, phase='', reason='')
    t_ns, q, qd = arrays(probe.records('joint_setpoints', first))
    steps = np.abs(np.diff(q, axis=0)).max(axis=1)
    bound = default_robot().servo.max_speed * np.diff(t_ns) * 1e-9 * 1.01
    assert (steps <= bound).all(), 'the return home jumps'
    assert np.abs(q[0]).max() > 0.1, 'STOP was sent mid-motion'
    np.testing.assert_array_equal(q[-1], np.zeros(5))
    np.testing.assert_array_equal(qd[-1], np.zeros(5))


def test_obstacle_halts_at_the_end_of_the_phase_with_the_reason(procs, probe) -> None:
    planner = start_planner(procs)
    probe.status(S.IDLE)
    probe.command(Action.START, **start(stop_distance=0.10))
    probe.status(S.RUNNING, phase='home->A')
    probe.send(range=math.inf)          # REP 117: nothing in range
    probe.send(range=math.nan)
    planner.wait_for(r'range reading nan m ignored')
    probe.status(S.RUNNING, phase='B->home')      # neither latched a halt
    probe.wait('gait/status', lambda r: r['state'] == S.HALTED,
               every=lambda: probe.send(range=0.05))
    halted = probe.status(S.HALTED)
    assert halted['reason'] == 'obstacle at 0.05 m < stop distance 0.1 m'
    assert halted['phase_progress'] == 1.0
    hold = probe.wait('joint_setpoints', lambda r: True)
    later = probe.wait('joint_setpoints', lambda r: r['stamp'] > hold['stamp'])
    assert later['position'] == hold['position'] and later['velocity'] == [0.0] * 5
    poses = plan_cycle(0.02, 0.4, default_robot()).poses
    assert any(np.allclose(hold['position'], p.angles, atol=0) for p in poses)


BAD_COMMANDS = [
    ({'action': Action.START, **start(eta=math.nan)}, 'nan'),
    ({'action': Action.START, **start(phase_time=-1.0)}, '-1.0'),
    ({'action': Action.START, **start(eta=0.2)}, 'outside its range'),
    ({'action': Action.START, **start(phase_time=0.1)}, 'phase time must be'),
    ({'action': 9}, 'unknown action 9'),
]


def test_bad_commands_are_refused_and_the_node_keeps_the_last_good_state(procs, probe) -> None:
    planner = start_planner(procs)
    probe.status(S.IDLE)
    for order, words in BAD_COMMANDS:
        req = GaitRequest(**order)
        expected = GaitPlanner().command(req).reason
        assert words in expected
        probe.command(**order)
        probe.status(S.IDLE, reason=expected)
        planner.wait_for(re.escape(f'refused: {expected[:40]}'))
    probe.command(Action.START, **start())
    probe.status(S.RUNNING, reason='', step_length=0.02)
    probe.command(Action.START, **start(eta=math.nan))
    refused = probe.wait('gait/status', lambda r: r['reason'] != '')
    assert refused['state'] == S.RUNNING and refused['step_length'] == 0.02
    probe.wait('joint_setpoints', lambda r: max(map(abs, r['velocity'])) > 0)
    assert planner.popen.poll() is None


def test_start_up_parameters_alone_run_a_gait(procs, probe) -> None:
    # Three cycles (7.5 s): Fast DDS took up to 2.9 s here to match a new node's endpoints, and
    # the gait starts with the node.
    start_planner(procs, 'start:=true', 'step_length:=0.03', 'phase_time:=0.5', 'cycles:=3',
                  'stop_distance:=0.05')
    running = probe.wait('gait/status', lambda r: r['state'] in (S.RUNNING, S.IDLE))
    assert running['state'] == S.RUNNING and running['step_length'] == 0.03
    assert running['cycles_requested'] == 3
    probe.status(S.IDLE, cycle=3)
    assert max(abs(x) for r in probe.records('joint_setpoints') for x in r['position']) > 0.5


def test_sim_time_drives_the_stamps_and_the_trajectory(procs, probe) -> None:
    start_planner(procs, 'use_sim_time:=true')
    probe.wait('gait/status', lambda r: True, every=lambda: probe.send(clock=[100.0]))
    probe.command(Action.START, **start(cycles=1))
    probe.status(S.RUNNING)
    probe.send(clock=[100.0 + k / RATE for k in range(1, 71)])
    probe.status(S.IDLE, cycle=1)
    setpoints = probe.records('joint_setpoints')
    t_ns, q, _ = arrays(setpoints)
    assert t_ns.min() >= 100_000_000_000 and t_ns.max() <= 101_400_000_000
    traj = plan_cycle(0.02, 0.4, default_robot()).trajectory
    assert traj is not None
    t = t_ns * 1e-9 - 100.0         # the command arrived at sim time 100 s exactly
    assert max(np.abs(traj.sample(tk)[0] - qk).max() for tk, qk in zip(t, q, strict=True)) < 1e-9


def test_params_file_has_the_node_defaults() -> None:
    from worm_dds.paramfile import load_params_file
    from worm_gait.config import PlannerConfig
    values = load_params_file(CONFIG, '/worm/planner')
    defaults = PlannerConfig()
    assert values and all(getattr(defaults, k) == v for k, v in values.items())
    assert set(values) == set(PlannerConfig.__dataclass_fields__) - {'joint_names'}


@pytest.fixture
def make_node(ros_env: dict[str, str], monkeypatch: pytest.MonkeyPatch) -> Iterator[Any]:
    """Build a PlannerNode in this process (its own domain), for parameter tests."""
    for key in ('ROS_DOMAIN_ID', 'CYCLONEDDS_URI', 'ROS_AUTOMATIC_DISCOVERY_RANGE'):
        monkeypatch.setenv(key, ros_env[key])
    from worm_common import ros
    from worm_gait.planner_node import PlannerNode
    made = []

    def make(*params: str) -> PlannerNode:
        ros.init(args=['planner', '--ros-args', *(a for p in params for a in ('-p', p))])
        made.append(PlannerNode())
        return made[-1]
    yield make
    for node in made:
        node.destroy_node()
    ros.try_shutdown()


def test_invalid_parameter_updates_are_refused_with_the_reason(make_node) -> None:
    from worm_common import ros
    node = make_node('start:=true')

    def reason(name: str, value: Any) -> str:
        result = node.set_parameters([ros.Parameter(name, value=value)])[0]
        assert not result.successful
        return result.reason
    assert reason('rate', -5.0) == 'rate -5.0 Hz must be in (0, 1000]'
    assert reason('status_rate', math.inf) == 'status_rate inf Hz must be in (0, 100]'
    assert reason('stop_time', 0.0) == 'stop_time 0.0 s must be finite and > 0'
    assert reason('trajectory', 'quintic') == (
        'trajectory can change only while the planner is IDLE; it is RUNNING')
    assert 'read-only' in reason('step_length', 0.05).lower()
    assert node.get_parameter('rate').value == RATE
    assert node.set_parameters([ros.Parameter('rate', value=100.0)])[0].successful
    assert node.get_parameter('rate').value == 100.0


def test_idle_planner_rebuilds_for_valid_joint_names_only(make_node) -> None:
    from worm_common import ros
    node = make_node()
    bad = node.set_parameters([ros.Parameter('joint_names', value=['a', 'b'])])[0]
    assert not bad.successful and bad.reason == (
        "joint_names has 2 values for 5 joints: ['a', 'b']")
    dup = node.set_parameters([ros.Parameter('joint_names', value=['a'] * 5)])[0]
    assert not dup.successful and 'must be unique' in dup.reason
    names = [f'j{i}' for i in range(5)]
    assert node.set_parameters([ros.Parameter('joint_names', value=names)])[0].successful
    assert node.set_parameters([ros.Parameter('trajectory', value='septic')])[0].reason == (
        "trajectory 'septic' must be one of cubic, quintic")
    assert node.set_parameters([ros.Parameter('transition', value='wavy')])[0].reason == (
        "transition 'wavy' must be one of joint, anchored")
    assert node.set_parameters([ros.Parameter('transition', value='anchored')])[0].successful


def test_transition_parameter_selects_the_planned_joint_paths(make_node) -> None:
    from worm_common import ros
    from worm_gait.config import PlannerConfig
    from worm_gait.planner_params import make_planner
    big = GaitRequest(Action.START, 0.15, 1.0, 1, 1, 0.0)  # anchored shift needs joint_3 ≈ −102.8°
    assert make_planner(PlannerConfig()).command(big).accepted
    refused = make_planner(PlannerConfig(transition='anchored')).command(big)
    assert not refused.accepted and 'no footprint-keeping path' in refused.reason
    node = make_node('transition:=anchored')
    assert node.get_parameter('transition').value == 'anchored'
    assert node.set_parameters([ros.Parameter('transition', value='joint')])[0].successful
