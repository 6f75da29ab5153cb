"""
Replaying a bag's commands in the twin: worm_sim's TwinCore in mode sim, stepped with explicit dt.

The robot is reset to the measured joint angles at the window start and settles there for
``settle`` seconds, so bag time = sim time + (start − settle). Each recorded command is given
to the core, with its stamp, before the first physics step that begins at or after the stamp
(the last command before the window is given first); the joint angles and the head's forward
displacement are recorded after every step.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np

from worm_analysis.calibrate_data import CalibrationData
from worm_sim.config import TwinConfig
from worm_sim.twin import TwinCore
from worm_sim.world import PhysicsConfig


__all__ = ['Replay', 'ReplaySettings', 'TwinParams', 'replay']


@dataclass(frozen=True)
class TwinParams:
    """What the fit adjusts, named as the twin node's parameters (``surface`` as a μ)."""

    servo_time_constant: float = TwinConfig.servo_time_constant
    servo_delay: float = TwinConfig.servo_delay
    #: 0 for the rated speed.
    servo_max_speed: float = TwinConfig.servo_max_speed
    surface: float = 0.5


@dataclass(frozen=True)
class ReplaySettings:
    """Physics of the replay: a low rate keeps a fit cheap (docs/bags.md, Calibration)."""

    physics_rate: float = 250.0
    solver_iterations: int = 100
    #: Converged, not the twin node's real-time 1e-4: a loose residual makes friction sticky,
    #: and the fit of μ from odometry then loses its hold (docs/sim.md, convergence study).
    solver_residual_threshold: float = PhysicsConfig.solver_residual_threshold
    settle: float = 0.3
    seed: int = 0

    def config(self, params: TwinParams) -> TwinConfig:
        """The twin configuration of one replay."""
        return TwinConfig(physics_rate=self.physics_rate, solver_iterations=self.solver_iterations,
                          solver_residual_threshold=self.solver_residual_threshold,
                          surface=params.surface, servo_time_constant=params.servo_time_constant,
                          servo_delay=params.servo_delay, servo_max_speed=params.servo_max_speed,
                          seed=self.seed)


@dataclass(frozen=True)
class Replay:
    """The twin's joints [rad] and head forward displacement [m] at bag times ``t``."""

    t: np.ndarray
    positions: np.ndarray
    forward: np.ndarray

    def joints_at(self, t: np.ndarray) -> np.ndarray:
        """Joint angles interpolated at bag times ``t`` (rows), one column per joint."""
        return np.column_stack([np.interp(t, self.t, self.positions[:, j])
                                for j in range(self.positions.shape[1])])

    def peak_speed(self) -> float:
        """Largest joint speed of the replay [rad/s]."""
        return float(np.max(np.abs(np.diff(self.positions, axis=0)))
                     / np.min(np.diff(self.t)))


def _initial_pose(data: CalibrationData) -> np.ndarray:
    q = np.empty(len(data.names))
    for j in range(q.size):
        ok = np.isfinite(data.states[:, j])
        q[j] = np.interp(data.start, data.state_t[ok], data.states[ok, j])
    return q


def replay(data: CalibrationData, params: TwinParams,
           settings: ReplaySettings = ReplaySettings()) -> Replay:
    """Run the window's commands through the twin with ``params``; deterministic."""
    offset = data.start - settings.settle
    dt = 1.0 / settings.physics_rate
    n_steps = int(math.ceil((data.end - offset) / dt)) + 1
    k = max(int(np.searchsorted(data.command_t, data.start, side='right')) - 1, 0)
    t = np.empty(n_steps)
    q = np.empty((n_steps, len(data.names)))
    x = np.empty(n_steps)
    with TwinCore(settings.config(params)) as core:
        core.reset(_initial_pose(data).tolist())
        if data.command_t[k] <= data.start:  # the setpoint the window starts with
            core.command(positions=data.commands[k], stamp=data.command_t[k] - offset)
            k += 1
        for i in range(n_steps):
            now = core.time + offset
            while k < data.command_t.size and data.command_t[k] <= now + 1e-9:
                core.command(positions=data.commands[k], stamp=data.command_t[k] - offset)
                k += 1
            out = core.advance(dt)
            t[i] = out.stamp + offset
            q[i] = out.joints.position
            x[i] = out.odometry.position[0]
    return Replay(t, q, x - np.interp(data.start, t, x))
