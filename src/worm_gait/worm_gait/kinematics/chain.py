"""
The planar chain: frame convention, joint-vector checks, closed-form FK (eq. 3.18), link poses.

Frame convention (shared with the sim's URDF; REP 103): the chain lies in the x–z plane of
``base_link`` (link_1, the head link), x forward, z up, every joint turns about +y. Link ``i``'s
frame origin is at its headward end (link_1: the head tip; link_i, i ≥ 2: joint_{i−1}'s axis);
each link extends along −x for the pitch ``l``; joint_i sits at (−l, 0, 0) of link_i. A positive
angle lifts the tailward link: R_y(a)·(−x) = (−cos a, 0, sin a).

Forward kinematics returns ``N + 2`` points, an array of shape (N + 2, 3) with y = 0: head tip,
joint_1 … joint_N, tail tip. The thesis' planar form (x toward the tail, y up) is
``x_thesis = −x``, ``y_thesis = z``; :func:`to_thesis_plane` converts.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from worm_gait.errors import KinematicsError


__all__ = [
    'LinkPoses',
    'body_length',
    'fk_closed_form',
    'home_points',
    'link_direction',
    'link_poses',
    'to_thesis_plane',
    'validate_joints',
]

FloatArray = NDArray[np.float64]
#: The joint axis of every joint, in every link frame.
AXIS = np.array([0.0, 1.0, 0.0])
#: The direction a link extends in its own frame (head to tail).
TAILWARD = np.array([-1.0, 0.0, 0.0])


def validate_joints(q: ArrayLike, pitch: float) -> FloatArray:
    """Return ``q`` as a finite 1-D float array, or raise KinematicsError naming the problem."""
    arr = np.asarray(q, dtype=float)
    if arr.ndim != 1 or arr.size < 1:
        raise KinematicsError(f'joint vector must be 1-D and non-empty, got shape {arr.shape}')
    if not np.all(np.isfinite(arr)):
        raise KinematicsError(f'joint vector has non-finite values: {arr.tolist()}')
    if not (math.isfinite(pitch) and pitch > 0):
        raise KinematicsError(f'link pitch {pitch} must be finite and > 0')
    return arr


def link_direction(phi: float | FloatArray) -> FloatArray:
    """Unit vector(s) along a link whose pitch (rotation about +y) is ``phi``: (−cos, 0, sin)."""
    phi = np.asarray(phi, dtype=float)
    return np.stack([-np.cos(phi), np.zeros_like(phi), np.sin(phi)], axis=-1)


def home_points(n_joints: int, pitch: float) -> FloatArray:
    """The N + 2 points at home (all angles 0): head tip at 0, then every ``pitch`` along −x."""
    return np.outer(np.arange(n_joints + 2), TAILWARD * pitch)


def fk_closed_form(q: ArrayLike, pitch: float) -> FloatArray:
    """
    Closed-form FK (eq. 3.18 with the head link added), shape (N + 2, 3).

    With cumulative angles φ_0 = 0, φ_k = θ_1 + … + θ_k, point j + 1 is point j plus
    l·(−cos φ_j, 0, sin φ_j).
    """
    arr = validate_joints(q, pitch)
    phi = np.concatenate([[0.0], np.cumsum(arr)])
    steps = pitch * link_direction(phi)
    return np.vstack([np.zeros(3), np.cumsum(steps, axis=0)])


@dataclass(frozen=True)
class LinkPoses:
    """Poses of the N + 1 link frames in base_link: origins (N + 1, 3) and pitch angles [rad]."""

    names: tuple[str, ...]
    origins: FloatArray
    pitches: FloatArray

    def rotation(self, i: int) -> FloatArray:
        """Rotation matrix of link index ``i`` (0 = link_1): R_y(pitch_i)."""
        c, s = math.cos(self.pitches[i]), math.sin(self.pitches[i])
        return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])

    def transform(self, i: int) -> FloatArray:
        """Homogeneous 4×4 transform base_link ← link index ``i``."""
        out = np.eye(4)
        out[:3, :3] = self.rotation(i)
        out[:3, 3] = self.origins[i]
        return out


def link_poses(q: ArrayLike, pitch: float, names: Sequence[str] | None = None) -> LinkPoses:
    """Link frames for joint vector ``q``: link_1 at the head tip, link_i at joint_{i−1}."""
    arr = validate_joints(q, pitch)
    points = fk_closed_form(arr, pitch)
    link_names = tuple(names) if names is not None else tuple(
        f'link_{i + 1}' for i in range(arr.size + 1))
    if len(link_names) != arr.size + 1:
        raise KinematicsError(f'{len(link_names)} link names for {arr.size + 1} links')
    pitches = np.concatenate([[0.0], np.cumsum(arr)])
    return LinkPoses(link_names, points[:-1].copy(), pitches)


def body_length(points: ArrayLike) -> float:
    """Head-to-tail extent along x of FK points (N + 2, 3): the body length of the thesis."""
    pts = np.asarray(points, dtype=float)
    return float(pts[0, 0] - pts[-1, 0])


def to_thesis_plane(points: ArrayLike) -> FloatArray:
    """Map (N + 2, 3) points to the thesis' plane: columns (x toward the tail, y up)."""
    pts = np.asarray(points, dtype=float)
    return np.stack([-pts[:, 0], pts[:, 2]], axis=-1)
