"""
Closed-loop simulation of a law on the joint model (torque mode) or on servo models (servo mode).

Torque mode integrates ``ẋ = f(x) = (q̇, M⁻¹(u − h))`` with backward Euler (Newton iterations,
J by finite differences) because the robot's links have
inertias of ~1e-4 kg·m² against 0.5 N·m·s/rad of damping and K_v = 4, time constants of tens of
microseconds that an explicit step at 1 ms cannot follow. ``hold='continuous'`` evaluates the
law's direct terms (P, velocity, sliding surface) on the continuous state and samples its memory
(integral, fractional history) every dt, as a fast or analogue controller would (and as a MATLAB
ODE right-hand side does); ``hold='zoh'`` holds the law's output for dt, as a digital
controller sampling at 1/dt does.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from worm_control.dynamics.joint_model import JointModel
from worm_control.errors import ConfigError
from worm_control.laws.base import check_dt, Law, LawInput
from worm_control.servo_model import ServoModel


__all__ = ['Trajectory', 'implicit_euler_step', 'simulate_servo', 'simulate_torque']

_DIVERGED = 1e3   # |q| [rad] or |q̇| [rad/s] beyond which a run is called diverged


@dataclass(frozen=True)
class Trajectory:
    """Samples of one run: time (K,), positions, velocities and law outputs u (K, N)."""

    law: str
    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    u: np.ndarray
    target: np.ndarray
    diverged: bool


def _jacobian(f: Callable[[np.ndarray], np.ndarray],
              y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """f(y) and its forward-difference Jacobian from one batched call."""
    h = 1e-7 * (1.0 + np.abs(y))
    values = f(np.vstack([y, y + np.diag(h)]))
    return values[0], ((values[1:] - values[0]) / h[:, None]).T


def _newton(f: Callable[[np.ndarray], np.ndarray], x: np.ndarray, dt: float, tol: float,
            max_iter: int) -> tuple[np.ndarray, bool]:
    """Solve y = x + dt f(y) by Newton's method from y = x; return (y, converged)."""
    y = x.copy()
    fy, jac = _jacobian(f, y)
    eye = np.eye(x.size)
    for _ in range(max_iter):
        y = y - np.linalg.solve(eye - dt * jac, y - x - dt * fy)
        fy = f(y[None, :])[0]
        if np.max(np.abs(y - x - dt * fy) / (1.0 + np.abs(y))) <= tol:
            return y, True
        fy, jac = _jacobian(f, y)
    return y, False


def implicit_euler_step(f: Callable[[np.ndarray], np.ndarray], x: np.ndarray, dt: float,
                        tol: float = 1e-7, max_iter: int = 6, depth: int = 8) -> np.ndarray:
    """
    Advance ẋ = f(x) by ``dt`` with backward Euler, ``y = x + dt f(y)``, solved by Newton.

    ``f`` maps a batch (B, D) to (B, D). Where Newton does not converge in ``max_iter``
    iterations (kinks of saturations, a sliding-mode boundary layer crossed within the step) the
    step is split in two halves, recursively down to dt / 2^depth.
    """
    y, ok = _newton(f, x, dt, tol, max_iter)
    if ok or depth == 0:
        return y
    half = implicit_euler_step(f, x, dt / 2, tol, max_iter, depth - 1)
    return implicit_euler_step(f, half, dt / 2, tol, max_iter, depth - 1)


def _record(law: Law, t: list[float], xs: list[np.ndarray], us: list[np.ndarray],
            target: np.ndarray, n: int, diverged: bool) -> Trajectory:
    x = np.array(xs)
    return Trajectory(law.name, np.array(t), x[:, :n], x[:, n:], np.array(us),
                      target.copy(), diverged)


def _bad(x: np.ndarray) -> bool:
    return not (np.all(np.isfinite(x)) and np.max(np.abs(x)) < _DIVERGED)


def _rhs(law: Law, model: JointModel, target: np.ndarray, dt: float,
         held: np.ndarray | None) -> Callable[[np.ndarray], np.ndarray]:
    """f(x) of the closed loop: the law on the state (``held`` None) or a held command."""
    n = model.n
    zero = np.zeros(n)

    def f(batch: np.ndarray) -> np.ndarray:
        q, qd = batch[:, :n], batch[:, n:]
        if held is None:
            tau = law.output(LawInput(target, zero, q, qd), dt).u
        else:
            tau = np.broadcast_to(held, q.shape)
        return np.hstack([qd, model.forward(q, qd, tau)])
    return f


def simulate_torque(law: Law, model: JointModel, target: np.ndarray, duration: float, dt: float,
                    q0: np.ndarray | None = None, hold: str = 'continuous') -> Trajectory:
    """Step response of ``law`` driving ``model`` from rest at ``q0`` (default 0) to ``target``."""
    if hold not in ('continuous', 'zoh'):
        raise ConfigError(f"hold {hold!r} must be 'continuous' or 'zoh'")
    dt = check_dt(dt)
    n = model.n
    target = np.asarray(target, float)
    x = np.concatenate([np.zeros(n) if q0 is None else np.asarray(q0, float), np.zeros(n)])
    law.reset()
    continuous = _rhs(law, model, target, dt, None)
    t, xs, us = [0.0], [x], []
    diverged = False
    for k in range(int(round(duration / dt))):
        sample = LawInput(target, np.zeros(n), x[:n], x[n:])
        u = law.output(sample, dt).u
        us.append(u)
        f = continuous if hold == 'continuous' else _rhs(law, model, target, dt, u)
        x = implicit_euler_step(f, x, dt)
        law.commit(sample, dt)
        if _bad(x):
            diverged = True
            break
        t.append((k + 1) * dt)
        xs.append(x)
    if not diverged:
        us.append(law.output(LawInput(target, np.zeros(n), x[:n], x[n:]), dt).u)
    return _record(law, t, xs, us[:len(xs)], target, n, diverged)


def simulate_servo(law: Law, servo: ServoModel, target: np.ndarray, duration: float, dt: float,
                   limits: np.ndarray) -> Trajectory:
    """
    Servo-mode step response: the law commands ``θ_d + u`` every dt, clamped to ``limits``.

    The law sees the quantised read-back and its backward-difference velocity; ``limits`` is
    (N, 2) [rad]; the servos follow the command between samples.
    """
    dt = check_dt(dt)
    target = np.asarray(target, float)
    n = target.size
    zero = np.zeros(n)
    law.reset()
    previous = servo.measured()
    t, xs, us = [], [], []
    for k in range(int(round(duration / dt)) + 1):
        measured = servo.measured()
        velocity = (measured - previous) / dt
        previous = measured
        out = law.step(LawInput(target, zero, measured, velocity), dt)
        command = np.clip(target + out.u, limits[:, 0], limits[:, 1])
        t.append(k * dt)
        xs.append(np.concatenate([servo.q, servo.qd]))
        us.append(out.u)
        servo.step(command, dt)
    return _record(law, t, xs, us, target, n, False)
