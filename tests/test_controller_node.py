"""The controller node as a process, driven with synthetic setpoints and joint states."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
import re
from typing import Any

import numpy as np
import pytest
import yaml

from tests.support import collect, json_records, Proc, ProcessGroup
from worm_description.robot import default_robot


NODES = Path(__file__).parent / 'nodes'
PUB = NODES / 'control_pub.py'
ECHO = NODES / 'control_echo.py'
NAMES = list(default_robot().joint_names)
LOWER, UPPER = np.array(default_robot().limits()).T
#: θd; joint_5 close enough to its upper limit that θd + 0.5 e is clamped.
SETPOINT = np.array([0.1, 0.2, -0.2, -0.2, 0.9 * UPPER[4]])


def _floats(values: Any) -> str:
    return '[' + ', '.join(repr(float(v)) for v in values) + ']'


def start_controller(procs: ProcessGroup, *params: str) -> Proc:
    args = ['run', 'worm_control', 'controller', '--ros-args']
    for param in params:
        args += ['-p', param]
    return procs.worm('controller', *args)


def start_pub(procs: ProcessGroup, name: str, topic: str, position: Any, *params: str) -> Proc:
    args = ['--ros-args', '-r', f'__node:={name}', '-p', f'topic:={topic}',
            '-p', f'position:={_floats(position)}']
    for param in params:
        args += ['-p', param]
    return procs.python(name, PUB, *args)




def test_servo_command_is_setpoint_plus_correction_within_limits(procs: ProcessGroup) -> None:
    ctl = start_controller(procs, 'kp:=0.5', 'kd:=0.0')
    echo = procs.python('echo', ECHO)
    setpoints = start_pub(procs, 'setpoints', 'joint_setpoints', SETPOINT)
    collect(echo, '/diagnostics', 1, lambda r: r['message'].startswith('waiting'))
    setpoints.wait_for('sent 10')
    ctl.wait_for('no joint_commands until every joint has a setpoint and a measurement')
    assert not [r for _, r in json_records(echo) if r['topic'] == 'joint_commands']
    start_pub(procs, 'states', 'joint_states', [0.0] * 5, 'velocity:=[0.0, 0.0, 0.0, 0.0, 0.0]')
    commands, _ = collect(echo, 'joint_commands', 5)
    expected = np.minimum(1.5 * SETPOINT, UPPER)
    assert expected[4] == UPPER[4]
    for cmd in commands:
        assert cmd['name'] == NAMES and cmd['effort'] == [] and cmd['stamp'] > 0
        np.testing.assert_allclose(cmd['position'], expected, atol=1e-12)
    state = collect(echo, 'controller/state', 1)[0][0]
    assert (state['law'], state['mode'], state['stale']) == ('pd', 'servo', False)
    np.testing.assert_allclose(state['desired'], SETPOINT)
    np.testing.assert_allclose(state['error'], SETPOINT)
    np.testing.assert_allclose(state['measured'], 0.0)
    assert sorted(state['components']) == ['d', 'p']
    np.testing.assert_allclose(state['components']['p'], 0.5 * SETPOINT)
    np.testing.assert_allclose(state['components']['d'], 0.0)
    assert ctl.output.count('no joint_commands until') == 1


def test_controller_state_error_is_the_error_the_law_used(procs: ProcessGroup) -> None:
    # A moving setpoint: the law takes it carried to the measurement's stamp, not as sampled.
    start_controller(procs, 'kp:=0.5', 'kd:=0.0')
    echo = procs.python('echo', ECHO)
    start_pub(procs, 'setpoints', 'joint_setpoints', SETPOINT, 'rate:=20.0',
              'velocity:=[0.5, 0.5, 0.5, 0.5, 0.5]')
    start_pub(procs, 'states', 'joint_states', [0.0] * 5, 'rate:=30.0',
              'velocity:=[0.0, 0.0, 0.0, 0.0, 0.0]')
    states, _ = collect(echo, 'controller/state', 20, lambda r: not r['stale'])
    carried = 0
    for state in states:
        error = np.array(state['error'])
        np.testing.assert_allclose(error, np.subtract(state['desired'], state['measured']))
        np.testing.assert_allclose(state['components']['p'], 0.5 * error, atol=1e-12)
        carried += not np.allclose(state['desired'], SETPOINT)
    assert carried, 'the setpoint was never carried to the measurement stamp'


def test_torque_mode_publishes_limited_efforts(procs: ProcessGroup) -> None:
    start_controller(procs, 'mode:=torque', 'kp:=2.0', 'kd:=0.5', 'output_limit:=0.3')
    echo = procs.python('echo', ECHO)
    start_pub(procs, 'setpoints', 'joint_setpoints', SETPOINT)
    start_pub(procs, 'states', 'joint_states', [0.0] * 5, 'velocity:=[0.1, 0.1, 0.1, 0.1, 0.1]')
    commands, _ = collect(echo, 'joint_commands', 3)
    expected = np.clip(2.0 * SETPOINT - 0.5 * 0.1, -0.3, 0.3)
    for cmd in commands:
        assert cmd['position'] == [] and cmd['name'] == NAMES
        np.testing.assert_allclose(cmd['effort'], expected, atol=1e-12)


def test_controller_state_carries_the_smc_components(procs: ProcessGroup) -> None:
    beta = [5.0, 5.0, 4.0, 4.0, 3.0]
    start_controller(procs, 'law:=smc', 'mode:=torque', f'beta:={_floats(beta)}')
    echo = procs.python('echo', ECHO)
    start_pub(procs, 'setpoints', 'joint_setpoints', SETPOINT)
    start_pub(procs, 'states', 'joint_states', [0.0] * 5, 'velocity:=[0.0, 0.0, 0.0, 0.0, 0.0]')
    states, _ = collect(echo, 'controller/state', 3)
    for state in states:
        parts = state['components']
        assert (state['law'], sorted(parts)) == ('smc', ['equivalent', 's', 'switching'])
        np.testing.assert_allclose(parts['s'], np.array(beta) * SETPOINT)
        np.testing.assert_allclose(state['output'],
                                   np.add(parts['equivalent'], parts['switching']))
        assert np.any(np.abs(parts['equivalent']) > 1e-3)  # the chain model's τ_eq
    command = collect(echo, 'joint_commands', 1, after=0)[0][0]
    assert command['effort'] and command['position'] == []


def test_integral_grows_by_the_error_times_node_clock_differences(procs: ProcessGroup) -> None:
    start_controller(procs, 'law:=pid', 'kp:=0.0', 'kd:=0.0', 'ki:=2.0')
    echo = procs.python('echo', ECHO)
    start_pub(procs, 'setpoints', 'joint_setpoints', SETPOINT)
    start_pub(procs, 'states', 'joint_states', [0.0] * 5)
    states, _ = collect(echo, 'controller/state', 8)
    for before, after in zip(states, states[1:], strict=False):
        dt = (after['stamp_ns'] - before['stamp_ns']) * 1e-9   # exact: float epoch seconds
        assert 0.0 < dt < 0.2                                  # resolve only 0.24 us
        np.testing.assert_allclose(np.subtract(after['components']['i'],
                                               before['components']['i']),
                                   2.0 * SETPOINT * dt, atol=1e-6)


def test_stale_measurement_sets_the_flag_and_holds_the_command(procs: ProcessGroup) -> None:
    ctl = start_controller(procs, 'kp:=0.5', 'kd:=0.0', 'stale_timeout:=0.3')
    echo = procs.python('echo', ECHO)
    first = start_pub(procs, 'setpoints', 'joint_setpoints', SETPOINT)
    # The echo hears the controller, and the controller has the setpoint, before the 0.5 s of
    # measurements (Fast DDS took up to 2.9 s here to match a new participant).
    collect(echo, '/diagnostics', 1,
            lambda r: r['message'].startswith('waiting: no measurement yet'))
    start_pub(procs, 'states', 'joint_states', [0.0] * 5, 'count:=25')
    fresh, _ = collect(echo, 'controller/state', 1, lambda r: not r['stale'])
    held, line = collect(echo, 'controller/state', 1, lambda r: r['stale'])
    ctl.wait_for(r'WARN.*measurement is .* s old \(timeout 0.3 s\); holding the last command')
    first.stop()
    moved = -SETPOINT
    start_pub(procs, 'setpoints2', 'joint_setpoints', moved)
    held_states, line = collect(echo, 'controller/state', 3,
                                lambda r: r['stale'] and np.allclose(r['desired'], moved),
                                after=line)
    for state in held + held_states:
        np.testing.assert_allclose(state['output'], fresh[0]['output'])
    commands, line = collect(echo, 'joint_commands', 3, after=line)
    for cmd in commands:
        np.testing.assert_allclose(cmd['position'], fresh[0]['output'])
    start_pub(procs, 'states2', 'joint_states', [0.0] * 5)
    resumed, _ = collect(echo, 'controller/state', 1, lambda r: not r['stale'], after=line)
    np.testing.assert_allclose(resumed[0]['output'], np.clip(1.5 * moved, LOWER, UPPER))


def test_bad_messages_are_refused_and_commands_stay_valid(procs: ProcessGroup) -> None:
    ctl = start_controller(procs, 'kp:=0.5', 'kd:=0.0')
    echo = procs.python('echo', ECHO)
    start_pub(procs, 'setpoints', 'joint_setpoints', SETPOINT)
    start_pub(procs, 'states', 'joint_states', [0.0] * 5)
    start_pub(procs, 'bad_states', 'joint_states', [1.0] * 5,
              'bad:=[nan_position, unknown_name, short_position]')
    start_pub(procs, 'bad_setpoints', 'joint_setpoints', [1.0] * 5, 'bad:=[nan_position]')
    for reason in (r'joint_states message: measurement: position of joint_2 is nan',
                   r"joint_states message: measurement: unknown joint 'joint_9'",
                   r'joint_states message: measurement: 4 positions for 5 names',
                   r'joint_setpoints message: setpoint: position of joint_2 is nan'):
        ctl.wait_for(rf'WARN.*refused a {reason}')
    _, line = collect(echo, 'joint_commands', 1)
    commands, _ = collect(echo, 'joint_commands', 20, after=line)
    for cmd in commands:
        np.testing.assert_allclose(cmd['position'], np.minimum(1.5 * SETPOINT, UPPER))
    diag, _ = collect(echo, '/diagnostics', 1,
                      lambda r: int(r['values'].get('refused states', 0)) > 0)
    assert int(diag[0]['values']['refused setpoints']) > 0
    assert ctl.popen.poll() is None


@pytest.mark.parametrize(('param', 'match'), [
    ('law:=foo', "law 'foo' is not one of pd, pid, fpid, smc"),
    ('kp:=-1.0', r'kp\[0\] = -1.0 must be a finite number >= 0'),
])
def test_invalid_startup_parameter_fails_with_the_reason(procs: ProcessGroup, param: str,
                                                         match: str) -> None:
    ctl = start_controller(procs, param)
    ctl.wait_for(rf'FATAL.*invalid controller parameters: {match}')
    assert ctl.wait() != 0


CONFIG = Path(__file__).resolve().parent.parent / 'src/worm_control/config/controller.yaml'


@contextmanager
def in_process(ros_env: dict[str, str], monkeypatch: pytest.MonkeyPatch,
               *ros_args: str) -> Iterator[Any]:
    """A ControllerNode in this process (the test's own domain), destroyed afterwards."""
    for key in ('ROS_DOMAIN_ID', 'ROS_AUTOMATIC_DISCOVERY_RANGE', 'CYCLONEDDS_URI'):
        monkeypatch.setenv(key, ros_env[key])
    from worm_common import ros
    from worm_control.controller_node import ControllerNode
    ros.init(args=['controller', '--ros-args', *ros_args])
    made = None
    try:
        made = ControllerNode()
        yield made
    finally:
        if made is not None:
            made.destroy_node()
        ros.try_shutdown()


@pytest.fixture
def node(ros_env: dict[str, str], monkeypatch: pytest.MonkeyPatch) -> Iterator[Any]:
    """An in-process ControllerNode started with law pid."""
    with in_process(ros_env, monkeypatch, '-p', 'law:=pid') as made:
        yield made


def test_params_file_holds_the_node_defaults(ros_env: dict[str, str],
                                             monkeypatch: pytest.MonkeyPatch) -> None:
    from worm_control.controller_params import PARAMETERS
    from worm_control.experiment import HARDWARE_GAINS
    defaults = {s.name: s.default for s in PARAMETERS if not s.read_only}
    for gains in HARDWARE_GAINS.values():  # thesis §6 hardware gains
        assert {k: defaults[k] for k in gains} == gains
    values = yaml.safe_load(CONFIG.read_text())['/**/controller']['ros__parameters']
    assert values == defaults
    with in_process(ros_env, monkeypatch, '-r', '__ns:=/worm', '--params-file', str(CONFIG),
                    '-p', 'kd:=0.02') as made:
        assert made.config.kp == (0.7,) * 5 and made.config.kd == (0.02,) * 5
        assert (made.config.law, made.config.mode, made.config.period) == ('pd', 'servo', 0.02)


@pytest.mark.parametrize(('name', 'value', 'match'), [
    ('law', 'foo', "law 'foo' is not one of pd, pid, fpid, smc"),
    ('mode', 'velocity', "mode 'velocity' is not one of torque, servo"),
    ('kp', -0.5, r'kp\[0\] = -0.5 must be a finite number >= 0'),
    ('ki', [1.0, 2.0, 3.0], r'ki has 3 values for 5 joints'),
    ('output_limit', [0.2, 0.2, -0.1, 0.2, 0.2], r'output_limit\[2\] = -0.1 must be'),
    ('stale_timeout', 0.0, 'stale_timeout 0.0 must be a finite number > 0'),
    ('rate', 0.0, 'out of range'),
    ('joint_names', ['a', 'b', 'c', 'd', 'e'], 'read-only'),
])
def test_invalid_parameter_update_is_rejected_and_config_kept(node: Any, name: str, value: Any,
                                                              match: str) -> None:
    from worm_common import ros
    before = node.config
    result = node.set_parameters([ros.Parameter(name, value=value)])[0]
    assert not result.successful
    assert re.search(match, result.reason), result.reason
    assert node.config == before and node.get_parameter(name).value != value


def test_valid_parameter_update_rebuilds_the_law(node: Any) -> None:
    from worm_common import ros
    assert node.config.law == 'pid'
    results = node.set_parameters([ros.Parameter('law', value='fpid'),
                                   ros.Parameter('kp', value=[0.1, 0.2, 0.3, 0.4, 0.5]),
                                   ros.Parameter('output_limit', value=0.25),
                                   ros.Parameter('rate', value=100.0)])
    assert all(r.successful for r in results)
    config = node.config
    assert (config.law, config.kp, config.output_limit) == (
        'fpid', (0.1, 0.2, 0.3, 0.4, 0.5), (0.25,) * 5)
    assert config.period == pytest.approx(0.01)
    assert node.set_parameters([ros.Parameter('output_limit', value=0.0)])[0].successful
    assert node.config.output_limit == ()
