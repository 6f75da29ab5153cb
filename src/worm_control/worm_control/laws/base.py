"""
What every control law shares: its input, its output with named components, gain checks.

A law maps the desired and measured joint state to a command ``u`` per joint, vectorised over the
joints (last axis; leading axes broadcast). ``output(x, dt)`` is pure: it reads the law's memory
(integral, fractional history) and returns what ``step`` would; ``commit(x, dt)`` advances the
memory; ``step`` does both. Errors follow the thesis: e = θ_d − θ, ė = θ̇_d − θ̇.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
import math
from typing import ClassVar

import numpy as np

from worm_control.errors import ConfigError, InputError


__all__ = ['Gain', 'IntegratingLaw', 'Law', 'LawInput', 'LawOutput', 'check_dt', 'per_joint',
           'sat']

#: A gain or limit as given: one value for every joint, or one per joint.
Gain = float | tuple[float, ...]


def per_joint(value: float | tuple[float, ...] | list[float] | np.ndarray, n: int, name: str,
              positive: bool = False) -> np.ndarray:
    """A gain or limit as ``n`` values: a scalar is repeated; NaN, < 0 or a wrong size raise."""
    arr = np.asarray(value, float)
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    if arr.shape != (n,):
        raise ConfigError(f'{name} needs 1 or {n} values, got {value!r}')
    bad = ~np.isfinite(arr) | ((arr <= 0) if positive else (arr < 0))
    if np.any(bad):
        i = int(np.argmax(bad))
        bound = '> 0' if positive else '>= 0'
        raise ConfigError(f'{name}[{i}] = {arr[i]} must be finite and {bound}')
    return arr


def check_dt(dt: float) -> float:
    """Return ``dt`` if it is finite and > 0, else raise InputError."""
    if not (math.isfinite(dt) and dt > 0):
        raise InputError(f'dt {dt} must be finite and > 0')
    return float(dt)


def sat(x: np.ndarray) -> np.ndarray:
    """Unit saturation: x inside [−1, 1], sign(x) outside."""
    return np.asarray(np.clip(x, -1.0, 1.0))


@dataclass(frozen=True)
class LawInput:
    """Desired position, velocity (, acceleration) and measured position, velocity [rad, rad/s]."""

    q_des: np.ndarray
    qd_des: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd_des: np.ndarray | None = None

    @property
    def error(self) -> np.ndarray:
        """Position error e = θ_d − θ."""
        return np.asarray(np.subtract(self.q_des, self.q), float)

    @property
    def error_rate(self) -> np.ndarray:
        """Velocity error ė = θ̇_d − θ̇ from the given velocities (never a difference of e)."""
        return np.asarray(np.subtract(self.qd_des, self.qd), float)


@dataclass(frozen=True)
class LawOutput:
    """Command ``u`` after the output limit, its unlimited value and named components per joint."""

    u: np.ndarray
    raw: np.ndarray
    components: dict[str, np.ndarray]

    @property
    def saturated(self) -> np.ndarray:
        """Per joint: the output limit cut the command."""
        return np.asarray(self.u != self.raw)


class Law(ABC):
    """Base of the PD, PID, fractional PID and sliding-mode laws."""

    name: ClassVar[str]
    components: ClassVar[tuple[str, ...]]

    def __init__(self, n: int, output_limit: float | tuple[float, ...] | None = None) -> None:
        if n < 1:
            raise ConfigError(f'a law needs at least one joint, got n = {n}')
        self.n = n
        self.limit = None if output_limit is None else per_joint(
            output_limit, n, 'output_limit', positive=True)

    def reset(self) -> None:  # noqa: B027 - a memoryless law has nothing to forget
        """Forget the memory (integral, history)."""

    def _finish(self, parts: dict[str, np.ndarray], total: np.ndarray) -> LawOutput:
        u = total if self.limit is None else np.clip(total, -self.limit, self.limit)
        return LawOutput(u=u, raw=total, components=parts)

    @abstractmethod
    def output(self, x: LawInput, dt: float) -> LawOutput:
        """The command for input ``x`` over a step ``dt`` [s]; does not change the memory."""

    def commit(self, x: LawInput, dt: float) -> None:  # noqa: B027 - memoryless by default
        """Advance the memory by the sample ``x`` taken over ``dt``."""

    def step(self, x: LawInput, dt: float) -> LawOutput:
        """``output`` then ``commit``: one control period."""
        dt = check_dt(dt)
        out = self.output(x, dt)
        self.commit(x, dt)
        return out


class IntegratingLaw(Law):
    """Base of the laws with an integral term (PID, fractional PID): K_p, K_i, K_d, its limit."""

    def __init__(self, n: int, kp: Gain, ki: Gain, kd: Gain, output_limit: Gain | None = None,
                 integral_limit: Gain | None = None) -> None:
        super().__init__(n, output_limit)
        self.kp = per_joint(kp, n, 'kp')
        self.ki = per_joint(ki, n, 'ki')
        self.kd = per_joint(kd, n, 'kd')
        self.integral_limit = None if integral_limit is None else per_joint(
            integral_limit, n, 'integral_limit')
