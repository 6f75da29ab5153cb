"""
Joint trajectories from outside (trajectory_msgs/JointTrajectory), validated and sampled.

Pure and clock-free, as the controller core. :func:`plan_trajectory` checks a trajectory against
the controller's joints and limits and returns a :class:`JointTrajectory`, or raises
:class:`~worm_control.errors.TrajectoryError` naming the bad value (unknown or repeated joint,
mismatched array lengths, NaN/inf, a time_from_start that is negative or does not increase, a
position outside the joint limits, a trajectory over before ``now``). Nothing is kept of a
refused trajectory.

Sampling uses the planner's polynomials (``worm_gait.trajectory.Segment``: the same formulas,
restated here because the cores import only ``worm_description``; a test checks them against
worm_gait): between two points a cubic through their positions and velocities, or a quintic
when every point gives accelerations too. Points without velocities are passed at rest, as the
planner's rest-to-rest segments are (ros2_controllers' joint_trajectory_controller would
interpolate those linearly). When the first point is later than the start, the trajectory
starts from ``current`` (the controller's setpoint at its start, at rest). Before the start it
says nothing; after the last point it holds that point with zero velocity.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
import math

import numpy as np

from worm_control.errors import TrajectoryError


__all__ = ['JointTrajectory', 'TrajectoryPoint', 'TrajectorySample', 'cubic_coeffs',
           'plan_trajectory', 'quintic_coeffs']


@dataclass(frozen=True)
class TrajectoryPoint:
    """One waypoint as received: ``time_from_start`` [s], positions, optional derivatives."""

    time_from_start: float
    positions: Sequence[float] | np.ndarray
    velocities: Sequence[float] | np.ndarray = ()
    accelerations: Sequence[float] | np.ndarray = ()


@dataclass(frozen=True)
class TrajectorySample:
    """Positions [rad] and velocities [rad/s] of the trajectory's joints at one instant."""

    names: tuple[str, ...]
    positions: np.ndarray
    velocities: np.ndarray
    done: bool


def cubic_coeffs(q0: np.ndarray, qf: np.ndarray, t: float, v0: np.ndarray,
                 vf: np.ndarray) -> np.ndarray:
    """Cubic from (q0, v0) to (qf, vf) in ``t`` s: ``c[k, j]`` multiplies τ^k (as Segment)."""
    d = qf - q0
    return np.array([q0, v0, 3 * d / t**2 - (2 * v0 + vf) / t, -2 * d / t**3 + (v0 + vf) / t**2])


def quintic_coeffs(q0: np.ndarray, qf: np.ndarray, t: float, v0: np.ndarray, vf: np.ndarray,
                   a0: np.ndarray, af: np.ndarray) -> np.ndarray:
    """Quintic matching position, velocity and acceleration at both ends (as Segment)."""
    m = np.array([[t**3, t**4, t**5], [3 * t**2, 4 * t**3, 5 * t**4],
                  [6 * t, 12 * t**2, 20 * t**3]])
    rhs = np.stack([qf - q0 - v0 * t - a0 * t**2 / 2, vf - v0 - a0 * t, af - a0])
    return np.vstack([q0, v0, a0 / 2, np.linalg.solve(m, rhs)])


@dataclass(frozen=True)
class JointTrajectory:
    """A validated trajectory: polynomial pieces between ``knots`` (absolute times [s])."""

    names: tuple[str, ...]
    start: float
    knots: tuple[float, ...]
    pieces: tuple[np.ndarray, ...]
    final: np.ndarray

    @property
    def end(self) -> float:
        """Time of the last point [s]."""
        return self.knots[-1]

    def sample(self, now: float) -> TrajectorySample | None:
        """The setpoint at ``now``: None before the start, the last point (at rest) after it."""
        if now < self.start:
            return None
        if now >= self.end or not self.pieces:
            return TrajectorySample(self.names, self.final.copy(), np.zeros(len(self.names)),
                                    True)
        i = int(np.searchsorted(self.knots, now, side='right')) - 1
        i = min(max(i, 0), len(self.pieces) - 1)
        coeffs, tau = self.pieces[i], now - self.knots[i]
        k = np.arange(coeffs.shape[0])
        pw = tau ** k
        q = pw @ coeffs
        qd = (k[1:] * pw[:-1]) @ coeffs[1:]
        return TrajectorySample(self.names, q, qd, False)


_SINGULAR = {'positions': 'position', 'velocities': 'velocity', 'accelerations': 'acceleration'}


def _finite(kind: str, point: int, names: Sequence[str], values: np.ndarray) -> None:
    if not np.all(np.isfinite(values)):
        j = int(np.argmax(~np.isfinite(values)))
        raise TrajectoryError(f'point {point}: {kind} of {names[j]} is {values[j]}')


def _check_names(names: Sequence[str], known: Sequence[str]) -> list[int]:
    if not names:
        raise TrajectoryError('no joint_names')
    if len(set(names)) != len(names):
        raise TrajectoryError(f'repeated joint names in {list(names)}')
    for name in names:
        if name not in known:
            raise TrajectoryError(f'unknown joint {name!r} (known: {", ".join(known)})')
    return [list(known).index(n) for n in names]


def _arrays(point: TrajectoryPoint, i: int, names: Sequence[str],
            limits: np.ndarray) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None]:
    n = len(names)
    out: list[np.ndarray | None] = []
    for kind, values, optional in (('positions', point.positions, False),
                                   ('velocities', point.velocities, True),
                                   ('accelerations', point.accelerations, True)):
        if optional and len(values) == 0:
            out.append(None)
            continue
        if len(values) != n:
            raise TrajectoryError(f'point {i}: {len(values)} {kind} for {n} joint names')
        arr = np.asarray(values, float)
        _finite(_SINGULAR[kind], i, names, arr)
        out.append(arr)
    pos = out[0]
    assert pos is not None
    for j, name in enumerate(names):
        low, high = limits[j]
        if not low <= pos[j] <= high:
            raise TrajectoryError(f'point {i}: position of {name} = {pos[j]:g} rad is outside '
                                  f'its limits [{low:g}, {high:g}]')
    return pos, out[1], out[2]


def plan_trajectory(known: Sequence[str], limits: Sequence[tuple[float, float]],
                    names: Sequence[str], points: Sequence[TrajectoryPoint], start: float,
                    now: float, current: Sequence[float] | np.ndarray | None = None
                    ) -> JointTrajectory:
    """
    Validate a trajectory for the joints ``known`` (with ``limits``) and build its pieces.

    ``start`` is its start time (the header stamp, or ``now`` for a zero stamp), ``current``
    the controller's setpoint of ``names`` at the start (NaN where it has none), needed only
    when the first point is later than the start. TrajectoryError names the bad value.
    """
    if not (math.isfinite(start) and math.isfinite(now)):
        raise TrajectoryError(f'start {start!r} or now {now!r} is not a finite time')
    idx = _check_names(names, known)
    if not points:
        raise TrajectoryError(f'no points for {", ".join(names)}')
    lims = np.asarray(limits, float)[idx]
    times: list[float] = []
    arrays: list[tuple[np.ndarray, np.ndarray | None, np.ndarray | None]] = []
    for i, point in enumerate(points):
        t = point.time_from_start
        if not math.isfinite(t) or t < 0:
            raise TrajectoryError(f'point {i}: time_from_start {t} s is not a time >= 0')
        if times and t <= times[-1]:
            raise TrajectoryError(f'point {i}: time_from_start {t} s does not increase (point '
                                  f'{i - 1} is at {times[-1]} s)')
        times.append(float(t))
        arrays.append(_arrays(point, i, names, lims))
    for kind, k in (('velocities', 1), ('accelerations', 2)):
        given = {arr[k] is not None for arr in arrays}
        if len(given) > 1:
            raise TrajectoryError(f'{kind} given for some points and not others: all or none')
    if start + times[-1] < now:
        raise TrajectoryError(f'trajectory ended {now - start - times[-1]:.3f} s before now '
                              f'(start {start:.3f} s + {times[-1]} s)')
    zero = np.zeros(len(names))
    if times[0] > 0:
        here = np.full(len(names), np.nan) if current is None else np.asarray(current, float)
        if here.shape != zero.shape or not np.all(np.isfinite(here)):
            missing = [n for n, v in zip(names, np.resize(here, len(names)), strict=True)
                       if not math.isfinite(v)]
            raise TrajectoryError(f'the first point is at {times[0]} s but there is no setpoint '
                                  f'of {", ".join(missing)} to start from')
        quintic = arrays[0][2] is not None
        times.insert(0, 0.0)
        arrays.insert(0, (here, zero, zero if quintic else None))
    pieces = []
    for i in range(len(times) - 1):
        (p0, v0, a0), (p1, v1, a1), t0, t1 = arrays[i], arrays[i + 1], times[i], times[i + 1]
        va, vb = (zero if v0 is None else v0), (zero if v1 is None else v1)
        if a0 is not None and a1 is not None:
            pieces.append(quintic_coeffs(p0, p1, t1 - t0, va, vb, a0, a1))
        else:
            pieces.append(cubic_coeffs(p0, p1, t1 - t0, va, vb))
    knots = tuple(start + t for t in times)
    return JointTrajectory(tuple(names), float(start), knots, tuple(pieces),
                           arrays[-1][0].copy())
