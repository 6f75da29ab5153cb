"""
Motor-algebra (screw) form of the chain's dynamics in joint coordinates (thesis eq. 4.14–4.47).

Twists and line screws are 6-vectors (ω, v) in the fixed frame, whose origin is joint 1's axis;
wrenches are (moment, force) and pair with twists by the dot product. The bivector line
``L = n + I m`` of the thesis is the screw (n, m) with moment m = p × n. Joint k's line moves with
the links before it, ``L_k = Ad(g_{k−1}) L_k(0)`` (4.33), and its rate is the Lie bracket
``L̇_k = [s_{k−1}, L_k]`` (4.29). Link twists and accelerations (4.27, 4.28)

    s_j = Σ_{k≤j} L_k θ̇_k,    ṡ_j = Σ_{k≤j} (θ̈_k L_k + θ̇_k [s_{k−1}, L_k])

and the link wrenches ``F_j = N_j (ṡ_j − a_g) − ad(s_j)ᵀ N_j s_j`` (N_j the spatial inertia in the
fixed frame, a_g gravity as an acceleration twist) give the joint torques by pairing with the
lines (4.38): ``τ_i = L_i · Σ_{j≥i} F_j``, and ``M_ik = Σ_{j≥max(i,k)} L_iᵀ N_j L_k`` (4.47).
This module shares nothing with ``lagrange`` but ``ChainParameters``: it is the cross-check.
"""

from __future__ import annotations

import numpy as np

from worm_control.dynamics.chain import ChainParameters


__all__ = ['adjoint', 'exp_twist', 'forward_dynamics', 'hat', 'inverse_dynamics', 'lie_ad',
           'lines', 'mass_matrix']

_Y = np.array([0.0, 1.0, 0.0])


def hat(w: np.ndarray) -> np.ndarray:
    """Skew matrix ŵ with ŵ x = w × x."""
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def lie_ad(xi: np.ndarray) -> np.ndarray:
    """ad(ξ) with ad(ξ₁) ξ₂ = [ξ₁, ξ₂], the Lie bracket of twists (ω, v)."""
    out = np.zeros((6, 6))
    out[:3, :3] = out[3:, 3:] = hat(xi[:3])
    out[3:, :3] = hat(xi[3:])
    return out


def adjoint(t: np.ndarray) -> np.ndarray:
    """Ad(T) mapping twists (ω, v) by the rigid motion T (4×4)."""
    r, p = t[:3, :3], t[:3, 3]
    out = np.zeros((6, 6))
    out[:3, :3] = out[3:, 3:] = r
    out[3:, :3] = hat(p) @ r
    return out


def exp_twist(xi: np.ndarray, theta: float) -> np.ndarray:
    """exp(ξ̂ θ) for a unit-rotation twist ξ = (ω, v), |ω| = 1 (a revolute joint)."""
    w, v = xi[:3], xi[3:]
    wh = hat(w)
    r = np.eye(3) + np.sin(theta) * wh + (1 - np.cos(theta)) * wh @ wh
    out = np.eye(4)
    out[:3, :3] = r
    out[:3, 3] = (np.eye(3) - r) @ np.cross(w, v) + np.outer(w, w) @ v * theta
    return out


def _home(chain: ChainParameters) -> tuple[list[np.ndarray], list[np.ndarray], list[np.ndarray]]:
    """Joint screws, centre-of-mass frames and body inertias at q = 0."""
    m, length, c, inertia = chain.arrays()
    screws, frames, bodies = [], [], []
    x = 0.0
    for k in range(chain.n):
        p = np.array([-x, 0.0, 0.0])
        screws.append(np.concatenate([_Y, np.cross(p, _Y)]))           # (n, m = p × n), 4.19
        frame = np.eye(4)
        frame[0, 3] = -x - c[k]
        frames.append(frame)
        body = np.zeros((6, 6))
        body[:3, :3] = np.diag([inertia[k], inertia[k], inertia[k]])   # only Iyy acts in-plane
        body[3:, 3:] = m[k] * np.eye(3)
        bodies.append(body)
        x += length[k]
    return screws, frames, bodies


def lines(chain: ChainParameters, q: np.ndarray) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """Current joint lines L_k (4.33) and spatial inertias N_k of the links at q."""
    screws, frames, bodies = _home(chain)
    g = np.eye(4)
    out_l, out_n = [], []
    for k in range(chain.n):
        out_l.append(adjoint(g) @ screws[k])
        g = g @ exp_twist(screws[k], float(q[k]))
        inv = adjoint(np.linalg.inv(g @ frames[k]))
        out_n.append(inv.T @ bodies[k] @ inv)
    return out_l, out_n


def mass_matrix(chain: ChainParameters, q: np.ndarray) -> np.ndarray:
    """M(q) of eq. 4.47: M_ik = Σ_{j ≥ max(i, k)} L_iᵀ N_j L_k."""
    ls, ns = lines(chain, np.asarray(q, float))
    n = chain.n
    out = np.zeros((n, n))
    for i in range(n):
        for k in range(n):
            out[i, k] = sum(ls[i] @ ns[j] @ ls[k] for j in range(max(i, k), n))
    return out


def inverse_dynamics(chain: ChainParameters, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray,
                     gravity_on: bool = True) -> np.ndarray:
    """Joint torques from twists, Lie brackets and link wrenches (4.27–4.39)."""
    q, qd, qdd = (np.asarray(x, float) for x in (q, qd, qdd))
    ls, ns = lines(chain, q)
    a_g = np.array([0.0, 0.0, 0.0, 0.0, 0.0, -chain.gravity if gravity_on else 0.0])
    s = np.zeros(6)
    sd = np.zeros(6)
    wrenches = []
    for j in range(chain.n):
        sd = sd + qdd[j] * ls[j] + qd[j] * (lie_ad(s) @ ls[j])      # L̇_j = [s_{j−1}, L_j]
        s = s + qd[j] * ls[j]
        wrenches.append(ns[j] @ (sd - a_g) - lie_ad(s).T @ ns[j] @ s)
    total = np.cumsum(wrenches[::-1], axis=0)[::-1]                 # Σ_{j ≥ i} F_j
    return np.array([ls[i] @ total[i] for i in range(chain.n)])


def forward_dynamics(chain: ChainParameters, q: np.ndarray, qd: np.ndarray,
                     tau: np.ndarray) -> np.ndarray:
    """Joint accelerations q̈ = M⁻¹ (τ − h(q, q̇)) with h the zero-acceleration torques."""
    bias = inverse_dynamics(chain, q, qd, np.zeros(chain.n))
    return np.linalg.solve(mass_matrix(chain, q), np.asarray(tau, float) - bias)
