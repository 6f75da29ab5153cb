"""
Step-response figures of a trajectory: rise time, 2 % settling time, overshoot, errors, effort.

Per joint with a step Δ = θ_d − θ(0) ≠ 0: rise time from 10 % to 90 % of Δ; overshoot the largest
excursion past θ_d in the direction of Δ, in % of |Δ|; settling time the first time after which
|θ − θ_d| stays within 2 % of |Δ| (for joints without a step, 2 % of the largest step). A figure
that the run never reaches is None ("not reached within the horizon"). Steady-state error is
|θ_d − θ| at the end of the run; IAE is ∫|e| dt summed over joints; peak |u| is over all joints.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from worm_control.simulate import Trajectory


__all__ = ['JointMetrics', 'RunMetrics', 'joint_metrics', 'run_metrics']

BAND = 0.02


@dataclass(frozen=True)
class JointMetrics:
    """Figures of one joint; None where the run never reached them."""

    rise_time: float | None
    settling_time: float | None
    overshoot: float | None
    steady_state_error: float
    iae: float


@dataclass(frozen=True)
class RunMetrics:
    """A run's figures: worst case over joints, with the per-joint ones."""

    law: str
    rise_time: float | None
    settling_time: float | None
    overshoot: float | None
    steady_state_error: float
    iae: float
    peak_u: float
    settled: bool
    diverged: bool
    joints: tuple[JointMetrics, ...]

    def as_dict(self) -> dict[str, Any]:
        """Plain dict for JSON."""
        return asdict(self)


def _first(mask: np.ndarray, t: np.ndarray) -> float | None:
    idx = np.flatnonzero(mask)
    return float(t[idx[0]]) if idx.size else None


def joint_metrics(t: np.ndarray, q: np.ndarray, target: float, start: float,
                  band: float) -> JointMetrics:
    """Figures of one joint's samples ``q`` at times ``t``; ``band`` is the settling band [rad]."""
    step = target - start
    err = target - q
    iae = float(np.sum(0.5 * (np.abs(err[1:]) + np.abs(err[:-1])) * np.diff(t)))
    outside = np.flatnonzero(np.abs(err) > band)
    if outside.size == 0:
        settling: float | None = 0.0
    elif outside[-1] == len(t) - 1:
        settling = None
    else:
        settling = float(t[outside[-1] + 1])
    rise = overshoot = None
    if step != 0:
        progress = (q - start) / step
        t10 = _first(progress >= 0.1, t)
        t90 = _first(progress >= 0.9, t)
        rise = None if t10 is None or t90 is None else t90 - t10
        overshoot = float(max(0.0, np.max(progress) - 1.0) * 100.0)
    return JointMetrics(rise, settling, overshoot, float(abs(err[-1])), iae)


def _worst(values: list[float | None]) -> float | None:
    return None if any(v is None for v in values) else max(values)  # type: ignore[type-var]


def run_metrics(run: Trajectory) -> RunMetrics:
    """Figures of ``run`` (a step response from its first sample to ``run.target``)."""
    start = run.q[0]
    steps = np.abs(run.target - start)
    largest = float(np.max(steps)) if np.max(steps) > 0 else 1.0
    joints = tuple(
        joint_metrics(run.t, run.q[:, j], float(run.target[j]), float(start[j]),
                      BAND * (steps[j] if steps[j] > 0 else largest))
        for j in range(run.target.size))
    stepped = [m for m, s in zip(joints, steps, strict=True) if s > 0]
    settling = _worst([m.settling_time for m in joints])
    return RunMetrics(
        law=run.law,
        rise_time=_worst([m.rise_time for m in stepped]),
        settling_time=None if run.diverged else settling,
        overshoot=max((m.overshoot or 0.0) for m in stepped) if stepped else None,
        steady_state_error=max(m.steady_state_error for m in joints),
        iae=sum(m.iae for m in joints),
        peak_u=float(np.max(np.abs(run.u))) if run.u.size else 0.0,
        settled=settling is not None and not run.diverged,
        diverged=run.diverged,
        joints=joints)
