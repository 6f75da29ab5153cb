"""
Joint paths between the gait's key poses: the thesis' uniform ones, or anchored ones.

``Transition.JOINT`` (the thesis) moves every joint on one time scaling from key pose to key
pose. Measured in the sim (docs/sim.md), two of its phases then hang on which end slips: while
the hump shifts (A → B) the body lengthens by ΔL and shortens again with both ends on the
ground, and in the extension home (B → home) the tail must hold while, for θ ≳ 70°, the head end
carries more of the weight. ``Transition.ANCHORED`` plans both phases so that kinematics, not a
friction contest, decides:

- A shift keeps the footprint: at every instant the end links are level and at one height, and
  joint 1 and joint N stay as far apart as in the key poses, so neither end has to move. Each
  pose is the nearest one of that set to the uniform interpolation, within the joint limits.
- The extension home unrolls the hump pair by pair from the moving end (head-forward: joints 1
  and 2 over the first 60 % of the phase, joints 3 and 4 over the last 60 %). Each pair sums to
  zero, so the end links stay level; the moving end tips onto its tip and its weight moves onto
  the anchor.

The contraction from home stays joint-uniform (the anchor there is the heavier end).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from enum import IntEnum

import numpy as np
from numpy.typing import NDArray

from worm_gait.trajectory import Piecewise, Profile, Segment


__all__ = ['PathResult', 'Transition', 'footprint', 'footprint_path', 'limit_excess',
           'shift_phase', 'unroll_phase', 'UNROLL_WINDOW']

FloatArray = NDArray[np.float64]
#: Joint angles [rad]: a sequence or an array.
Angles = Sequence[float] | FloatArray
#: Share of the extension phase each joint pair of the hump takes to unroll.
UNROLL_WINDOW = 0.6
#: Largest change of a joint between neighbouring path samples before the path counts as broken.
_MAX_STEP = 0.2
#: The path's samples keep this far [rad] inside the joint limits, so that the smooth curve
#: through them (which may overshoot a sample where a limit is active) stays inside them.
_LIMIT_MARGIN = 0.01


class Transition(IntEnum):
    """How the joints move between key poses."""

    JOINT = 0     # every joint on one time scaling (the thesis)
    ANCHORED = 1  # footprint-keeping shifts, extension unrolled from the moving end


@dataclass(frozen=True)
class PathResult:
    """Path samples ``q[k]`` at path parameters ``s[k]`` ∈ [0, 1]; or why there is none."""

    s: FloatArray
    q: FloatArray
    success: bool
    reason: str = ''


def footprint(q: Angles, pitch: float) -> FloatArray:
    """
    (tail link angle, height of joint N, distance to joint N) in the head link's frame.

    Joint k turns link k + 1 by q_k (positive lifts the tailward link); the links between joint
    1 and joint N have angles φ_k = q_1 + … + q_k. Equal values mean the same footprint.
    """
    phi = np.cumsum(np.asarray(q, dtype=float))
    inner = phi[:-1]
    return np.array([phi[-1], pitch * np.sum(np.sin(inner)), pitch * np.sum(np.cos(inner))])


def _footprint_jacobian(q: FloatArray, pitch: float) -> FloatArray:
    phi = np.cumsum(q)[:-1]
    after_cos = np.concatenate([np.cumsum(np.cos(phi)[::-1])[::-1], [0.0]])
    after_sin = np.concatenate([np.cumsum(np.sin(phi)[::-1])[::-1], [0.0]])
    return np.vstack([np.ones_like(q), pitch * after_cos, -pitch * after_sin])


def footprint_path(q0: Angles, q1: Angles, pitch: float,
                   limits: Sequence[tuple[float, float]], samples: int = 65) -> PathResult:
    """Poses from ``q0`` to ``q1`` (same footprint) keeping it, each nearest the straight line."""
    a, b = np.asarray(q0, dtype=float), np.asarray(q1, dtype=float)
    target = footprint(a, pitch)
    if not np.allclose(footprint(b, pitch), target, atol=1e-9):
        return PathResult(np.zeros(0), np.zeros((0, a.size)), False,
                          f'poses {a.round(4).tolist()} and {b.round(4).tolist()} have '
                          'different footprints')
    bounds = [(min(lo + _LIMIT_MARGIN, x, y), max(hi - _LIMIT_MARGIN, x, y))
              for (lo, hi), x, y in zip(limits, a, b, strict=True)]
    from scipy.optimize import minimize  # here: importing scipy costs a node ~0.5 s at start
    s = np.linspace(0.0, 1.0, samples)
    path = [a]
    for sk in s[1:-1]:
        line = (1.0 - sk) * a + sk * b
        res = minimize(lambda q, line=line: 0.5 * float(np.sum((q - line) ** 2)), path[-1],
                       jac=lambda q, line=line: q - line, method='SLSQP', bounds=bounds,
                       constraints={'type': 'eq', 'fun': lambda q: footprint(q, pitch) - target,
                                    'jac': lambda q: _footprint_jacobian(q, pitch)},
                       options={'ftol': 1e-14, 'maxiter': 200})
        residual = float(np.max(np.abs(footprint(res.x, pitch) - target)))
        if residual > 1e-9 or float(np.max(np.abs(res.x - path[-1]))) > _MAX_STEP:
            return PathResult(s, np.array(path), False,
                              f'no footprint-keeping pose within the joint limits at s = '
                              f'{sk:.3f} (residual {residual:.2e} m)')
        path.append(res.x)
    if float(np.max(np.abs(b - path[-1]))) > _MAX_STEP:
        return PathResult(s, np.array(path), False,
                          'no footprint-keeping path within the joint limits reaches '
                          f'{np.degrees(b).round(2).tolist()}°')
    path.append(b)
    return PathResult(s, np.array(path), True)


def limit_excess(q0: Angles, q1: Angles, pitch: float,
                 limits: Sequence[tuple[float, float]]) -> list[tuple[int, float]]:
    """
    Joints that the footprint path planned without limits takes outside ``limits``.

    Each is (joint index, its farthest angle [rad]) on the path from ``q0`` to ``q1``; empty if
    that path does not exist either.
    """
    path = footprint_path(q0, q1, pitch, [(-np.pi, np.pi)] * len(limits))
    if not path.success:
        return []
    excess = []
    for k, (lo, hi) in enumerate(limits):
        low, high = float(path.q[:, k].min()), float(path.q[:, k].max())
        if low < lo or high > hi:
            excess.append((k, low if lo - low >= high - hi else high))
    return excess


def _timing(profile: Profile, u: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """σ(u), σ'(u), σ''(u) of the rest-to-rest time scaling of ``profile``."""
    if Profile(profile) is Profile.QUINTIC:
        return (10 * u**3 - 15 * u**4 + 6 * u**5, 30 * u**2 - 60 * u**3 + 30 * u**4,
                60 * u - 180 * u**2 + 120 * u**3)
    return 3 * u**2 - 2 * u**3, 6 * u - 6 * u**2, 6 - 12 * u


def _pieces(q: FloatArray, qd: FloatArray, qdd: FloatArray, times: FloatArray,
            profile: Profile) -> Piecewise:
    """Hermite segments through samples at ``times`` (quintic ones also match accelerations)."""
    out = []
    for i in range(len(times) - 1):
        dt = float(times[i + 1] - times[i])
        if Profile(profile) is Profile.QUINTIC:
            out.append(Segment.quintic(q[i], q[i + 1], dt, qd[i], qd[i + 1], qdd[i], qdd[i + 1]))
        else:
            out.append(Segment.cubic(q[i], q[i + 1], dt, qd[i], qd[i + 1]))
    return Piecewise(tuple(out))


def shift_phase(q0: Angles, q1: Angles, duration: float, pitch: float,
                limits: Sequence[tuple[float, float]], profile: Profile = Profile.CUBIC,
                pieces: int = 24) -> Piecewise | str:
    """The footprint-keeping hump shift in ``duration`` s, rest to rest; or the reason why not."""
    path = footprint_path(q0, q1, pitch, limits)
    if not path.success:
        return path.reason
    from scipy.interpolate import CubicSpline
    spline = CubicSpline(path.s, path.q, axis=0)
    u = np.linspace(0.0, 1.0, pieces + 1)
    sig, dsig, ddsig = _timing(profile, u)
    dq, ddq = spline(sig, 1), spline(sig, 2)
    q = spline(sig)
    q[0], q[-1] = path.q[0], path.q[-1]
    qd = dq * (dsig / duration)[:, None]
    qdd = ddq * (dsig / duration)[:, None] ** 2 + dq * (ddsig / duration**2)[:, None]
    return _pieces(q, qd, qdd, u * duration, profile)


def unroll_phase(q0: Angles, duration: float, groups: Sequence[Sequence[int]],
                 profile: Profile = Profile.CUBIC, window: float = UNROLL_WINDOW) -> Piecewise:
    """
    From hump pose ``q0`` to home, unrolling ``groups`` of joints in turn, rest to rest.

    Group g moves over the share ``window`` of the phase starting at g(1 − window)/(G − 1); each
    joint follows the profile's time scaling from q0 to 0. Joints in no group stay at q0.
    """
    start = np.asarray(q0, dtype=float)
    count = len(groups)
    begins = [g * (1.0 - window) / (count - 1) if count > 1 else 0.0 for g in range(count)]
    span = window if count > 1 else 1.0
    edges = np.unique(np.concatenate([[0.0, 1.0], begins, np.add(begins, span)]))
    q = np.tile(start, (edges.size, 1))
    qd, qdd = np.zeros_like(q), np.zeros_like(q)
    for begin, joints in zip(begins, groups, strict=True):
        local = np.clip((edges - begin) / span, 0.0, 1.0)
        sig, dsig, ddsig = _timing(profile, local)
        moving = (edges > begin) & (edges < begin + span)
        for j in joints:
            q[:, j] = start[j] * (1.0 - sig)
            qd[:, j] = -start[j] * dsig * moving / (span * duration)
            qdd[:, j] = -start[j] * ddsig * moving / (span * duration) ** 2
    return _pieces(q, qd, qdd, edges * duration, profile)
