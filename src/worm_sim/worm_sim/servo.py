"""
Servo-like joints for PyBullet: the LX-16A as a first-order position servo, or torque mode.

PyBullet's position motor solves, every step, for a joint velocity
``v* = kp (q_target − q) / dt + kd (v_target − v) + v`` clamped to ``max_velocity``, with the
impulse bounded by ``force · dt``. With ``kd = 1`` and ``kp = dt / τ`` this is a first-order
servo of time constant ``τ`` whatever the physics rate, saturated at the LX-16A's rated speed
and stall torque. Torque mode switches the motors off and applies clamped joint torques each step.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from enum import IntEnum
import math

import numpy as np
import pybullet
from pybullet_utils.bullet_client import BulletClient

from worm_sim.errors import SimConfigError


__all__ = ['ControlMode', 'ServoConfig', 'ServoDriver']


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
    """Applies position or torque commands to a body's joints, one call per command."""

    def __init__(self, client: BulletClient, body: int, joints: Sequence[int], dt: float,
                 max_speed: float, max_torque: float, config: ServoConfig) -> None:
        """Drive ``joints`` of ``body``; ``dt`` is the physics step [s].

        ``max_speed`` is the rated speed, used unless ``config.max_speed`` sets another.
        """
        self._client = client
        self._body = body
        self._joints = list(joints)
        self._n = len(self._joints)
        self._dt = dt
        self._max_speed = config.max_speed or max_speed
        self._max_torque = max_torque
        self._config = config
        self._mode = ControlMode.SERVO
        self._torques = np.zeros(self._n)
        for j in self._joints:
            client.changeDynamics(body, j, jointDamping=config.damping)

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
        kp = self._dt / tau
        for j, q, v in zip(self._joints, targets, vel, strict=True):
            # one call per joint: only setJointMotorControl2 takes the speed limit maxVelocity
            self._client.setJointMotorControl2(
                self._body, j, pybullet.POSITION_CONTROL, targetPosition=float(q),
                targetVelocity=v, positionGain=kp, velocityGain=1.0, force=self._max_torque,
                maxVelocity=speed)

    def command_torques(self, torques: Sequence[float] | np.ndarray) -> None:
        """Torque mode: hold ``torques`` [N·m] (clamped to the stall torque) until changed."""
        if self._mode != ControlMode.TORQUE:
            self._client.setJointMotorControlArray(
                self._body, self._joints, pybullet.VELOCITY_CONTROL, forces=[0.0] * self._n)
            self._mode = ControlMode.TORQUE
        self._torques = np.clip(np.asarray(torques, dtype=float), -self._max_torque,
                                self._max_torque)

    def before_step(self) -> None:
        """Call before every physics step: torque mode re-applies its torques (PyBullet clears)."""
        if self._mode == ControlMode.TORQUE:
            self._client.setJointMotorControlArray(
                self._body, self._joints, pybullet.TORQUE_CONTROL, forces=self._torques.tolist())
