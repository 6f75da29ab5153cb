"""
Servo-like joints for PyBullet: the LX-16A as a first-order position servo, or torque mode.

PyBullet's position motor solves, every step, for a joint velocity
``v* = kp (q_target − q) / dt + kd (v_target − v) + v`` clamped to ``max_velocity``, with the
impulse bounded by ``force · dt``. With ``kd = 1`` and ``kp = dt / τ`` this is a first-order
servo of time constant ``τ`` whatever the physics rate, saturated at the LX-16A's rated speed
and stall torque. Torque mode switches the motors off and applies clamped joint torques each step.
The model asks the world's joint motors (:class:`Motors`, :class:`worm_sim.world.JointMotors`)
and calls no PyBullet function itself.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from enum import IntEnum
import math
from typing import Protocol

import numpy as np

from worm_sim.errors import SimConfigError


__all__ = ['ControlMode', 'Motors', 'ServoConfig', 'ServoDriver']


class Motors(Protocol):
    """The joint motors a servo model drives (the world's, in PyBullet's terms)."""

    def set_damping(self, damping: float) -> None:
        """Viscous damping [N·m·s/rad] of every joint."""

    def hold_positions(self, targets: Sequence[float] | np.ndarray, velocities: Sequence[float],
                       position_gain: float, max_force: float, max_speed: float) -> None:
        """Position motors towards ``targets`` [rad], force and speed bounded."""

    def release(self) -> None:
        """Switch the motors off."""

    def apply_torques(self, torques: Sequence[float]) -> None:
        """Joint torques [N·m] for the next physics step."""


class ControlMode(IntEnum):
    """How joint commands are applied."""

    SERVO = 0
    TORQUE = 1


@dataclass(frozen=True)
class ServoConfig:
    """Sim-only servo settings; speed and torque limits come from ``robot.servo``."""

    #: Time constant τ [s] of the position response (small-signal, below speed saturation).
    time_constant: float = 0.02
    #: Viscous joint damping [N·m·s/rad] (PyBullet ``jointDamping``), 0 for none.
    damping: float = 0.0
    #: Speed limit [rad/s] of the position response; 0 for the rated ``robot.servo.max_speed``.
    max_speed: float = 0.0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.time_constant) and self.time_constant > 0):
            raise SimConfigError(f'servo time_constant {self.time_constant} must be > 0 s')
        if not (math.isfinite(self.damping) and self.damping >= 0):
            raise SimConfigError(f'servo damping {self.damping} must be >= 0')
        if not (math.isfinite(self.max_speed) and self.max_speed >= 0):
            raise SimConfigError(f'servo max_speed {self.max_speed} must be >= 0 rad/s '
                                 '(0: the rated speed)')


class ServoDriver:
    """Applies position or torque commands to the joint motors, one call per command."""

    def __init__(self, motors: Motors, n_joints: int, dt: float, max_speed: float,
                 max_torque: float, config: ServoConfig) -> None:
        """Drive the ``n_joints`` ``motors``; ``dt`` is the physics step [s].

        ``max_speed`` is the rated speed, used unless ``config.max_speed`` sets another.
        """
        self._motors = motors
        self._n = n_joints
        self._dt = dt
        self._max_speed = config.max_speed or max_speed
        self._max_torque = max_torque
        self._config = config
        self._mode = ControlMode.SERVO
        self._torques = np.zeros(self._n)
        motors.set_damping(config.damping)

    @property
    def mode(self) -> ControlMode:
        """The current control mode."""
        return self._mode

    @property
    def max_torque(self) -> float:
        """Torque limit [N·m] of every joint."""
        return self._max_torque

    def command_positions(self, targets: Sequence[float] | np.ndarray,
                          velocities: Sequence[float] | np.ndarray | None = None,
                          time_constant: float | None = None, limit_speed: bool = True) -> None:
        """Servo mode: move towards ``targets`` [rad] with velocity feed-forward ``velocities``."""
        self._mode = ControlMode.SERVO
        tau = time_constant or self._config.time_constant
        vel = [0.0] * self._n if velocities is None else [float(v) for v in velocities]
        speed = self._max_speed if limit_speed else 100.0
        self._motors.hold_positions(targets, vel, self._dt / tau, self._max_torque, speed)

    def command_torques(self, torques: Sequence[float] | np.ndarray) -> None:
        """Torque mode: hold ``torques`` [N·m] (clamped to the stall torque) until changed."""
        if self._mode != ControlMode.TORQUE:
            self._motors.release()
            self._mode = ControlMode.TORQUE
        self._torques = np.clip(np.asarray(torques, dtype=float), -self._max_torque,
                                self._max_torque)

    def before_step(self) -> None:
        """Call before every physics step: torque mode re-applies its torques (PyBullet clears)."""
        if self._mode == ControlMode.TORQUE:
            self._motors.apply_torques(self._torques.tolist())
