"""
Forward kinematics with rotors of G3+ (thesis eq. 3.1–3.6), in the chain's frame.

The thesis bends in its e12 plane with e1 along the chain toward the tail; here e1 is x (the
chain runs along −x) and the bending plane is z–x, so the thesis' e12 maps to e31 = e3e1 and the
rotor of eq. 3.2 becomes R_i = exp(−θ_i/2 e31) = cos(θ_i/2) − e31 sin(θ_i/2), a rotation about +y.
Each joint turns about its own home axis P_i(0), so eq. 3.5's P_i = P_i(0) − R_i P_i(0) R̃_i is the
displacement that rotation adds; eq. 3.6 sums them through the rotors of the joints headward.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from worm_gait.kinematics.chain import home_points, validate_joints
from worm_gait.kinematics.ga import G3, Multivector


__all__ = ['fk_rotor', 'rotor']

_E31 = -G3.blade('e13')


def rotor(angle: float) -> Multivector:
    """Rotor of a rotation by ``angle`` about +y (eq. 3.2 in this frame)."""
    return math.cos(angle / 2.0) - math.sin(angle / 2.0) * _E31


def _vec(x: Multivector) -> NDArray[np.float64]:
    return np.array([x['e1'], x['e2'], x['e3']])


def fk_rotor(q: ArrayLike, pitch: float) -> NDArray[np.float64]:
    """
    All N + 2 chain points (head tip, joints, tail tip) by eq. 3.6, shape (N + 2, 3).

    Point j moves with the joints headward of it: X_j = R X_j(0) R̃ + Σ_i (R_1…R_{i−1}) P_i (…)~
    with R = R_1…R_{j−1}.
    """
    arr = validate_joints(q, pitch)
    n = arr.size
    home = home_points(n, pitch)
    out = np.zeros((n + 2, 3))
    acc: Multivector = G3.blade('1')      # R_1 … R_m
    shift = np.zeros(3)                   # Σ_{i ≤ m} (R_1…R_{i−1}) P_i (R_1…R_{i−1})~
    for j in range(1, n + 2):
        m = j - 1                         # joints 1..m are headward of point j
        if m >= 1:
            r_m = rotor(float(arr[m - 1]))
            p0 = G3.vector(home[m])       # P_m(0): joint m's home position
            p_m = p0 - r_m.sandwich(p0)   # eq. 3.5
            shift = shift + _vec(acc.sandwich(p_m))
            acc = acc * r_m
        out[j] = _vec(acc.sandwich(G3.vector(home[j]))) + shift
    return out
