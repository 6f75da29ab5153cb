"""
Comparison numerics: joint streams against each other, displacement per cycle, tracking.

Conventions (docs/bags.md): the error is ``e = b − a`` (twin − hardware with the default topics,
as worm_msgs/TwinDivergence); the lag τ is that of ``a`` behind ``b``, ``a(t) ≈ b(t − τ)``, so
τ > 0 means ``a`` is later (the hardware lags the twin), as TwinDivergence.lag.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from worm_analysis.errors import JointMismatchError, NotEnoughDataError
from worm_bag.reader import ControllerSeries, GaitSeries, JointSeries, OdomSeries


__all__ = ['ControllerMetrics', 'Displacement', 'JointComparison', 'LagEstimate',
           'compare_joints', 'controller_metrics', 'displacement_per_cycle', 'estimate_lag']

RUNNING = 1  # worm_msgs/GaitStatus.RUNNING


@dataclass(frozen=True)
class LagEstimate:
    """Result of the cross-correlation: lag τ [s], peak correlation (−1..1), success, reason."""

    lag: float
    correlation: float
    success: bool
    reason: str = ''


@dataclass(frozen=True)
class JointComparison:
    """``b`` interpolated onto ``a``'s samples inside the overlap, and the error statistics."""

    names: tuple[str, ...]
    t: np.ndarray
    a: np.ndarray
    b: np.ndarray
    error: np.ndarray
    rms: np.ndarray
    max_abs: np.ndarray
    #: Mean of ``b(t − τ) − a(t)``: a constant offset between the streams, lag taken out.
    offset: np.ndarray
    lag: LagEstimate
    #: RMS of ``b(t − τ) − a(t)``: what remains once the lag is taken out.
    rms_lag_corrected: np.ndarray
    time_source: str

    @property
    def rms_total(self) -> float:
        """RMS over every joint and sample [rad]."""
        return float(np.sqrt(np.nanmean(self.error ** 2)))

    @property
    def max_total(self) -> float:
        """Largest absolute error over every joint and sample [rad]."""
        return float(np.nanmax(np.abs(self.error)))


def _interp_columns(t_new: np.ndarray, t: np.ndarray, y: np.ndarray) -> np.ndarray:
    out = np.full((t_new.size, y.shape[1]), np.nan)
    for j in range(y.shape[1]):
        ok = np.isfinite(y[:, j])
        if ok.sum() >= 2:
            out[:, j] = np.interp(t_new, t[ok], y[ok, j], left=np.nan, right=np.nan)
    return out


def _reorder(a: JointSeries, b: JointSeries) -> np.ndarray:
    if set(a.names) != set(b.names):
        only_a = sorted(set(a.names) - set(b.names))
        only_b = sorted(set(b.names) - set(a.names))
        raise JointMismatchError(
            f'{a.topic} and {b.topic} name different joints: only in {a.topic}: '
            f'{only_a or "-"}; only in {b.topic}: {only_b or "-"}')
    return b.position[:, [b.names.index(n) for n in a.names]]


def _ncc(ya: np.ndarray, yb: np.ndarray, k: int) -> float:
    """Pearson correlation of a[n + k] with b[n], pooled over joints, on their overlap."""
    n = ya.shape[0]
    x, y = (ya[k:], yb[:n - k]) if k >= 0 else (ya[:n + k], yb[-k:])
    x = x - x.mean(axis=0)
    y = y - y.mean(axis=0)
    denom = np.sqrt((x ** 2).sum() * (y ** 2).sum())
    return float((x * y).sum() / denom) if denom > 0 else 0.0


def estimate_lag(t_a: np.ndarray, y_a: np.ndarray, t_b: np.ndarray, y_b: np.ndarray,
                 dt: float, max_lag: float) -> LagEstimate:
    """
    τ maximising the normalised cross-correlation of a(t) and b(t − τ), |τ| ≤ max_lag.

    Both streams are resampled at ``dt`` over their overlap; each candidate shift is scored by
    the Pearson coefficient on the samples both cover (no edge bias), and the peak is refined by
    a parabola through its neighbours, so τ is not limited to multiples of ``dt``.
    """
    lo, hi = max(t_a[0], t_b[0]), min(t_a[-1], t_b[-1])
    grid = np.arange(lo, hi, dt)
    kmax = int(round(max_lag / dt))
    if grid.size < max(8, 3 * kmax):
        return LagEstimate(0.0, 0.0, False,
                           f'overlap {hi - lo:.3f} s is too short for a ±{max_lag} s search')
    ya = np.nan_to_num(_interp_columns(grid, t_a, y_a))
    yb = np.nan_to_num(_interp_columns(grid, t_b, y_b))
    if np.ptp(ya, axis=0).max() == 0 or np.ptp(yb, axis=0).max() == 0:
        return LagEstimate(0.0, 0.0, False, 'the signals are constant')
    ks = np.arange(-kmax, kmax + 1)
    score = np.array([_ncc(ya, yb, int(k)) for k in ks])
    i = int(np.argmax(score))
    shift = float(ks[i])
    if 0 < i < ks.size - 1:
        c0, c1, c2 = score[i - 1], score[i], score[i + 1]
        denom = c0 - 2 * c1 + c2
        if denom < 0:
            shift += 0.5 * (c0 - c2) / denom
        return LagEstimate(shift * dt, float(score[i]), True)
    return LagEstimate(shift * dt, float(score[i]), False,
                       f'peak at the edge of ±{max_lag} s: the true lag may be larger')


def compare_joints(a: JointSeries, b: JointSeries, *, max_lag: float = 1.0,
                   relative_time: bool = False) -> JointComparison:
    """
    Compare two joint streams: ``b`` interpolated at ``a``'s times in the overlap.

    ``relative_time`` starts each stream at 0 (two runs recorded at different times).
    """
    pos_b = _reorder(a, b)
    t_a, t_b = a.t, b.t
    if relative_time:
        t_a, t_b = t_a - t_a[0], t_b - t_b[0]
    inside = (t_a >= t_b[0]) & (t_a <= t_b[-1])
    if inside.sum() < 2:
        raise NotEnoughDataError(
            f'{a.topic} ({t_a[0]:.3f}..{t_a[-1]:.3f} s) and {b.topic} '
            f'({t_b[0]:.3f}..{t_b[-1]:.3f} s) do not overlap in time')
    t = t_a[inside]
    ya = a.position[inside]
    yb = _interp_columns(t, t_b, pos_b)
    err = yb - ya
    dt = float(np.median(np.diff(t_a))) if t_a.size > 1 else 0.01
    lag = estimate_lag(t_a, a.position, t_b, pos_b, dt, max_lag)
    shifted = _interp_columns(t - lag.lag, t_b, pos_b) - ya
    return JointComparison(
        a.names, t, ya, yb, err,
        np.sqrt(np.nanmean(err ** 2, axis=0)), np.nanmax(np.abs(err), axis=0),
        np.nanmean(shifted, axis=0), lag, np.sqrt(np.nanmean(shifted ** 2, axis=0)),
        a.time_source)


@dataclass(frozen=True)
class Displacement:
    """Head displacement along the initial heading, per gait cycle (Table 6.2's columns)."""

    topic: str
    t: np.ndarray
    forward: np.ndarray
    cycle_start: np.ndarray
    cycle_end: np.ndarray
    per_cycle: np.ndarray
    #: Commanded step length η of each cycle [m].
    desired: np.ndarray
    reason: str = ''

    @property
    def error(self) -> np.ndarray:
        """Actual − desired per cycle [m] (Table 6.2's e)."""
        error: np.ndarray = self.per_cycle - self.desired
        return error

    @property
    def total(self) -> float:
        """Displacement over the whole stream [m]."""
        return float(self.forward[-1] - self.forward[0])


def _cycle_windows(gait: GaitSeries) -> list[tuple[float, float, float]]:
    windows, start = [], None
    for k in range(gait.t.size):
        if k and gait.cycle[k] < gait.cycle[k - 1]:
            start = None
        if start is None and gait.state[k] == RUNNING:
            start = float(gait.t[k])
        if k and start is not None and gait.cycle[k] > gait.cycle[k - 1]:
            windows.append((start, float(gait.t[k]), float(gait.step_length[k])))
            start = float(gait.t[k])
    return windows


def displacement_per_cycle(odom: OdomSeries, gait: GaitSeries | None = None) -> Displacement:
    """Forward displacement of the head; per cycle from the gait status cycle counter."""
    if odom.t.size < 2:
        raise NotEnoughDataError(f'{odom.topic} has {odom.t.size} message(s); need 2')
    psi = odom.yaw[0]
    fwd = (odom.x - odom.x[0]) * np.cos(psi) + (odom.y - odom.y[0]) * np.sin(psi)
    empty = np.zeros(0)
    if gait is None:
        return Displacement(odom.topic, odom.t, fwd, empty, empty, empty, empty,
                            'no gait status: total only')
    windows = [w for w in _cycle_windows(gait) if odom.t[0] <= w[0] and w[1] <= odom.t[-1]]
    if not windows:
        return Displacement(odom.topic, odom.t, fwd, empty, empty, empty, empty,
                            f'no complete gait cycle on {gait.topic} inside the odometry')
    start, end, eta = (np.array(v) for v in zip(*windows, strict=True))
    per = np.interp(end, odom.t, fwd) - np.interp(start, odom.t, fwd)
    return Displacement(odom.topic, odom.t, fwd, start, end, per, eta)


@dataclass(frozen=True)
class ControllerMetrics:
    """Tracking of one control law, per joint [rad, rad·s]."""

    law: str
    names: tuple[str, ...]
    t: np.ndarray
    desired: np.ndarray
    measured: np.ndarray
    error: np.ndarray
    rms: np.ndarray
    max_abs: np.ndarray
    iae: np.ndarray
    #: Mean |e| over the last 10 % of the samples: what is left when motion settles.
    final_abs: np.ndarray

    @property
    def rms_total(self) -> float:
        """RMS over every joint and sample [rad]."""
        return float(np.sqrt(np.nanmean(self.error ** 2)))


def _trapezoid(y: np.ndarray, t: np.ndarray) -> float:
    """∫ y dt by the trapezoid rule (numpy < 2 has no ``trapezoid``; scipy costs a verb 0.7 s)."""
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t))) if y.size > 1 else 0.0


def controller_metrics(series: ControllerSeries) -> ControllerMetrics:
    """RMS, max, IAE = ∫|e|dt (trapezoid) and final |e| of ``series``."""
    if series.t.size < 2:
        raise NotEnoughDataError(f'{series.topic} law {series.law!r}: one message only')
    err = np.where(np.isfinite(series.error), series.error, series.desired - series.measured)
    abs_e = np.abs(err)
    tail = max(1, series.t.size // 10)
    iae = np.array([_trapezoid(np.nan_to_num(abs_e[:, j]), series.t)
                    for j in range(err.shape[1])])
    return ControllerMetrics(
        series.law, series.names, series.t, series.desired, series.measured, err,
        np.sqrt(np.nanmean(err ** 2, axis=0)), np.nanmax(abs_e, axis=0), iae,
        np.nanmean(abs_e[-tail:], axis=0))
