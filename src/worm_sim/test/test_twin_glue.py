"""The twin node's glue in process: its parameter table and updates, and its messages."""

from dataclasses import replace
from types import SimpleNamespace

import pytest

from worm_sim.config import ControlKind, RUNTIME_FIELDS, TwinConfig, TwinMode
from worm_sim.divergence import DivergenceMonitor
from worm_sim.errors import CommandError, SimConfigError
from worm_sim.sensor import RadiationType, RangeReading
from worm_sim.twin import JointStateOut, Odometry, TwinOutput
from worm_sim.twin_loop import Pace, TickLoop
from worm_sim.twin_messages import command_vectors, measured_vectors, output_topics, outputs
from worm_sim.twin_params import config_from, PARAMETERS, reconfigure, RUNTIME, startup_line


NAMES = ('joint_1', 'joint_2', 'joint_3', 'joint_4', 'joint_5')


def test_the_table_declares_every_field_once_and_only_the_runtime_ones_writable() -> None:
    names = [p.name for p in PARAMETERS]
    assert len(names) == len(set(names)) == 30
    assert RUNTIME == RUNTIME_FIELDS
    assert {'publish_rate', 'diagnostics_rate', 'max_catch_up'} < RUNTIME
    by_name = {p.name: p for p in PARAMETERS}
    assert by_name['scene'].default == '' and by_name['surface'].dynamic
    assert by_name['sensor.mount_xyz'].default == [0.0, 0.0, 0.0]
    assert by_name['publish_rate'].default == TwinConfig().publish_rate
    assert by_name['mode'].default == 'sim' and by_name['mode'].read_only


def test_config_from_refuses_a_publish_rate_above_the_physics_rate() -> None:
    with pytest.raises(SimConfigError, match='publish_rate 300.0 Hz must not exceed '
                                             'physics_rate 240.0 Hz'):
        config_from({'physics_rate': 240.0, 'publish_rate': 300.0})


def test_config_from_gives_one_config_with_the_node_fields_and_its_robot() -> None:
    config = config_from({'joint_names': ['a', 'b', 'c', 'd', 'e'], 'diagnostics_rate': 4.0})
    assert isinstance(config, TwinConfig) and config.joint_names == ('a', 'b', 'c', 'd', 'e')
    assert config.robot.joint_names == config.joint_names
    assert config.diagnostics_period == 0.25


def test_reconfigure_replaces_the_runtime_values_and_validates_them() -> None:
    config = config_from({'physics_rate': 240.0, 'scene': '{walls: [{x: 0.5}]}'})
    new = reconfigure(config, {'publish_rate': 100.0, 'divergence_window': 4.0})
    assert new == replace(config, publish_rate=100.0, divergence_window=4.0)
    with pytest.raises(SimConfigError, match='publish_rate 300.0 Hz must not exceed'):
        reconfigure(config, {'publish_rate': 300.0})
    with pytest.raises(SimConfigError, match='divergence_threshold -1.0 must be a finite'):
        reconfigure(config, {'divergence_threshold': -1.0})
    with pytest.raises(SimConfigError, match=r'diagnostics_rate 0.0 Hz must be in \(0, 100\]'):
        reconfigure(config, {'diagnostics_rate': 0.0})


def test_reconfigure_refuses_a_read_only_change_and_changes_nothing() -> None:
    config = config_from({})
    with pytest.raises(SimConfigError,
                       match=r'parameter\(s\) mode, sensor.rate are read-only at run time'):
        reconfigure(config, {'mode': 'twin', 'sensor.rate': 5.0, 'divergence_window': 4.0})
    assert config == TwinConfig()


def test_the_startup_line_says_what_runs() -> None:
    config = config_from({'real_time': False, 'surface': 0.35})
    line = startup_line(config, 0.35)
    assert line.startswith('twin up: mode sim, control servo, surface 0.35 (ground mu 0.35), 0 ')
    assert line.endswith('publish 50 Hz, as fast as possible, publishing /clock')


def test_outputs_move_under_twin_where_the_hardware_publishes_its_own() -> None:
    default = TwinConfig()
    assert output_topics(default) == {
        'joints': 'joint_states', 'odom': 'odom', 'range': 'range', 'tf': '/tf'}
    assert output_topics(replace(default, mode=TwinMode.SHADOW)) == {
        'joints': 'twin/joint_states', 'odom': 'odom', 'range': 'range', 'tf': '/tf'}
    assert output_topics(replace(default, mode=TwinMode.TWIN, publish_tf=False,
                                 real_time=False)) == {
        'joints': 'twin/joint_states', 'odom': 'twin/odom', 'range': 'range',
        'clock': '/clock', 'divergence': 'twin/divergence'}


def _msg(names: list[str], **fields: list[float]) -> SimpleNamespace:
    return SimpleNamespace(name=names, position=fields.get('position', []),
                           velocity=fields.get('velocity', []), effort=fields.get('effort', []))


def test_commands_read_the_field_of_the_control_kind() -> None:
    msg = _msg(['b', 'a'], position=[2.0, 1.0], effort=[0.2, 0.1])
    assert command_vectors(msg, ['a', 'b'], ControlKind.SERVO) == ([1.0, 2.0], None)
    assert command_vectors(msg, ['a', 'b'], ControlKind.TORQUE) == (None, [0.1, 0.2])
    with pytest.raises(CommandError, match='joint_commands effort: 2 names but 0 values'):
        command_vectors(_msg(['a', 'b'], position=[1.0, 2.0]), ['a', 'b'], ControlKind.TORQUE)


def test_measurements_read_velocities_only_when_asked_and_sent() -> None:
    msg = _msg(['a', 'b'], position=[1.0, 2.0], velocity=[0.1, float('nan')])
    assert measured_vectors(msg, ['a', 'b'], velocity=False) == ([1.0, 2.0], None)
    with pytest.raises(CommandError, match='joint_states velocity: non-finite'):
        measured_vectors(msg, ['a', 'b'], velocity=True)
    assert measured_vectors(_msg(['a', 'b'], position=[1.0, 2.0]), ['a', 'b'], True) == (
        [1.0, 2.0], None)


def _output(with_range: bool, with_report: bool) -> TwinOutput:
    joints = JointStateOut(NAMES, (0.1,) * 5, (0.0,) * 5, (0.0,) * 5)
    odom = Odometry((0.1, 0.0, 0.02), (0.0, 0.0, 0.0, 1.0), (0.0,) * 3, (0.0,) * 3)
    reading = RangeReading(0.3, 0.26, 0.02, 4.0, RadiationType.ULTRASOUND, (0.3,))
    report = DivergenceMonitor(5, 2.0, 0.05).update(1.0, [0.0] * 5, [0.1] * 5)
    contacts = None     # not published
    return TwinOutput(1.0, joints, odom, contacts, reading if with_range else None,
                      report if with_report else None)


def test_one_tick_builds_the_wanted_outputs_clock_first_all_at_one_stamp() -> None:
    ns = 3_000_000_123
    every = {'clock', 'joints', 'odom', 'tf', 'range', 'divergence'}
    built = list(outputs(NAMES, _output(True, True), ns, 2.0, Pace(), every))
    assert [name for name, _ in built] == ['clock', 'joints', 'odom', 'tf', 'range', 'divergence']
    msgs = dict(built)
    assert (msgs['clock'].clock.sec, msgs['clock'].clock.nanosec) == (3, 123)
    for name in ('joints', 'odom', 'range', 'divergence'):
        assert (msgs[name].header.stamp.sec, msgs[name].header.stamp.nanosec) == (3, 123)
    assert msgs['tf'].transforms[0].header.stamp.nanosec == 123
    assert msgs['divergence'].error == pytest.approx([-0.1] * 5)     # twin − hardware
    assert msgs['divergence'].window == 2.0


def test_one_tick_skips_outputs_not_wanted_or_not_due() -> None:
    built = outputs(NAMES, _output(False, False), 0, 2.0, Pace(),
                    {'joints', 'odom', 'range', 'divergence'})
    assert [name for name, _ in built] == ['joints', 'odom']


def test_the_published_divergence_follows_the_loop_pace_at_every_tick() -> None:
    # 500 Hz physics, 50 Hz ticks, a 1 s window: each tick publishes the loop's pace as it runs,
    # with no diagnostics read (there is none in this test).
    loop = TickLoop(500.0, 50.0, max_catch_up=0.1, window=1.0, wall=lambda: 0.0,
                    cpu=lambda: 0.0)
    every = {'divergence'}

    def tick(now: float) -> bool:           # as TwinNode._tick: steps, publish, done
        steps = loop.steps_due(now)
        (_, msg), = outputs(NAMES, _output(False, True), 0, 2.0, loop.pace, every)
        if steps:
            loop.done(steps, 0.001)
        return bool(msg.keeping_time)

    published = [tick(0.02 * k) for k in range(60)]
    assert all(published) and loop.pace.real_time_factor == pytest.approx(1.0)
    assert tick(2.0)            # a 0.82 s stall: 0.72 s dropped now, published from the next tick
    behind = [tick(2.0 + 0.02 * k) for k in range(1, 60)]
    assert behind[0] is False and loop.pace.dropped == pytest.approx(0.72)
    # Behind for as long as the drop is in the window (1 s), then keeping time again.
    assert behind.index(True) == 50 and all(behind[50:])
