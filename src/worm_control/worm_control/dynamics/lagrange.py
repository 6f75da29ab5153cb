"""
Euler–Lagrange model of the planar chain in absolute angles φ (thesis eq. 4.1–4.13).

With ``a_pk`` the lever of link ``k`` in link ``p``'s centre of mass (``l_k`` for k < p, ``c_p``
for k = p, 0 beyond), the energies (4.2–4.7) give, for any masses and lengths,

    M_kj(φ) = A_kj cos(φ_k − φ_j) + δ_kj I_k,   A_kj = Σ_p m_p a_pk a_pj
    C_kj(φ) = A_kj sin(φ_k − φ_j)               (multiplies φ̇², element-wise)
    G_k(φ)  = g b_k cos φ_k,                    b_k = Σ_p m_p a_pk
    M φ̈ + C φ̇² + G = D τ,                       D = upper bidiagonal (1, −1)

so for identical rods M_kk = m l² (N − k + 1/3) and M_kj = m l² (N − max(k, j) + 1/2) cos(φ_k −
φ_j): the printed (4.10, 4.11) off-diagonal coefficients differ (docs/control.md). Joint angles
q are relative, φ = base pitch + cumsum(q), and the joint-space model is ``Sᵀ(·)S`` with S the
lower-triangular matrix of ones. Every function broadcasts over leading axes of its arrays.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from worm_control.dynamics.chain import ChainParameters


__all__ = ['coefficients', 'coriolis', 'coriolis_matrix', 'energy', 'gravity_vector',
           'joint_inverse_dynamics', 'joint_mass_matrix', 'mass_matrix', 'selector',
           'tip_generalized_force', 'to_absolute', 'torque_map']


@lru_cache(maxsize=32)
def coefficients(chain: ChainParameters) -> tuple[np.ndarray, np.ndarray]:
    """``(A, b)``: the constant N×N inertia coefficients and N gravity coefficients (read-only)."""
    m, length, c, _ = chain.arrays()
    n = chain.n
    lever = np.tril(np.broadcast_to(length, (n, n)), k=-1) + np.diag(c)   # lever[p, k] = a_pk
    a = np.einsum('p,pk,pj->kj', m, lever, lever)
    b = m @ lever
    a.flags.writeable = False
    b.flags.writeable = False
    return a, b


@lru_cache(maxsize=32)
def _inertia(chain: ChainParameters) -> np.ndarray:
    out = np.diag(chain.arrays()[3])
    out.flags.writeable = False
    return out


def mass_matrix(chain: ChainParameters, phi: np.ndarray) -> np.ndarray:
    """M(φ) (eq. 4.10 derived, not transcribed), shape (..., N, N)."""
    a, _ = coefficients(chain)
    phi = np.asarray(phi, float)
    diff = phi[..., :, None] - phi[..., None, :]
    return np.asarray(a * np.cos(diff) + _inertia(chain))


def coriolis(chain: ChainParameters, phi: np.ndarray) -> np.ndarray:
    """C(φ) of eq. 4.11, the matrix that multiplies φ̇² element-wise, shape (..., N, N)."""
    a, _ = coefficients(chain)
    phi = np.asarray(phi, float)
    return np.asarray(a * np.sin(phi[..., :, None] - phi[..., None, :]))


def coriolis_matrix(chain: ChainParameters, phi: np.ndarray, phid: np.ndarray) -> np.ndarray:
    """Christoffel-consistent C̃(φ, φ̇) with C̃ φ̇ = C φ̇² and Ṁ − 2C̃ skew-symmetric."""
    return np.asarray(coriolis(chain, phi) * np.asarray(phid, float)[..., None, :])


def gravity_vector(chain: ChainParameters, phi: np.ndarray) -> np.ndarray:
    """G(φ) = ∂V/∂φ (eq. 4.12 derived), shape (..., N)."""
    _, b = coefficients(chain)
    return np.asarray(chain.gravity * b * np.cos(np.asarray(phi, float)))


def torque_map(n: int) -> np.ndarray:
    """D of eq. 4.13: generalized force on φ_p is τ_p − τ_{p+1}."""
    return np.eye(n) - np.eye(n, k=1)


@lru_cache(maxsize=32)
def selector(n: int) -> np.ndarray:
    """S with φ = base + S q (lower-triangular ones, read-only); D = S⁻ᵀ."""
    out = np.tril(np.ones((n, n)))
    out.flags.writeable = False
    return out


def to_absolute(q: np.ndarray, base_pitch: float = 0.0) -> np.ndarray:
    """Absolute link pitches φ from relative joint angles q."""
    return base_pitch + np.cumsum(np.asarray(q, float), axis=-1)


def energy(chain: ChainParameters, phi: np.ndarray, phid: np.ndarray) -> tuple[float, float]:
    """Kinetic T (4.4) and potential V (4.5) energy [J] of one state."""
    _, b = coefficients(chain)
    phi = np.asarray(phi, float)
    phid = np.asarray(phid, float)
    kinetic = 0.5 * float(phid @ mass_matrix(chain, phi) @ phid)
    return kinetic, float(chain.gravity * b @ np.sin(phi))


def tip_generalized_force(chain: ChainParameters, phi: np.ndarray,
                          force_xz: tuple[float, float]) -> np.ndarray:
    """
    Q_k of a force (F_x, F_z) [N] at the tail tip: Q_k = l_k (F_x sin φ_k + F_z cos φ_k).

    With F_z = F_R (normal reaction) and F_x = μ̄ F_R this is the thesis' λ_k F_R (4.8), up to the
    sign of x: its chain runs along +x, ours along −x.
    """
    phi = np.asarray(phi, float)
    length = chain.arrays()[1]
    return np.asarray(length * (force_xz[0] * np.sin(phi) + force_xz[1] * np.cos(phi)))


def joint_mass_matrix(chain: ChainParameters, q: np.ndarray,
                      base_pitch: float = 0.0) -> np.ndarray:
    """Joint-space mass matrix Sᵀ M(φ) S, shape (..., N, N)."""
    s = selector(chain.n)
    return np.asarray(s.T @ mass_matrix(chain, to_absolute(q, base_pitch)) @ s)


def joint_inverse_dynamics(chain: ChainParameters, q: np.ndarray, qd: np.ndarray,
                           qdd: np.ndarray, base_pitch: float = 0.0, coriolis_on: bool = True,
                           gravity_on: bool = True) -> np.ndarray:
    """Joint torques τ = Sᵀ(M S q̈ + C (S q̇)² + G) for a fixed base, shape (..., N)."""
    s = selector(chain.n)
    phi = to_absolute(q, base_pitch)
    phid = np.asarray(qd, float) @ s.T
    phidd = np.asarray(qdd, float) @ s.T
    gen = np.einsum('...kj,...j->...k', mass_matrix(chain, phi), phidd)
    if coriolis_on:
        gen = gen + np.einsum('...kj,...j->...k', coriolis(chain, phi), phid ** 2)
    if gravity_on:
        gen = gen + gravity_vector(chain, phi)
    return np.asarray(gen @ s)
