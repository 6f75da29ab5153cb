"""
Sliding-mode law (thesis eq. 5.25–5.34): s = ė + β e, u = τ_eq + K_s sat(s/ξ).

The equivalent term makes ṡ = 0 on the model: with M(θ) θ̈ + h(θ, θ̇) = τ and
e = θ_d − θ, ṡ = θ̈_d − θ̈ + β ė, so ``τ_eq = M(θ)(θ̈_d + β ė) + h(θ, θ̇)``; the thesis' 5.29 keeps
only h (= B). With it the closed loop is ``M ṡ = −K_s sat(s/ξ)``: s reaches the boundary layer
|s| ≤ ξ in finite time and then decays exponentially, without chattering; ξ = 0 gives sign(s)
(5.30). Without a model (servo mode) τ_eq = 0.
"""

from __future__ import annotations

import math

import numpy as np

from worm_control.dynamics.joint_model import JointModel
from worm_control.errors import ConfigError
from worm_control.laws.base import Law, LawInput, LawOutput, per_joint, sat


__all__ = ['SMC']


class SMC(Law):
    """Sliding-mode law with a boundary layer and an optional model-based equivalent term."""

    name = 'smc'
    components = ('s', 'equivalent', 'switching')

    def __init__(self, n: int, beta: float | tuple[float, ...], ks: float | tuple[float, ...],
                 boundary: float = 0.01, model: JointModel | None = None,
                 output_limit: float | tuple[float, ...] | None = None) -> None:
        super().__init__(n, output_limit)
        self.beta = per_joint(beta, n, 'beta')
        self.ks = per_joint(ks, n, 'ks')
        if not (math.isfinite(boundary) and boundary >= 0):
            raise ConfigError(f'boundary layer xi {boundary} must be finite and >= 0')
        if model is not None and model.n != n:
            raise ConfigError(f'model has {model.n} joints, the law {n}')
        self.boundary = float(boundary)
        self.model = model

    def surface(self, x: LawInput) -> np.ndarray:
        """S = ė + β e (eq. 5.26)."""
        return np.asarray(x.error_rate + self.beta * x.error)

    def output(self, x: LawInput, dt: float) -> LawOutput:
        """U = τ_eq + K_s sat(s/ξ) (eq. 5.28, 5.34)."""
        s = self.surface(x)
        switch = self.ks * (np.sign(s) if self.boundary == 0 else sat(s / self.boundary))
        eq = np.zeros_like(s)
        if self.model is not None:
            qdd = np.zeros_like(s) if x.qdd_des is None else np.asarray(x.qdd_des, float)
            accel = qdd + self.beta * x.error_rate
            eq = (np.einsum('...ij,...j->...i', self.model.mass_matrix(x.q), accel)
                  + self.model.bias(x.q, x.qd))
        return self._finish({'s': s, 'equivalent': eq, 'switching': switch}, eq + switch)
