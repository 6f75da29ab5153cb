from dataclasses import replace
import math

import numpy as np
import pytest

from worm_sim.config import TwinConfig, TwinMode
from worm_sim.errors import CommandError, ModeError, SimConfigError
from worm_sim.scene import Scene, wall
from worm_sim.twin import TwinCore


FAST = {'physics_rate': 500.0, 'solver_iterations': 50}


def test_sim_mode_commands_move_the_joints_and_report_state() -> None:
    with TwinCore(TwinConfig(**FAST)) as core:
        core.command(positions=[0.0, 0.4, -0.4, -0.4, 0.4])
        out = core.advance(0.5)
        assert out.stamp == pytest.approx(0.5)
        assert out.joints.position == pytest.approx((0.0, 0.4, -0.4, -0.4, 0.4), abs=0.01)
        assert out.joints.name == ('joint_1', 'joint_2', 'joint_3', 'joint_4', 'joint_5')
        assert out.odometry.orientation == pytest.approx((0, 0, 0, 1), abs=0.01)
        assert not out.contacts.touching[3], 'link_4 is the top of the hump in pose A'


def test_sim_mode_reads_range_at_the_sensor_rate() -> None:
    cfg = TwinConfig(scene=Scene((wall('w', 0.4),)), **FAST)
    with TwinCore(cfg) as core:
        readings = [core.advance(0.01).range for _ in range(20)]
    got = [r for r in readings if r is not None]
    assert len(got) == 5  # 20 Hz over 0.2 s: at the first step, then every 50 ms
    assert got[-1].range == pytest.approx(0.4, abs=2e-3)


def test_torque_mode_moves_a_joint() -> None:
    with TwinCore(TwinConfig(control='torque', **FAST)) as core:
        core.command(efforts=[0, 0, 0, 0, 0.5])
        assert core.advance(0.1).joints.position[4] > 0.05
        with pytest.raises(CommandError, match='needs efforts'):
            core.command(positions=[0] * 5)


def test_shadow_mode_follows_given_joint_states() -> None:
    with TwinCore(TwinConfig(mode='shadow', **FAST)) as core:
        for k in range(50):
            t = 0.02 * k
            core.follow([0.3 * math.sin(t)] * 5, [0.3 * math.cos(t)] * 5, stamp=t)
            out = core.advance(0.02)
        expected = 0.3 * math.sin(1.0)
        assert out.joints.position == pytest.approx([expected] * 5, abs=0.01)
        with pytest.raises(ModeError, match='follow'):
            core.command(positions=[0] * 5)


def test_twin_mode_computes_divergence_and_warns() -> None:
    cfg = TwinConfig(mode='twin', divergence_threshold=0.02, divergence_window=1.0, **FAST)
    with TwinCore(cfg) as core:
        core.command(positions=[0.2] * 5)
        for _ in range(40):
            core.advance(0.02)
            report = core.measure([0.2] * 5)
        assert report.level.name == 'OK'
        assert report.rms_all < 0.02
        core.command(positions=[0.0] * 5)  # the hardware does not follow
        for _ in range(40):
            core.advance(0.02)
            report = core.measure([0.2] * 5)
        assert report.level.name == 'WARN'
        assert report.max_abs == pytest.approx([0.2] * 5, abs=0.01)
        assert core.advance(0.02).divergence is report
        with pytest.raises(ModeError, match='for mode shadow, not twin'):
            core.follow([0] * 5)


def test_commands_of_wrong_length_are_refused() -> None:
    with TwinCore(TwinConfig(**FAST)) as core:
        with pytest.raises(CommandError, match='needs 5 finite values'):
            core.command(positions=[0.0, 1.0])
        with pytest.raises(CommandError, match='nan'):
            core.command(positions=[0, 0, 0, 0, math.nan])
        with pytest.raises(CommandError, match='dt 0'):
            core.advance(0.0)


def test_config_refuses_bad_values_with_reason() -> None:
    with pytest.raises(SimConfigError, match="mode 'dance'"):
        TwinConfig(mode='dance')
    with pytest.raises(SimConfigError, match='unknown surface'):
        TwinConfig(surface='ice')
    with pytest.raises(SimConfigError, match='torque is not available in mode shadow'):
        TwinConfig(mode='shadow', control='torque')
    with pytest.raises(SimConfigError, match='divergence_window'):
        TwinConfig(divergence_window=-1)
    with pytest.raises(SimConfigError, match='physics rate'):
        TwinConfig(physics_rate=5)


def test_config_from_mapping_reads_scene_yaml_and_sensor_keys() -> None:
    cfg = TwinConfig.from_mapping({'mode': 'twin', 'surface': 0.7, 'sensor.ray_count': 8,
                                   'scene': 'walls: [{x: 0.5}]'})
    assert cfg.mode is TwinMode.TWIN and cfg.sensor.ray_count == 8
    assert cfg.scene.obstacles[0].position[0] == pytest.approx(0.51)
    with pytest.raises(SimConfigError, match='unknown twin parameter'):
        TwinConfig.from_mapping({'colour': 'red'})
    np.testing.assert_equal(cfg.surface, 0.7)


def test_a_stamped_command_acts_from_its_step_not_from_the_start_of_the_advance() -> None:
    cfg = TwinConfig(physics_rate=500.0, solver_iterations=50)
    with TwinCore(cfg) as early, TwinCore(cfg) as late:
        q = [0.0, 0.3, 0.0, 0.0, 0.0]
        early.command(positions=q)                 # no stamp: from the next step on
        late.command(positions=q, stamp=0.010)     # arrives 10 ms into a 20 ms advance
        early.advance(0.02)
        late.advance(0.02)
        moved_early = early.world.joint_positions()[1]
        moved_late = late.world.joint_positions()[1]
        assert 0.0 < moved_late < moved_early
        late.advance(0.01)                         # 10 ms on: where the unstamped one was
        assert late.world.joint_positions()[1] == pytest.approx(moved_early, abs=2e-3)


def test_reconfigure_retunes_the_divergence_and_keeps_the_samples() -> None:
    cfg = TwinConfig(mode='twin', divergence_threshold=0.5, divergence_window=1.0, **FAST)
    with TwinCore(cfg) as core:
        for _ in range(10):
            core.advance(0.02)
            report = core.measure([0.1] * 5)
        assert report.level.name == 'OK'
        core.reconfigure(replace(cfg, divergence_threshold=0.05, divergence_window=3.0,
                                 shadow_time_constant=0.01))
        assert core.config.divergence_window == 3.0
        assert (core.divergence.window, core.divergence.threshold) == (3.0, 0.05)
        report = core.divergence.report()
        assert report.samples == 10 and report.level.name == 'WARN'


def test_reconfigure_refuses_a_world_shaping_change_and_keeps_the_config() -> None:
    cfg = TwinConfig(mode='twin', **FAST)
    with TwinCore(cfg) as core:
        with pytest.raises(SimConfigError,
                           match='surface, physics_rate cannot change while the twin runs'):
            core.reconfigure(replace(cfg, physics_rate=1000.0, surface='paper',
                                     divergence_window=5.0))
        assert core.config is cfg and core.divergence.window == cfg.divergence_window


def test_each_divergence_report_comes_out_of_one_advance_only() -> None:
    with TwinCore(TwinConfig(mode='twin', **FAST)) as core:
        assert core.advance(0.02).divergence is None
        report = core.measure([0.0] * 5)
        assert core.advance(0.02).divergence is report
        assert core.advance(0.02).divergence is None        # published once
        core.reset()
        assert core.advance(0.02).divergence is None


def test_hardware_state_is_compared_in_twin_and_followed_in_shadow() -> None:
    with TwinCore(TwinConfig(mode='twin', **FAST)) as twin:
        twin.hardware_state([0.1] * 5, [9.0] * 5)          # velocities: not compared
        assert twin.divergence.report().samples == 1
    with TwinCore(TwinConfig(mode='shadow', **FAST)) as shadow:
        shadow.hardware_state([0.0, 0.3, 0.0, 0.0, 0.0])
        for _ in range(25):
            shadow.advance(0.02)
        assert shadow.world.joint_positions()[1] == pytest.approx(0.3, abs=0.01)
    with TwinCore(TwinConfig(**FAST)) as sim, pytest.raises(ModeError, match='not sim'):
        sim.hardware_state([0.0] * 5)
