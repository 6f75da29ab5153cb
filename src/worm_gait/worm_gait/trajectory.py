"""
Joint trajectories between poses: cubic (thesis eq. 4.49, Craig) and quintic polynomials.

A :class:`Segment` holds q(t) = Σ_k c_k t^k for every joint on [0, T]. The cubic through (q0, v0)
and (qf, vf) has c = (q0, v0, 3Δ/T² − (2v0 + vf)/T, −2Δ/T³ + (v0 + vf)/T²), Δ = qf − q0, which
for v0 = vf = 0 is Craig's a2 = 3Δ/T², a3 = −2Δ/T³. The quintic also matches end accelerations
(zero by default). A :class:`Piecewise` plays segments back to back as one phase, with the
interface of a segment. A :class:`Trajectory` chains named phases end to end.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from enum import IntEnum
from itertools import pairwise
import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from worm_gait.errors import TrajectoryError


__all__ = ['Phase', 'Piecewise', 'Profile', 'Samples', 'Segment', 'Trajectory']

FloatArray = NDArray[np.float64]


class Profile(IntEnum):
    """Polynomial degree of a segment."""

    CUBIC = 3
    QUINTIC = 5


def _vec(x: ArrayLike | None, like: FloatArray, name: str) -> FloatArray:
    if x is None:
        return np.zeros_like(like)
    arr = np.asarray(x, dtype=float).reshape(-1)
    if arr.shape != like.shape or not np.all(np.isfinite(arr)):
        raise TrajectoryError(f'{name} must be {like.size} finite values, got {arr.tolist()}')
    return arr


def _check(q0: ArrayLike, qf: ArrayLike, duration: float) -> tuple[FloatArray, FloatArray]:
    if not (math.isfinite(duration) and duration > 0):
        raise TrajectoryError(f'segment duration {duration} s must be finite and > 0')
    a = np.asarray(q0, dtype=float).reshape(-1)
    if not np.all(np.isfinite(a)):
        raise TrajectoryError(f'start pose must be finite, got {a.tolist()}')
    return a, _vec(qf, a, 'end pose')


@dataclass(frozen=True)
class Segment:
    """Polynomial joint trajectory: ``coeffs[k, j]`` multiplies t^k for joint j, t ∈ [0, T]."""

    coeffs: FloatArray
    duration: float

    @classmethod
    def cubic(cls, q0: ArrayLike, qf: ArrayLike, duration: float,
              v0: ArrayLike | None = None, vf: ArrayLike | None = None) -> Segment:
        """Cubic from (q0, v0) to (qf, vf) in ``duration`` s; end velocities default to 0."""
        a, b = _check(q0, qf, duration)
        va, vb = _vec(v0, a, 'start velocity'), _vec(vf, a, 'end velocity')
        t, d = duration, b - a
        c = [a, va, 3 * d / t**2 - (2 * va + vb) / t, -2 * d / t**3 + (va + vb) / t**2]
        return cls(np.array(c), float(duration))

    @classmethod
    def quintic(cls, q0: ArrayLike, qf: ArrayLike, duration: float,
                v0: ArrayLike | None = None, vf: ArrayLike | None = None,
                a0: ArrayLike | None = None, af: ArrayLike | None = None) -> Segment:
        """Quintic matching position, velocity and acceleration at both ends (default 0)."""
        a, b = _check(q0, qf, duration)
        va, vb = _vec(v0, a, 'start velocity'), _vec(vf, a, 'end velocity')
        aa, ab = _vec(a0, a, 'start acceleration'), _vec(af, a, 'end acceleration')
        t = duration
        m = np.array([[t**3, t**4, t**5], [3 * t**2, 4 * t**3, 5 * t**4],
                      [6 * t, 12 * t**2, 20 * t**3]])
        rhs = np.stack([b - a - va * t - aa * t**2 / 2, vb - va - aa * t, ab - aa])
        high = np.linalg.solve(m, rhs)
        return cls(np.vstack([a, va, aa / 2, high]), float(duration))

    @classmethod
    def between(cls, q0: ArrayLike, qf: ArrayLike, duration: float,
                profile: Profile = Profile.CUBIC, v0: ArrayLike | None = None,
                a0: ArrayLike | None = None) -> Segment:
        """Rest-to-rest (or from velocity v0) segment of ``profile``, ending at rest."""
        if Profile(profile) is Profile.QUINTIC:
            return cls.quintic(q0, qf, duration, v0=v0, a0=a0)
        return cls.cubic(q0, qf, duration, v0=v0)

    @property
    def n_joints(self) -> int:
        """Number of joints."""
        return int(self.coeffs.shape[1])

    def sample(self, t: float) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Position, velocity and acceleration at time ``t`` (clamped to [0, T])."""
        tc = min(max(float(t), 0.0), self.duration)
        k = np.arange(self.coeffs.shape[0])
        pw = tc ** k
        q = pw @ self.coeffs
        qd = (k[1:] * pw[:-1]) @ self.coeffs[1:]
        qdd = (k[2:] * (k[2:] - 1) * pw[:-2]) @ self.coeffs[2:]
        return q, qd, qdd

    @property
    def start(self) -> FloatArray:
        """Position at t = 0."""
        return self.sample(0.0)[0]

    @property
    def end(self) -> FloatArray:
        """Position at t = T."""
        return self.sample(self.duration)[0]

    def peak_speed(self) -> tuple[float, int]:
        """Largest |q̇| over [0, T] and the joint index where it occurs (exact, from roots)."""
        best, where = 0.0, 0
        for j in range(self.n_joints):
            vel = np.polynomial.Polynomial(self.coeffs[:, j]).deriv()
            times = [0.0, self.duration]
            for r in vel.deriv().roots():
                if abs(r.imag) < 1e-12 and 0.0 < r.real < self.duration:
                    times.append(float(r.real))
            speed = max(abs(float(vel(t))) for t in times)
            if speed > best:
                best, where = speed, j
        return best, where


@dataclass(frozen=True)
class Piecewise:
    """Segments played back to back as one phase, with a segment's interface."""

    pieces: tuple[Segment, ...]

    def __post_init__(self) -> None:
        if not self.pieces:
            raise TrajectoryError('a piecewise phase needs at least one segment')

    @property
    def duration(self) -> float:
        """Total duration [s]."""
        return float(sum(p.duration for p in self.pieces))

    @property
    def n_joints(self) -> int:
        """Number of joints."""
        return self.pieces[0].n_joints

    def sample(self, t: float) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Position, velocity and acceleration at time ``t`` (clamped to [0, T])."""
        local = min(max(float(t), 0.0), self.duration)
        for piece in self.pieces[:-1]:
            if local <= piece.duration:
                return piece.sample(local)
            local -= piece.duration
        return self.pieces[-1].sample(local)

    @property
    def start(self) -> FloatArray:
        """Position at t = 0."""
        return self.pieces[0].start

    @property
    def end(self) -> FloatArray:
        """Position at t = T."""
        return self.pieces[-1].end

    def peak_speed(self) -> tuple[float, int]:
        """Largest |q̇| over the phase and its joint index (exact per piece)."""
        return max((p.peak_speed() for p in self.pieces), key=lambda r: r[0])


#: One phase of a trajectory: a polynomial segment or a piecewise one.
Phase = Segment | Piecewise


@dataclass(frozen=True)
class Samples:
    """A trajectory sampled on a time grid: t (K,), q, qd, qdd (K, N) and phase index (K,)."""

    t: FloatArray
    q: FloatArray
    qd: FloatArray
    qdd: FloatArray
    phase: NDArray[np.int64]


@dataclass(frozen=True)
class Trajectory:
    """Named segments played end to end; ``names[i]`` is segment i's phase, e.g. 'home->A'."""

    names: tuple[str, ...]
    segments: tuple[Phase, ...]

    def __post_init__(self) -> None:
        if not self.segments or len(self.names) != len(self.segments):
            raise TrajectoryError(
                f'{len(self.names)} names for {len(self.segments)} segments (need ≥ 1, equal)')

    @classmethod
    def through(cls, poses: Sequence[ArrayLike], names: Sequence[str], phase_time: float,
                profile: Profile = Profile.CUBIC) -> Trajectory:
        """Rest-to-rest segments of ``phase_time`` s between consecutive ``poses``."""
        segs = tuple(Segment.between(a, b, phase_time, profile)
                     for a, b in pairwise(poses))
        return cls(tuple(names), segs)

    @property
    def boundaries(self) -> FloatArray:
        """Start time of every segment and the end time, shape (S + 1,)."""
        return np.concatenate([[0.0], np.cumsum([s.duration for s in self.segments])])

    @property
    def duration(self) -> float:
        """Total duration [s]."""
        return float(self.boundaries[-1])

    def locate(self, t: float) -> tuple[int, float]:
        """Segment index and local time for global time ``t`` (clamped to the trajectory)."""
        edges = self.boundaries
        tc = min(max(float(t), 0.0), self.duration)
        i = int(min(np.searchsorted(edges, tc, side='right') - 1, len(self.segments) - 1))
        return i, tc - float(edges[i])

    def sample(self, t: float) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Position, velocity, acceleration at global time ``t``."""
        i, local = self.locate(t)
        return self.segments[i].sample(local)

    def sample_at_rate(self, rate: float) -> Samples:
        """Samples every 1/rate s from 0 to the end (the end included)."""
        if not (math.isfinite(rate) and rate > 0):
            raise TrajectoryError(f'sample rate {rate} Hz must be finite and > 0')
        count = int(math.floor(self.duration * rate + 1e-9)) + 1
        times = np.arange(count) / rate
        rows = [self.sample(t) for t in times]
        phase = np.array([self.locate(t)[0] for t in times], dtype=np.int64)
        q, qd, qdd = (np.array([r[k] for r in rows]) for k in range(3))
        return Samples(times, q, qd, qdd, phase)

    def peak_speed(self) -> tuple[float, int, int]:
        """Largest |q̇| [rad/s], its joint index and its segment index."""
        best = (0.0, 0, 0)
        for i, seg in enumerate(self.segments):
            speed, joint = seg.peak_speed()
            if speed > best[0]:
                best = (speed, joint, i)
        return best
