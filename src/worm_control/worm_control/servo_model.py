"""
A model of the LX-16A's own position loop, for servo-mode studies.

The servo is taken as a first-order lag toward its (quantised) target with time constant T,
rate-limited at the rated speed, with positions read back quantised: ``θ̇ = clip((θ_cmd − θ)/T,
±ω_max)``, integrated exactly per step (lag, then the rate limit on the step's change). The
position grid is the servo's resolution (0.24°) around the joint's zero; T is not a rated figure
of the LX-16A and is a parameter (default 0.05 s, an assumption, not a measurement).
"""

from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np

from worm_control.errors import ConfigError, InputError
from worm_control.laws.base import check_dt
from worm_description.robot import RAD_PER_UNIT, RobotParameters


__all__ = ['ServoModel', 'ServoModelParameters']


@dataclass(frozen=True)
class ServoModelParameters:
    """Lag time constant T [s], rate limit [rad/s] and position resolution [rad]."""

    max_speed: float
    time_constant: float = 0.05
    resolution: float = RAD_PER_UNIT

    def __post_init__(self) -> None:
        for name in ('max_speed', 'time_constant'):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ConfigError(f'servo {name} {v} must be finite and > 0')
        if not (math.isfinite(self.resolution) and self.resolution >= 0):
            raise ConfigError(f'servo resolution {self.resolution} must be finite and >= 0')

    @classmethod
    def from_robot(cls, robot: RobotParameters,
                   time_constant: float = 0.05) -> ServoModelParameters:
        """Rated speed of ``robot.servo`` and the 0.24° grid."""
        return cls(robot.servo.max_speed, time_constant, RAD_PER_UNIT)

    def quantise(self, x: np.ndarray) -> np.ndarray:
        """Round to the position grid (identity when the resolution is 0)."""
        if self.resolution == 0:
            return np.asarray(x, float)
        return np.round(np.asarray(x, float) / self.resolution) * self.resolution


class ServoModel:
    """N servos following position targets."""

    def __init__(self, params: ServoModelParameters, q0: np.ndarray) -> None:
        self.params = params
        self.q = np.asarray(q0, float).copy()
        self.qd = np.zeros_like(self.q)

    def measured(self) -> np.ndarray:
        """Position read back from the servos (quantised)."""
        return self.params.quantise(self.q)

    def step(self, target: np.ndarray, dt: float) -> None:
        """Advance by ``dt`` toward ``target`` (quantised as the servo receives whole units)."""
        dt = check_dt(dt)
        target = np.asarray(target, float)
        if target.shape != self.q.shape or not np.all(np.isfinite(target)):
            raise InputError(f'servo target must be {self.q.size} finite values, got {target!r}')
        goal = self.params.quantise(target)
        lagged = goal + (self.q - goal) * math.exp(-dt / self.params.time_constant)
        move = np.clip(lagged - self.q, -self.params.max_speed * dt, self.params.max_speed * dt)
        self.qd = move / dt
        self.q = self.q + move
