"""The controller node follows a trajectory_msgs/JointTrajectory on ``joint_trajectory``."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from tests.support import collect, json_records, Proc, ProcessGroup, wait_record
from worm_description.robot import default_robot


NODES = Path(__file__).parent / 'nodes'
PUB = NODES / 'control_pub.py'
ECHO = NODES / 'control_echo.py'
NAMES = list(default_robot().joint_names)
UPPER = default_robot().limits()[0][1]


def start_nodes(procs: ProcessGroup, *setpoint_params: str) -> tuple[Proc, Proc]:
    ctl = procs.worm('controller', 'run', 'worm_control', 'controller', '--ros-args',
                     '-p', 'kp:=0.0', '-p', 'kd:=0.0')      # the command is the setpoint
    echo = procs.python('echo', ECHO)
    procs.python('states', PUB, '--ros-args', '-r', '__node:=states', '-p',
                 'topic:=joint_states', '-p', 'position:=[0.0, 0.0, 0.0, 0.0, 0.0]')
    procs.python('setpoints', PUB, '--ros-args', '-r', '__node:=setpoints', '-p',
                 'topic:=joint_setpoints', '-p', 'position:=[0.1, 0.1, 0.1, 0.1, 0.1]',
                 *setpoint_params)
    return ctl, echo


def start_publisher(procs: ProcessGroup, name: str, trajectory: dict[str, Any]) -> Proc:
    return procs.worm(name, 'topic', 'pub', '--once', '--max-wait-time-secs', '20',
                      'joint_trajectory', 'trajectory_msgs/msg/JointTrajectory',
                      json.dumps(trajectory).replace('NaN', '.nan').replace('Infinity', '.inf'))


def publish(procs: ProcessGroup, name: str, trajectory: dict[str, Any]) -> None:
    pub = start_publisher(procs, name, trajectory)
    assert pub.wait(30.0) == 0, pub.output


def point(seconds: float, positions: list[float], **extra: object) -> dict[str, Any]:
    sec = int(seconds // 1)
    return {'positions': positions, 'time_from_start': {
        'sec': sec, 'nanosec': int(round((seconds - sec) * 1e9))}, **extra}


def test_joint_commands_follow_a_trajectory_then_the_planner_again(procs: ProcessGroup) -> None:
    ctl, echo = start_nodes(procs)
    _, line = collect(echo, 'joint_commands', 1,
                      lambda r: np.allclose(r['position'], 0.1))
    publish(procs, 'trajectory', {'joint_names': ['joint_2', 'joint_4'], 'points': [
        point(0.6, [0.4, -0.2]), point(1.2, [-0.3, 0.0])]})
    ctl.wait_for(r'INFO.*joint_trajectory: 2 point\(s\) for joint_2, joint_4 from \+0.000 s '
                 r'to \+1.200 s')
    # Rest-to-rest cubics from the planner's 0.1 through 0.4 (at 0.6 s) to -0.3 (at 1.2 s),
    # while the other joints follow the planner's setpoints; then the planner has joint_2 again.
    _, end = collect(echo, 'joint_commands', 1, lambda r: r['position'][1] < -0.3 + 1e-9,
                     after=line)
    back, _ = collect(echo, 'joint_commands', 1, lambda r: np.allclose(r['position'], 0.1),
                      after=end)
    ran = [r['position'] for i, r in json_records(echo, line)
           if i < end and r['topic'] == 'joint_commands']
    second = np.array([p[1] for p in ran])
    peak = int(np.argmax(second))
    assert 0.39 < second[peak] <= 0.4 + 1e-9                     # passes the first point
    assert np.all(np.diff(second[:peak + 1]) >= -1e-9)           # rises to it, then falls
    assert np.all(np.diff(second[peak:np.argmin(second) + 1]) <= 1e-9)
    assert second.min() >= -0.3 - 1e-9
    for p in ran:
        np.testing.assert_allclose([p[0], p[2], p[4]], 0.1)      # not in the trajectory
        assert -0.2 - 1e-9 <= p[3] <= 0.1 + 1e-9
    assert back  # the planner's setpoint again once the trajectory is done
    diag = wait_record(echo, '/diagnostics', lambda r: r['name'].endswith('joint control')
                       and r['values']['trajectory'] == 'none', after=line)
    assert diag['values']['refused trajectories'] == '0'


def test_after_its_last_point_the_trajectory_holds_without_new_setpoints(
        procs: ProcessGroup) -> None:
    ctl, echo = start_nodes(procs, '-p', 'count:=20')            # a planner that stopped
    _, line = collect(echo, 'joint_commands', 1, lambda r: np.allclose(r['position'], 0.1))
    publish(procs, 'trajectory', {'joint_names': ['joint_1'], 'points': [
        point(0.0, [0.1], velocities=[0.0]), point(0.5, [0.3], velocities=[0.0])]})
    done, line = collect(echo, 'joint_commands', 1,
                         lambda r: abs(r['position'][0] - 0.3) < 1e-12, after=line)
    held, _ = collect(echo, 'joint_commands', 20, after=line)
    for r in held:
        np.testing.assert_allclose(r['position'], [0.3, 0.1, 0.1, 0.1, 0.1])


def test_bad_trajectories_are_refused_with_the_reason(procs: ProcessGroup) -> None:
    ctl, echo = start_nodes(procs)
    _, line = collect(echo, 'joint_commands', 1)
    bad = [
        ({'joint_names': ['joint_1', 'joint_9'], 'points': [point(0.5, [0.1, 0.1])]},
         r"unknown joint 'joint_9' \(known: joint_1, joint_2, joint_3, joint_4, joint_5\)"),
        ({'joint_names': ['joint_1', 'joint_1'], 'points': [point(0.5, [0.1, 0.1])]},
         r"repeated joint names in \['joint_1', 'joint_1'\]"),
        ({'joint_names': ['joint_1'], 'points': [point(1.0, [0.1]), point(0.5, [0.2])]},
         r'point 1: time_from_start 0.5 s does not increase \(point 0 is at 1.0 s\)'),
        ({'joint_names': ['joint_1'], 'points': [
            {'positions': [0.1], 'time_from_start': {'sec': -1}}]},
         r'point 0: time_from_start -1.0 s is not a time >= 0'),
        ({'joint_names': ['joint_1'], 'points': [point(0.5, [float('nan')])]},
         r'point 0: position of joint_1 is nan'),
        ({'joint_names': ['joint_1'], 'points': [point(0.5, [float('inf')])]},
         r'point 0: position of joint_1 is inf'),
        ({'joint_names': ['joint_1'], 'points': [point(0.5, [UPPER + 0.5])]},
         r'point 0: position of joint_1 = \S+ rad is outside its limits'),
        ({'joint_names': ['joint_1', 'joint_2'], 'points': [point(0.5, [0.1])]},
         r'point 0: 1 positions for 2 joint names'),
        ({'joint_names': ['joint_1'], 'points': [point(0.5, [0.1], velocities=[0.0, 0.0])]},
         r'point 0: 2 velocities for 1 joint names'),
    ]
    # One publisher per bad trajectory, all at once (each refusal is its own message; the
    # order they arrive in does not matter).
    pubs = [start_publisher(procs, f'bad{i}', t) for i, (t, _) in enumerate(bad)]
    for pub in pubs:
        assert pub.wait(60.0) == 0, pub.output
    for _, reason in bad:
        ctl.wait_for(rf'WARN.*refused a joint_trajectory message: {reason}')
    diag = wait_record(echo, '/diagnostics', lambda r: r['name'].endswith('joint control')
                       and int(r['values']['refused trajectories']) == len(bad), after=line)
    assert diag['values']['trajectory'] == 'none'
    commands, _ = collect(echo, 'joint_commands', 5, after=line)
    for r in commands:
        np.testing.assert_allclose(r['position'], 0.1)           # the planner's, untouched
    assert ctl.popen.poll() is None
