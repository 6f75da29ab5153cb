"""
Fitting the twin to a recorded run: ``worm bag calibrate`` (docs/bags.md, Calibration).

Stage 1 fits the servo response (time constant τ, command latency L, speed limit) to the joint
states at a low physics rate: a coarse grid over (τ, L), then ``scipy.optimize.least_squares``
inside bounds on the parameters scaled to 0..1. Stage 2, only when the bag has odometry of the
robot itself, fits the ground μ to the head's forward displacement at the twin's own physics rate
(contact results depend on the solver). Divergence = RMS of twin − measured joint angles at the
measured sample times, on the bag's clock.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace
import itertools
import math
import time

import numpy as np
from scipy.optimize import least_squares, minimize_scalar

from worm_analysis.calibrate_data import CalibrationData
from worm_analysis.calibrate_sim import Replay, replay, ReplaySettings, TwinParams
from worm_analysis.compare import estimate_lag, LagEstimate
from worm_description.robot import default_robot
from worm_sim.config import TwinConfig
from worm_sim.scene import ground_mu


__all__ = ['CalibrationResult', 'Divergence', 'FitOptions', 'ParamFit', 'calibrate',
           'divergence']

SERVO = ('servo_time_constant', 'servo_delay', 'servo_max_speed')
_RATED = default_robot().servo.max_speed
BOUNDS = {'servo_time_constant': (0.005, 0.3), 'servo_delay': (0.0, 0.3),
          'servo_max_speed': (0.5, 1.5 * _RATED), 'surface': (0.05, 1.2)}
#: Coarse grid of stage 1 [s]: every (τ, L) pair is replayed once.
GRID = {'servo_time_constant': (0.01, 0.04, 0.1), 'servo_delay': (0.0, 0.04, 0.1)}
#: The speed limit is identified only if the rated speed fits worse than this factor × cost.
BINDING = 1.02


@dataclass(frozen=True)
class FitOptions:
    """How to fit; the physics of each stage and the weight of the displacement residual."""

    replay: ReplaySettings = ReplaySettings()
    #: Physics of the friction stage and of the "as the twin runs" rows: the twin's defaults.
    twin: ReplaySettings = field(default_factory=lambda: ReplaySettings(
        TwinConfig.physics_rate, TwinConfig.solver_iterations))
    #: The ground μ to start from (and to keep if friction is not fitted): preset or number.
    surface: str | float = 'wood'
    fit_friction: bool = True
    #: Displacement residual weight [rad/m]: 1 mm of head displacement counts as 10 mrad.
    odom_weight: float = 10.0
    max_evaluations: int = 80


@dataclass(frozen=True)
class Divergence:
    """Twin against the measurement: per-joint RMS, total RMS, max [rad], residual lag."""

    rms: np.ndarray
    rms_total: float
    max_abs: float
    lag: LagEstimate
    #: RMS of the head forward displacement error [m], None without odometry.
    forward_rms: float | None


@dataclass(frozen=True)
class ParamFit:
    """One parameter: start, fitted value, bounds, formal standard error, identified or why not."""

    name: str
    start: float
    value: float
    bounds: tuple[float, float]
    identified: bool
    stderr: float = math.nan
    note: str = ''


@dataclass(frozen=True)
class CalibrationResult:
    """The fit; ``params`` are what to write (a speed limit not identified is 0: rated)."""

    data: CalibrationData
    params: TwinParams
    fits: tuple[ParamFit, ...]
    #: (label, divergence): before and after at the fit's rate, then at the twin's.
    rows: tuple[tuple[str, Divergence], ...]
    friction_fitted: bool
    correlation: float
    evaluations: int
    runtime: float
    options: FitOptions
    success: bool
    reason: str = ''


def divergence(data: CalibrationData, rep: Replay) -> Divergence:
    """Compare a replay with the measurement inside the window."""
    mask = data.in_window
    t, meas = data.state_t[mask], data.states[mask]
    sim = rep.joints_at(t)
    err = sim - meas
    dt = float(np.median(np.diff(t)))
    lag = estimate_lag(t, np.nan_to_num(meas), rep.t, rep.positions, dt, 0.3)
    fwd = None
    if data.odom_t is not None and data.odom_forward is not None:
        inside = (data.odom_t >= data.start) & (data.odom_t <= data.end)
        e = np.interp(data.odom_t[inside], rep.t, rep.forward) - data.odom_forward[inside]
        fwd = float(np.sqrt(np.mean(e ** 2))) if e.size else None
    return Divergence(np.sqrt(np.nanmean(err ** 2, axis=0)), float(np.sqrt(np.nanmean(err ** 2))),
                      float(np.nanmax(np.abs(err))), lag, fwd)


def _residuals(data: CalibrationData, rep: Replay, odom_weight: float) -> np.ndarray:
    mask = data.in_window
    r: np.ndarray = np.nan_to_num(rep.joints_at(data.state_t[mask]) - data.states[mask]).ravel()
    if odom_weight > 0 and data.odom_t is not None and data.odom_forward is not None:
        inside = (data.odom_t >= data.start) & (data.odom_t <= data.end)
        e = np.interp(data.odom_t[inside], rep.t, rep.forward) - data.odom_forward[inside]
        r = np.concatenate([r, odom_weight * e])
    return r


def _measured_peak_speed(data: CalibrationData) -> float:
    mask = data.in_window
    t, q = data.state_t[mask], np.nan_to_num(data.states[mask])
    span = 2  # central difference over ±2 samples: quantisation noise / 4
    v = (q[2 * span:] - q[:-2 * span]) / (t[2 * span:] - t[:-2 * span])[:, None]
    return float(np.max(np.abs(v)))


class _Objective:
    """Residuals of the servo parameters scaled to 0..1, counting replays."""

    def __init__(self, data: CalibrationData, base: TwinParams, settings: ReplaySettings) -> None:
        self.data, self.base, self.settings = data, base, settings
        self.evaluations = 0
        self.lo = np.array([BOUNDS[n][0] for n in SERVO])
        self.hi = np.array([BOUNDS[n][1] for n in SERVO])

    def params(self, xs: np.ndarray) -> TwinParams:
        x = self.lo + np.clip(xs, 0.0, 1.0) * (self.hi - self.lo)
        return replace(self.base, **{n: float(v) for n, v in zip(SERVO, x, strict=True)})

    def scaled(self, p: TwinParams) -> np.ndarray:
        x = np.array([getattr(p, n) for n in SERVO])
        scaled: np.ndarray = np.clip((x - self.lo) / (self.hi - self.lo), 0.0, 1.0)
        return scaled

    def count(self) -> None:
        """Count a replay made outside the objective."""
        self.evaluations += 1

    def __call__(self, xs: np.ndarray) -> np.ndarray:
        self.count()
        return _residuals(self.data, replay(self.data, self.params(xs), self.settings), 0.0)


def _stage_servo(obj: _Objective, start: TwinParams, max_nfev: int
                 ) -> tuple[TwinParams, np.ndarray, np.ndarray, bool, str]:
    best, best_cost = start, math.inf
    for tau, lag in itertools.product(*GRID.values()):
        p = replace(start, servo_time_constant=tau, servo_delay=lag)
        cost = float(np.sum(obj(obj.scaled(p)) ** 2))
        if cost < best_cost:
            best, best_cost = p, cost
    fit = least_squares(obj, obj.scaled(best), bounds=(0.0, 1.0), diff_step=2e-3,
                        loss='soft_l1', f_scale=0.01, max_nfev=max_nfev, x_scale=1.0,
                        ftol=1e-4, xtol=1e-4, gtol=1e-6)
    return obj.params(fit.x), fit.jac, fit.fun, bool(fit.success), str(fit.message)


def _speed_limit_matters(obj: _Objective, p: TwinParams, res: np.ndarray) -> tuple[bool, float]:
    """Whether the rated speed fits clearly worse; and the twin's peak speed at the rated one."""
    obj.count()
    rep = replay(obj.data, replace(p, servo_max_speed=0.0), obj.settings)
    cost_rated = float(np.sum(_residuals(obj.data, rep, 0.0) ** 2))
    return cost_rated > BINDING * float(res @ res) + 1e-12, rep.peak_speed()


def _servo_fits(obj: _Objective, start: TwinParams, p: TwinParams, jac: np.ndarray,
                res: np.ndarray, binding: bool, peak: float) -> tuple[list[ParamFit], float]:
    keep = [0, 1, 2] if binding else [0, 1]
    j = jac[:, keep]
    dof = max(res.size - len(keep), 1)
    stderr = np.full(3, math.nan)
    corr = math.nan
    try:
        cov = np.linalg.inv(j.T @ j) * float(res @ res) / dof
        stderr[keep] = np.sqrt(np.diag(cov)) * (obj.hi - obj.lo)[keep]
        corr = float(cov[0, 1] / math.sqrt(cov[0, 0] * cov[1, 1]))
    except np.linalg.LinAlgError:
        pass
    fits = []
    for i, name in enumerate(SERVO):
        ok = i in keep
        note = '' if ok else (f'not reached: at the rated speed the twin peaks at {peak:.2f} '
                              'rad/s and fits as well; written as 0 (rated)')
        fits.append(ParamFit(name, getattr(start, name), getattr(p, name), BOUNDS[name], ok,
                             float(stderr[i]), note))
    return fits, corr


def _stage_friction(data: CalibrationData, p: TwinParams, options: FitOptions,
                    count: Callable[[], None]) -> tuple[TwinParams, ParamFit]:
    seen: dict[float, float] = {}

    def cost(mu: float) -> float:
        count()
        rep = replay(data, replace(p, surface=float(mu)), options.twin)
        seen[float(mu)] = float(rep.forward[-1])
        return float(np.sum(_residuals(data, rep, options.odom_weight) ** 2))

    lo, hi = BOUNDS['surface']
    fit = minimize_scalar(cost, bounds=(lo, hi), method='bounded',
                          options={'xatol': 0.01, 'maxiter': 12})
    spread = max(seen.values()) - min(seen.values())
    identified = spread > 1e-3
    note = (f'displacement over the window spans {spread * 100:.2f} cm across the μ tried'
            + ('' if identified else ': too little to identify μ'))
    mu = float(fit.x) if identified else p.surface
    return replace(p, surface=mu), ParamFit('surface', p.surface, mu, (lo, hi), identified,
                                            note=note)


def calibrate(data: CalibrationData, options: FitOptions = FitOptions()) -> CalibrationResult:
    """Fit the twin to ``data``; a result object, ``success`` False with the reason if not."""
    t0 = time.perf_counter()
    start = TwinParams(surface=ground_mu(options.surface))
    speed0 = float(np.clip(_measured_peak_speed(data), *BOUNDS['servo_max_speed']))
    obj = _Objective(data, replace(start, servo_max_speed=speed0), options.replay)
    p, jac, res, ok, message = _stage_servo(obj, replace(start, servo_max_speed=speed0),
                                            options.max_evaluations)
    fits, corr = _servo_fits(obj, start, p, jac, res, *_speed_limit_matters(obj, p, res))
    if not fits[2].identified:
        p = replace(p, servo_max_speed=0.0)
    friction = options.fit_friction and data.odom_t is not None
    if friction:
        p, mu_fit = _stage_friction(data, p, options, obj.count)
    else:
        mu_fit = ParamFit('surface', start.surface, start.surface, BOUNDS['surface'], False,
                          note='not fitted: no odometry of the robot in the bag; joint angles '
                               'alone barely depend on μ (docs/bags.md)')
    rows = tuple((f'{label} ({s.physics_rate:g} Hz)', divergence(data, replay(data, q, s)))
                 for s in (options.replay, options.twin) for label, q in (('before', start),
                                                                          ('after', p)))
    return CalibrationResult(data, p, (*fits, mu_fit), rows, bool(friction and mu_fit.identified),
                             corr, obj.evaluations + 4, time.perf_counter() - t0, options, ok,
                             '' if ok else message)
