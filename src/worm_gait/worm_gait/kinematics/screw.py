"""
Forward kinematics by the product of exponentials of twists (thesis eq. 3.11–3.17).

Joint i is a zero-pitch twist ξ_i = (ω, v) with ω = +y and v = −ω × q_i, q_i its home position.
exp(ξ̂ θ) is the 4×4 rigid motion given by Rodrigues' formula (Lynch & Park eq. 3.88); point j
is g(θ) X_j(0) with g the product of the exponentials of the joints headward of it (eq. 3.11).
For a revolute joint this equals R_i x + (I − R_i) q_i, the eq. 3.12 form.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from worm_gait.kinematics.chain import AXIS, home_points, validate_joints


__all__ = ['fk_screw', 'joint_twists', 'twist_exp']

FloatArray = NDArray[np.float64]


def _hat(w: FloatArray) -> FloatArray:
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def twist_exp(omega: ArrayLike, v: ArrayLike, theta: float) -> FloatArray:
    """exp(ξ̂ θ) for a unit-rotation twist (ω, v), as a 4×4 homogeneous matrix."""
    w = np.asarray(omega, dtype=float)
    vv = np.asarray(v, dtype=float)
    k = _hat(w)
    k2 = k @ k
    s, c = np.sin(theta), np.cos(theta)
    out = np.eye(4)
    out[:3, :3] = np.eye(3) + s * k + (1.0 - c) * k2
    out[:3, 3] = (np.eye(3) * theta + (1.0 - c) * k + (theta - s) * k2) @ vv
    return out


def joint_twists(n_joints: int, pitch: float) -> list[tuple[FloatArray, FloatArray]]:
    """The N joint twists (ω, v) at home: ω = +y through joint i's home position."""
    home = home_points(n_joints, pitch)
    return [(AXIS.copy(), -np.cross(AXIS, home[i])) for i in range(1, n_joints + 1)]


def fk_screw(q: ArrayLike, pitch: float) -> FloatArray:
    """All N + 2 chain points by the product of exponentials, shape (N + 2, 3)."""
    arr = validate_joints(q, pitch)
    n = arr.size
    home = np.hstack([home_points(n, pitch), np.ones((n + 2, 1))])
    twists = joint_twists(n, pitch)
    out = np.zeros((n + 2, 3))
    g = np.eye(4)
    for j in range(1, n + 2):
        if j >= 2:                        # joints 1 .. j − 1 are headward of point j
            omega, v = twists[j - 2]
            g = g @ twist_exp(omega, v, float(arr[j - 2]))
        out[j] = (g @ home[j])[:3]
    return out
