"""The servo latency and speed limit that ``worm bag calibrate`` fits, in core and parameters."""

import math

import numpy as np
import pytest

from worm_sim.config import TwinConfig
from worm_sim.errors import SimConfigError
from worm_sim.twin import TwinCore
from worm_sim.twin_params import config_from, PARAMETERS


#: A cheap solver, converged (residual 1e-7) so that a held joint stays within 1e-4 rad.
FAST = {'physics_rate': 500.0, 'solver_iterations': 50, 'solver_residual_threshold': 1e-7}
SMALL = 0.05  # rad: the τ = 20 ms response stays below the rated speed


def _response(cfg: TwinConfig, step: float = SMALL, duration: float = 0.3
              ) -> tuple[np.ndarray, np.ndarray]:
    """joint_2 after a step command of ``step`` [rad] at t = 0, sampled every physics step."""
    with TwinCore(cfg) as core:
        core.command(positions=[0.0, step, 0.0, 0.0, 0.0], stamp=0.0)
        dt = 1.0 / cfg.physics_rate
        rows = [(core.advance(dt).stamp, core.world.joint_positions()[1])
                for _ in range(int(duration / dt))]
    t, q = np.array(rows).T
    return t, q


def _t63(t: np.ndarray, q: np.ndarray) -> float:
    return float(np.interp(0.632 * SMALL, q, t))


def test_servo_delay_shifts_the_step_response_by_the_delay() -> None:
    t, q0 = _response(TwinConfig(**FAST))
    _, q1 = _response(TwinConfig(servo_delay=0.04, **FAST))
    assert np.all(np.abs(q1[t < 0.04 - 1e-9]) < 1e-4), 'nothing moves before the delay'
    assert _t63(t, q1) - _t63(t, q0) == pytest.approx(0.04, abs=0.003)


def test_delayed_commands_are_interpolated_between_stamps() -> None:
    cfg = TwinConfig(servo_delay=0.1, servo_time_constant=0.005, **FAST)
    with TwinCore(cfg) as core:
        core.command(positions=[0.0] * 5, stamp=0.0)
        core.advance(0.1)
        core.command(positions=[0.0, 0.2, 0.0, 0.0, 0.0], stamp=0.1)
        core.advance(0.05)  # t = 0.15 s: the setpoint is the stream at 0.05 s, halfway
        assert core.world.joint_positions()[1] == pytest.approx(0.1, abs=0.015)
        core.advance(0.1)  # past the latest command: held
        assert core.world.joint_positions()[1] == pytest.approx(0.2, abs=0.005)


def test_zero_delay_behaves_as_before() -> None:
    t, q0 = _response(TwinConfig(**FAST))
    assert _t63(t, q0) == pytest.approx(0.02, abs=0.003)  # τ = 20 ms, applied at once


def test_servo_max_speed_limits_the_joint_speed() -> None:
    t, q = _response(TwinConfig(servo_max_speed=1.0, **FAST), step=0.3)
    speed = np.max(np.abs(np.diff(q) / np.diff(t)))
    assert speed == pytest.approx(1.0, rel=0.05)
    t, q = _response(TwinConfig(**FAST), step=0.3)
    assert np.max(np.abs(np.diff(q) / np.diff(t))) > 3.0  # rated 5.51 rad/s, τ-limited here


def test_bad_delay_and_speed_are_refused() -> None:
    with pytest.raises(SimConfigError, match='servo_delay -0.01 must be in 0..1 s'):
        TwinConfig(servo_delay=-0.01)
    with pytest.raises(SimConfigError, match='servo_delay nan'):
        TwinConfig(servo_delay=math.nan)
    with pytest.raises(SimConfigError, match='servo max_speed -1.0 must be >= 0'):
        TwinConfig(servo_max_speed=-1.0)


def test_the_node_parameters_reach_the_core() -> None:
    names = [p.name for p in PARAMETERS]
    assert {'servo_delay', 'servo_max_speed'} <= set(names)
    config = config_from({'servo_delay': 0.03, 'servo_max_speed': 2.5})
    assert config.servo_delay == 0.03
    assert config.servo.max_speed == 2.5
