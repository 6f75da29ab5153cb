"""
``worm bag calibrate`` on "hardware" bags made by the twin with planted parameters.

The hardware is TwinCore (mode sim) with a planted servo time constant, latency, speed limit and
ground μ, playing one gait cycle of worm_gait's plan; its joint states are quantised to the
LX-16A's 0.24° and written, with the stamped commands, by plain rosbags.
"""

import argparse
from pathlib import Path

import numpy as np
import pytest
from rosbags.rosbag2 import StoragePlugin, Writer
import yaml

from worm_analysis.calibrate import calibrate, FitOptions
from worm_analysis.calibrate_data import load_calibration_data, WindowOptions
from worm_analysis.calibrate_report import params_yaml, to_markdown
from worm_analysis.calibrate_sim import ReplaySettings
from worm_analysis.errors import JointMismatchError, NotEnoughDataError
from worm_bag.errors import BagReadError, MissingTopicError
from worm_bag.verbs import bag as bag_verb
from worm_dds.typestore import typestore
from worm_description.robot import default_robot, RAD_PER_UNIT
from worm_gait.cycle import plan_cycle
from worm_sim.config import TwinConfig
from worm_sim.twin import TwinCore
from worm_sim.twin_params import config_from


T0 = 1_700_000_000.0
#: The twin's physics in these tests (the node's 1 kHz / 200 costs twice as much).
TWIN = ReplaySettings(500.0, 100)
FAST = FitOptions(twin=TWIN)
SERVO = {'servo_time_constant': 0.045, 'servo_delay': 0.03}


def hardware_run(planted: dict, *, surface: float | str = 'wood', hold: float = 0.5,
                 phase_time: float = 0.6, command_rate: float = 50.0, state_rate: float = 100.0,
                 names: tuple[str, ...] | None = None) -> list[tuple]:
    """(topic, type, time, message) of one gait cycle played by the planted twin."""
    traj = plan_cycle(0.02, phase_time).trajectory
    cfg = TwinConfig(physics_rate=TWIN.physics_rate, solver_iterations=TWIN.solver_iterations,
                     solver_residual_threshold=TWIN.solver_residual_threshold,
                     surface=surface, **planted)
    ty = typestore().types
    names = list(names or default_robot().joint_names)

    def header(t):
        sec = int(T0 + t)
        return ty['std_msgs/msg/Header'](
            ty['builtin_interfaces/msg/Time'](sec, int(round((T0 + t - sec) * 1e9))), '')

    def joints(t, q):
        return ty['sensor_msgs/msg/JointState'](header(t), names, np.asarray(q, float),
                                                 np.zeros(0), np.zeros(0))

    def odom(t, p, o):
        vec = ty['geometry_msgs/msg/Vector3'](0.0, 0.0, 0.0)
        pose = ty['geometry_msgs/msg/Pose'](ty['geometry_msgs/msg/Point'](*p),
                                            ty['geometry_msgs/msg/Quaternion'](*o))
        return ty['nav_msgs/msg/Odometry'](
            header(t), 'base_link', ty['geometry_msgs/msg/PoseWithCovariance'](pose, np.zeros(36)),
            ty['geometry_msgs/msg/TwistWithCovariance'](ty['geometry_msgs/msg/Twist'](vec, vec),
                                                        np.zeros(36)))

    out, dt, next_cmd = [], 1.0 / cfg.physics_rate, 0.0
    every = int(round(cfg.physics_rate / state_rate))
    with TwinCore(cfg) as core:
        for k in range(int(round((2 * hold + traj.duration) * cfg.physics_rate))):
            if k * dt + 1e-9 >= next_cmd:
                q = traj.sample(min(max(next_cmd - hold, 0.0), traj.duration))[0]
                core.command(positions=q, stamp=next_cmd)
                out.append(('/worm/joint_commands', 'sensor_msgs/msg/JointState', next_cmd,
                            joints(next_cmd, q)))
                next_cmd += 1.0 / command_rate
            s = core.advance(dt)
            if (k + 1) % every == 0:
                q = np.round(np.array(s.joints.position) / RAD_PER_UNIT) * RAD_PER_UNIT
                out.append(('/worm/joint_states', 'sensor_msgs/msg/JointState', s.stamp,
                            joints(s.stamp, q)))
                out.append(('/worm/odom', 'nav_msgs/msg/Odometry', s.stamp,
                            odom(s.stamp, s.odometry.position, s.odometry.orientation)))
    return out


def write_bag(path: Path, msgs: list[tuple], drop: tuple[str, ...] = ()) -> str:
    """Write with rosbags' own Writer, receive time = stamp."""
    store = typestore()
    with Writer(path, version=9, storage_plugin=StoragePlugin.SQLITE3) as writer:
        conns = {}
        for topic, msgtype, t, msg in sorted(msgs, key=lambda m: m[2]):
            if topic in drop:
                continue
            if topic not in conns:
                conns[topic] = writer.add_connection(topic, msgtype, typestore=store)
            writer.write(conns[topic], int((T0 + t) * 1e9), store.serialize_cdr(msg, msgtype))
    return str(path)


@pytest.fixture(scope='module')
def servo_bag(tmp_path_factory) -> str:
    """Planted τ = 45 ms, L = 30 ms and a 2 rad/s speed limit (reached), no odometry."""
    msgs = hardware_run({**SERVO, 'servo_max_speed': 2.0})
    return write_bag(tmp_path_factory.mktemp('cal') / 'servo', msgs, drop=('/worm/odom',))


@pytest.fixture(scope='module')
def servo_fit(servo_bag):
    """One calibration of the servo bag, shared by the tests that read it."""
    return calibrate(load_calibration_data(servo_bag), FAST)


def test_calibrate_recovers_planted_servo_response_and_speed_limit(servo_fit):
    assert servo_fit.success, servo_fit.reason
    p = servo_fit.params
    assert p.servo_time_constant == pytest.approx(0.045, rel=0.15)
    assert p.servo_delay == pytest.approx(0.03, rel=0.15)
    assert p.servo_max_speed == pytest.approx(2.0, rel=0.1)
    assert all(f.identified for f in servo_fit.fits[:3])


def test_calibration_removes_the_divergence_and_the_lag(servo_fit):
    before, after = servo_fit.rows[0][1], servo_fit.rows[1][1]
    assert before.rms_total > 0.02 and after.rms_total < 0.2 * before.rms_total
    assert abs(after.lag.lag) < 0.005 < before.lag.lag  # the default twin led the hardware
    twin_before, twin_after = servo_fit.rows[2][1], servo_fit.rows[3][1]
    assert twin_after.rms_total < 0.2 * twin_before.rms_total  # and so at the twin's rate
    table = to_markdown(servo_fit)
    assert '| servo_delay | 0 ms |' in table and '| after (250 Hz) |' in table


def test_friction_is_not_fitted_without_odometry(servo_fit):
    surface = servo_fit.fits[-1]
    assert not servo_fit.friction_fitted and not surface.identified
    assert 'no odometry' in surface.note
    values = yaml.safe_load(params_yaml(servo_fit))['/**/twin']['ros__parameters']
    assert set(values) == {'servo_time_constant', 'servo_delay', 'servo_max_speed'}


def test_params_file_is_read_by_the_twin_node_parameter_table(servo_fit):
    text = params_yaml(servo_fit)
    assert text.startswith('# worm bag calibrate')
    config = config_from(yaml.safe_load(text)['/**/twin']['ros__parameters'])
    assert config.servo_time_constant == pytest.approx(servo_fit.params.servo_time_constant,
                                                       abs=1e-5)
    assert config.servo.max_speed == pytest.approx(2.0, rel=0.1)


def _cli(bag: str, out: Path, *extra: str) -> int:
    parser = argparse.ArgumentParser()
    bag_verb.register(parser.add_subparsers())
    args = parser.parse_args(['bag', 'calibrate', bag, '--out', str(out), '--twin-rate',
                              str(TWIN.physics_rate), '--twin-iterations',
                              str(TWIN.solver_iterations), *extra])
    return int(args.func(args))


def test_cli_fits_friction_from_odometry_and_leaves_an_unreached_limit_rated(tmp_path, capsys):
    bag = write_bag(tmp_path / 'mu', hardware_run(SERVO, surface=0.3))
    out = tmp_path / 'params.yaml'
    assert _cli(bag, out) == 0
    values = yaml.safe_load(out.read_text())['/**/twin']['ros__parameters']
    assert values['servo_time_constant'] == pytest.approx(0.045, rel=0.15)
    assert values['servo_delay'] == pytest.approx(0.03, rel=0.15)
    assert values['surface'] == pytest.approx(0.3, rel=0.15)
    assert values['servo_max_speed'] == 0.0  # the motion never reached the rated speed
    report = capsys.readouterr()
    assert '| servo_max_speed |' in report.out and 'written as 0 (rated)' in report.out
    assert f'wrote {out}' in report.err


def test_cli_writes_nothing_when_the_fit_does_not_converge(servo_bag, tmp_path, capsys):
    out = tmp_path / 'params.yaml'
    assert _cli(servo_bag, out, '--max-evaluations', '2', '--duration', '1.0') == 1
    assert not out.exists()
    assert 'not written' in capsys.readouterr().err


@pytest.fixture(scope='module')
def short_msgs() -> list[tuple]:
    """A run cut to its first 0.3 s: the commands have not moved yet."""
    return [m for m in hardware_run(SERVO, hold=0.3, phase_time=0.6) if m[2] < 0.3]


def test_missing_command_topic_lists_what_the_bag_has(servo_bag, tmp_path):
    with pytest.raises(MissingTopicError, match=r'/worm/joint_cmd is not in bag .*'
                                                r'/worm/joint_commands \[sensor_msgs'):
        load_calibration_data(servo_bag, WindowOptions(commands='/worm/joint_cmd'))


def test_bag_without_joint_states_is_refused(tmp_path, short_msgs):
    path = write_bag(tmp_path / 'nostates', short_msgs, drop=('/worm/joint_states',))
    with pytest.raises(MissingTopicError, match='/worm/joint_states is not in bag'):
        load_calibration_data(path)


def test_commands_that_never_move_leave_nothing_to_fit(tmp_path, short_msgs):
    path = write_bag(tmp_path / 'still', short_msgs)
    with pytest.raises(NotEnoughDataError, match='the commands never move'):
        load_calibration_data(path)


def test_too_short_a_window_is_refused(servo_bag):
    with pytest.raises(NotEnoughDataError, match=r'has \d+ samples of /worm/joint_states '
                                                 r'\(need 20\)'):
        load_calibration_data(servo_bag, WindowOptions(start=0.5, duration=0.1))
    with pytest.raises(NotEnoughDataError, match='window duration -1.0 s must be > 0'):
        WindowOptions(duration=-1.0)


def test_joints_the_robot_does_not_have_are_refused(tmp_path):
    msgs = hardware_run(SERVO, hold=0.1, phase_time=0.6, names=tuple('abcde'))
    path = write_bag(tmp_path / 'names', [m for m in msgs if m[2] < 0.5])
    with pytest.raises(JointMismatchError, match=r"names joints \['a', 'b'"):
        load_calibration_data(path)


def test_a_bag_that_does_not_exist_is_named(tmp_path):
    with pytest.raises(BagReadError, match='bag .*nowhere does not exist'):
        _cli(str(tmp_path / 'nowhere'), tmp_path / 'params.yaml')
