"""
PID law (thesis eq. 5.8–5.18) with anti-windup and derivative on measurement.

u = K_p e + K_i ∫e dt + K_d (θ̇_d − θ̇). The integral is a right-endpoint sum (I ← I + e dt). The
derivative acts on the measured velocity and the setpoint's own velocity, never on a difference
of the error, so a step of θ_d gives no derivative kick. Anti-windup: the integral term is
clamped to ±``integral_limit`` and, while the output limit cuts the command, the integral does
not grow in the direction that drives the output further into the limit (conditional
integration).
"""

from __future__ import annotations

import numpy as np

from worm_control.laws.base import Gain, IntegratingLaw, LawInput, LawOutput


__all__ = ['PID']


class PID(IntegratingLaw):
    """Proportional-integral-derivative law with per-joint or scalar gains."""

    name = 'pid'
    components = ('p', 'i', 'd')

    def __init__(self, n: int, kp: Gain, ki: Gain, kd: Gain, output_limit: Gain | None = None,
                 integral_limit: Gain | None = None) -> None:
        super().__init__(n, kp, ki, kd, output_limit, integral_limit)
        self.integral = np.zeros(n)

    def reset(self) -> None:
        """Zero the integral."""
        self.integral = np.zeros(self.n)

    def _next(self, x: LawInput, dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(p, d, integral after this sample) with clamping and conditional integration."""
        e = x.error
        p = self.kp * e
        d = self.kd * x.error_rate
        grown = self.integral + e * dt
        if self.integral_limit is not None:
            bound = np.where(self.ki > 0, self.integral_limit / np.where(self.ki > 0, self.ki, 1),
                             np.inf)
            grown = np.clip(grown, -bound, bound)
        if self.limit is not None:
            trial = p + d + self.ki * grown
            freeze = (np.abs(trial) > self.limit) & (e * trial > 0)
            grown = np.where(freeze, np.broadcast_to(self.integral, grown.shape), grown)
        return p, d, grown

    def output(self, x: LawInput, dt: float) -> LawOutput:
        """U = K_p e + K_i I + K_d ė with I including this sample (unless windup froze it)."""
        p, d, integral = self._next(x, dt)
        i = self.ki * integral
        return self._finish({'p': p, 'i': i, 'd': d}, p + i + d)

    def commit(self, x: LawInput, dt: float) -> None:
        """Accumulate the integral."""
        self.integral = self._next(x, dt)[2]
