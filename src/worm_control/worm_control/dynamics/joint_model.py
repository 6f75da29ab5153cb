"""The joint-space model that controllers and the experiment use: Lagrange plus damping."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from worm_control.dynamics import lagrange
from worm_control.dynamics.chain import ChainParameters
from worm_control.errors import ModelError


__all__ = ['JointModel']


@dataclass(frozen=True)
class JointModel:
    """
    ``M(q) q̈ + h(q, q̇) = τ`` with ``h = Sᵀ(C (S q̇)² + G) + b q̇`` for the fixed-base chain.

    ``coriolis_on=False`` drops the velocity-product terms (as the thesis' MATLAB study does);
    ``damping`` is the viscous joint friction b [N·m·s/rad], scalar or one per joint.
    """

    chain: ChainParameters
    damping: float | tuple[float, ...] = 0.0
    coriolis_on: bool = True
    gravity_on: bool = True
    base_pitch: float = 0.0
    _b: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        b = np.asarray(self.damping, float)
        if b.ndim == 0:
            b = np.full(self.chain.n, float(b))
        if b.shape != (self.chain.n,) or not np.all(np.isfinite(b)) or np.any(b < 0):
            raise ModelError(f'damping {self.damping} must be finite, >= 0, scalar or one per '
                             f'joint ({self.chain.n})')
        object.__setattr__(self, '_b', b)

    @property
    def n(self) -> int:
        """Number of joints N."""
        return self.chain.n

    def check(self, name: str, x: np.ndarray) -> np.ndarray:
        """Return ``x`` as a float array with last axis N, or raise ModelError naming it."""
        x = np.asarray(x, float)
        if x.shape[-1:] != (self.n,) or not np.all(np.isfinite(x)):
            raise ModelError(f'{name} must be finite with {self.n} values per state, got {x!r}')
        return x

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """M(q), shape (..., N, N)."""
        return lagrange.joint_mass_matrix(self.chain, self.check('q', q), self.base_pitch)

    def bias(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """h(q, q̇): Coriolis/centrifugal (if on), gravity (if on) and damping torques."""
        q, qd = self.check('q', q), self.check('qd', qd)
        rigid = lagrange.joint_inverse_dynamics(
            self.chain, q, qd, np.zeros_like(q), self.base_pitch, self.coriolis_on,
            self.gravity_on)
        return np.asarray(rigid + self._b * qd)

    def inverse(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        """τ = M q̈ + h."""
        m = self.mass_matrix(q)
        tau = np.einsum('...ij,...j->...i', m, self.check('qdd', qdd)) + self.bias(q, qd)
        return np.asarray(tau)

    def forward(self, q: np.ndarray, qd: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """q̈ = M⁻¹ (τ − h)."""
        rhs = self.check('tau', tau) - self.bias(q, qd)
        return np.linalg.solve(self.mass_matrix(q), rhs[..., None])[..., 0]

    def energy(self, q: np.ndarray, qd: np.ndarray) -> float:
        """Total mechanical energy T + V [J] of one state (gravity counted only if on)."""
        s = lagrange.selector(self.n)
        phi = lagrange.to_absolute(self.check('q', q), self.base_pitch)
        t, v = lagrange.energy(self.chain, phi, s @ self.check('qd', qd))
        return t + (v if self.gravity_on else 0.0)
