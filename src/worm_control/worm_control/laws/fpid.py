"""
Fractional PID law (thesis eq. 5.19–5.24): u = K_p e + K_i D^{−λ} e + K_d D^{μ} e.

Both fractional operators are Grünwald–Letnikov sums over a bounded memory of L samples (the
short-memory principle): ``D^α e(t) ≈ h^{−α} Σ_{k=0}^{L−1} w_k^{(α)} e(t − k h)`` with
``w_0 = 1``, ``w_k = w_{k−1} (1 − (α + 1)/k)``; α = −λ integrates, α = μ differentiates. The error
before the first sample is taken as zero (the operators start at t = 0). At λ = μ = 1 the weights
are (1, 1, 1, …) and (1, −1, 0, …): a right-endpoint integral over the last L samples and a
backward difference, i.e. the PID law for horizons shorter than the memory. The step h is the
``dt`` of the current call: the law assumes uniform sampling.
"""

from __future__ import annotations

import numpy as np

from worm_control.errors import ConfigError
from worm_control.laws.base import Gain, IntegratingLaw, LawInput, LawOutput, per_joint


__all__ = ['FPID', 'gl_weights']


def gl_weights(order: float | np.ndarray, length: int) -> np.ndarray:
    """Grünwald–Letnikov weights w_0..w_{L−1} of ``order`` (array of orders → shape (L, n))."""
    if length < 1:
        raise ConfigError(f'memory length {length} must be >= 1')
    alpha = np.asarray(order, float)
    w = np.empty((length,) + alpha.shape)
    w[0] = 1.0
    for k in range(1, length):
        w[k] = w[k - 1] * (1.0 - (alpha + 1.0) / k)
    return w


class FPID(IntegratingLaw):
    """Fractional-order PID with integral order λ and derivative order μ per joint."""

    name = 'fpid'
    components = ('p', 'i', 'd')

    def __init__(self, n: int, kp: Gain, ki: Gain, kd: Gain, lam: Gain, mu: Gain,
                 memory: int = 1000, output_limit: Gain | None = None,
                 integral_limit: Gain | None = None) -> None:
        super().__init__(n, kp, ki, kd, output_limit, integral_limit)
        self.lam = per_joint(lam, n, 'lambda')
        self.mu = per_joint(mu, n, 'mu')
        if np.any(self.lam > 2) or np.any(self.mu > 2):
            raise ConfigError(f'orders lambda {self.lam} and mu {self.mu} must lie in [0, 2]')
        if not (isinstance(memory, int) and memory >= 2):
            raise ConfigError(f'memory {memory!r} must be an integer >= 2 samples')
        self.memory = memory
        self.w_int = gl_weights(-self.lam, memory)
        self.w_der = gl_weights(self.mu, memory)
        self.history = np.zeros((memory - 1, n))   # e(t − h), e(t − 2h), … newest first

    def reset(self) -> None:
        """Forget the error history."""
        self.history = np.zeros((self.memory - 1, self.n))

    def output(self, x: LawInput, dt: float) -> LawOutput:
        """P, fractional integral and fractional derivative of e including this sample."""
        e = x.error
        past_i = np.einsum('kn,kn->n', self.w_int[1:], self.history)
        past_d = np.einsum('kn,kn->n', self.w_der[1:], self.history)
        i = self.ki * dt ** self.lam * (e + past_i)
        if self.integral_limit is not None:
            i = np.clip(i, -self.integral_limit, self.integral_limit)
        d = self.kd * dt ** -self.mu * (e + past_d)
        p = self.kp * e
        return self._finish({'p': p, 'i': i, 'd': d}, p + i + d)

    def commit(self, x: LawInput, dt: float) -> None:
        """Push this sample's error into the history."""
        self.history = np.concatenate([x.error[None, :], self.history[:-1]])
