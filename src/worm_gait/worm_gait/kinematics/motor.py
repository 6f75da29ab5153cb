"""
Forward kinematics with motors of G+(3,0,1) (thesis eq. 3.7–3.10), in the chain's frame.

Motor algebra: basis e1, e2, e3 (squares 1) and the null vector e4 (e4² = 0). A translator by t is
T = 1 + ½ e4 t, a motor is M = R T (eq. 3.7), and M_i = R_i (1 + ½ e4 l u) with u = −e1 the
direction along the chain (eq. 3.8; the thesis writes l_i e1 because its e1 points tailward).
A point x is the even-grade-free trivector X = (1 + e4 x) e123, on which the sandwich M X M̃ acts
as the rigid motion (eq. 3.10); a bare vector would only rotate (no translation).
The head link comes before joint 1, so every chain point starts with the translator T_0 of the
head link: point j (j ≥ 1) is (T_0 M_1 … M_{j−1}) O (…)~ with O the origin.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from worm_gait.kinematics.chain import TAILWARD, validate_joints
from worm_gait.kinematics.ga import G301, Multivector


__all__ = ['fk_motor', 'link_motors', 'motor', 'point', 'point_coords', 'translator']

_E31 = -G301.blade('e13')
_E4 = G301.blade('e4')
_E123 = G301.blade('e123')


def translator(t: ArrayLike) -> Multivector:
    """Translator T = 1 + ½ e4 t by the 3-vector ``t``."""
    return 1.0 + 0.5 * (_E4 * G301.vector(np.asarray(t, dtype=float)))


def motor(angle: float, translation: ArrayLike) -> Multivector:
    """Motor M = R (1 + ½ e4 t): rotate about +y by ``angle`` then translate in the new frame."""
    rot = math.cos(angle / 2.0) - math.sin(angle / 2.0) * _E31
    return rot * translator(translation)


def point(x: ArrayLike) -> Multivector:
    """The point x as the trivector (1 + e4 x) e123."""
    return (1.0 + _E4 * G301.vector(np.asarray(x, dtype=float))) * _E123


def point_coords(p: Multivector) -> NDArray[np.float64]:
    """Euclidean coordinates of a point trivector (inverse of :func:`point`)."""
    w = p['e123']
    return np.array([p['e234'], -p['e134'], p['e124']]) / w


def link_motors(q: ArrayLike, pitch: float) -> list[Multivector]:
    """
    Motors base_link ← link_i for the N + 1 links, plus the tail tip's frame last (N + 2 in all).

    F_1 = 1, F_2 = T_0 R_1, F_{i+1} = F_i T R_i; the tail tip frame is F_{N+1} T.
    """
    arr = validate_joints(q, pitch)
    step = TAILWARD * pitch
    frames = [G301.blade('1')]
    acc = translator(step)                       # T_0: the head link
    for angle in arr:
        rot = math.cos(angle / 2.0) - math.sin(angle / 2.0) * _E31
        frames.append(acc * rot)
        acc = acc * motor(float(angle), step)    # … M_i = R_i T_i (eq. 3.8)
    frames.append(acc)
    return frames


def fk_motor(q: ArrayLike, pitch: float) -> NDArray[np.float64]:
    """All N + 2 chain points by motor sandwiches of the origin (eq. 3.10), shape (N + 2, 3)."""
    origin = point(np.zeros(3))
    frames = link_motors(q, pitch)
    # Link i + 1's frame origin is joint i; the tail tip has its own frame at the end.
    return np.array([point_coords(f.sandwich(origin)) for f in frames])
