"""
Twin divergence: how far the twin's joint states are from the hardware's, and how late.

Pure numpy. :class:`DivergenceMonitor` keeps a time window of paired samples (the twin's joint
positions when a measurement arrives, and the measurement), and reports the per-joint error
(measured − twin), RMS and max over the window, and a lag estimate: the shift of the twin's
history that best explains the measurements (positive: the hardware lags the twin). Each report
carries the window's verdict by :func:`worm_sim.health.divergence_health`.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass
import math

import numpy as np

from worm_description.health import Level
from worm_sim.errors import SimConfigError
from worm_sim.health import divergence_health


__all__ = ['DivergenceMonitor', 'DivergenceReport', 'estimate_lag']


@dataclass(frozen=True)
class DivergenceReport:
    """Divergence at ``stamp`` [s] over the last ``window`` seconds (angles in rad)."""

    stamp: float
    error: tuple[float, ...]
    rms: tuple[float, ...]
    max_abs: tuple[float, ...]
    rms_all: float
    max_all: float
    lag: float
    samples: int
    level: Level
    message: str


def estimate_lag(times: np.ndarray, twin: np.ndarray, measured: np.ndarray,
                 max_lag: float) -> float:
    """
    Lag [s] of ``measured`` behind ``twin`` (both samples × joints at ``times``) in ±max_lag.

    The twin's history is linearly interpolated at t − τ for τ on a grid of the mean sample
    interval; the τ with the least mean squared difference wins (0 when too few samples or the
    signals are flat).
    """
    if len(times) < 3 or float(np.ptp(twin)) < 1e-9:
        return 0.0
    step = float(np.mean(np.diff(times)))
    if step <= 0:
        return 0.0
    n = int(max_lag / step)
    taus = np.arange(-n, n + 1) * step
    at = times[None, :] - taus[:, None]                        # lags × samples
    shifted = np.stack([np.interp(at, times, twin[:, j]) for j in range(twin.shape[1])], axis=2)
    valid = (at >= times[0]) & (at <= times[-1])
    counts = valid.sum(axis=1)
    sq = np.where(valid[:, :, None], (measured[None, :, :] - shifted) ** 2, 0.0)
    best, best_cost = 0.0, math.inf
    for tau, total, count in zip(taus, sq.sum(axis=(1, 2)), counts, strict=True):
        if count < 2:
            continue
        cost = float(total) / (int(count) * twin.shape[1])
        if cost < best_cost - 1e-15:
            best, best_cost = float(tau), cost
    return best


class DivergenceMonitor:
    """Windowed comparison of twin and measured joint positions."""

    def __init__(self, n_joints: int, window: float, threshold: float,
                 max_lag: float = 0.5) -> None:
        """Window ``window`` s; WARN above ``threshold`` rad RMS; lags up to ``max_lag`` s."""
        self.n_joints, self.max_lag = n_joints, max_lag
        self.window, self.threshold = 0.0, 0.0
        self.retune(window, threshold)
        self._samples: deque[tuple[float, np.ndarray, np.ndarray]] = deque()

    def retune(self, window: float, threshold: float) -> None:
        """New window [s] and threshold [rad]; the samples are kept (SimConfigError if bad)."""
        if not (math.isfinite(window) and window > 0):
            raise SimConfigError(f'divergence window {window} s must be > 0')
        if not (math.isfinite(threshold) and threshold > 0):
            raise SimConfigError(f'divergence threshold {threshold} rad must be > 0')
        self.window, self.threshold = window, threshold

    def reset(self) -> None:
        """Forget every sample."""
        self._samples.clear()

    def update(self, stamp: float, twin: Sequence[float] | np.ndarray,
               measured: Sequence[float] | np.ndarray) -> DivergenceReport:
        """Add the pair at ``stamp`` [s] and report over the window ending there."""
        q_twin, q_meas = np.array(twin, dtype=float), np.array(measured, dtype=float)
        if q_twin.shape != (self.n_joints,) or q_meas.shape != (self.n_joints,):
            raise SimConfigError(
                f'divergence needs {self.n_joints} joint positions, got {q_twin.shape[0]} '
                f'(twin) and {q_meas.shape[0]} (measured)')
        self._samples.append((float(stamp), q_twin, q_meas))
        while self._samples and self._samples[0][0] < stamp - self.window:
            self._samples.popleft()
        return self.report()

    def report(self) -> DivergenceReport:
        """The report over the current window (STALE when empty)."""
        if not self._samples:
            zeros = (0.0,) * self.n_joints
            level, msg, _ = divergence_health(0.0, 0.0, self.threshold, 0)
            return DivergenceReport(0.0, zeros, zeros, zeros, 0.0, 0.0, 0.0, 0, level, msg)
        times = np.array([s[0] for s in self._samples])
        twin = np.array([s[1] for s in self._samples])
        meas = np.array([s[2] for s in self._samples])
        err = meas - twin
        rms = np.sqrt(np.mean(err ** 2, axis=0))
        max_abs = np.max(np.abs(err), axis=0)
        rms_all, max_all = float(np.sqrt(np.mean(err ** 2))), float(np.max(max_abs))
        level, msg, _ = divergence_health(rms_all, max_all, self.threshold, len(times))
        lag = estimate_lag(times, twin, meas, self.max_lag)
        return DivergenceReport(float(times[-1]), tuple(err[-1].tolist()), tuple(rms.tolist()),
                                tuple(max_abs.tolist()), rms_all, max_all, lag, len(times),
                                level, msg)
