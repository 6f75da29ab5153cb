"""
The controller's configuration: one frozen, validated dataclass and its update rule.

``ControllerConfig.create(robot, **values)`` fills joint names and limits from the robot and
turns scalar gains into one per joint; ``__post_init__`` refuses anything invalid with a
ConfigError naming the value. ``config.with_update(changes)`` is a copy with config-field
changes, validated the same way (the node's parameters map onto the fields in
:mod:`worm_control.controller_params`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, fields, replace
import math
from typing import Any

from worm_control.errors import ConfigError
from worm_description.robot import default_robot, RobotParameters


__all__ = ['ControllerConfig', 'LAW_NAMES', 'MODES', 'PER_JOINT']

LAW_NAMES = ('pd', 'pid', 'fpid', 'smc')
MODES = ('torque', 'servo')
#: Fields holding one value per joint (a scalar is accepted and repeated).
PER_JOINT = ('kp', 'kd', 'ki', 'lam', 'mu', 'beta', 'ks', 'output_limit', 'integral_limit')


def _finite(name: str, values: tuple[float, ...], low: float, strict: bool = False) -> None:
    for i, v in enumerate(values):
        if not (isinstance(v, (int, float)) and math.isfinite(v)
                and (v > low if strict else v >= low)):
            raise ConfigError(f'{name}[{i}] = {v!r} must be a finite number '
                              f'{">" if strict else ">="} {low}')


@dataclass(frozen=True)
class ControllerConfig:
    """Law, mode, per-joint gains and limits, staleness timeout and joint names."""

    joint_names: tuple[str, ...]
    joint_limits: tuple[tuple[float, float], ...]
    law: str = 'pd'
    mode: str = 'servo'
    kp: tuple[float, ...] = ()
    kd: tuple[float, ...] = ()
    ki: tuple[float, ...] = ()
    lam: tuple[float, ...] = ()
    mu: tuple[float, ...] = ()
    beta: tuple[float, ...] = ()
    ks: tuple[float, ...] = ()
    boundary: float = 0.01
    memory: int = 1000
    output_limit: tuple[float, ...] = ()
    integral_limit: tuple[float, ...] = ()
    stale_timeout: float = 0.5
    period: float = 0.02
    use_model: bool = True

    def __post_init__(self) -> None:
        n = len(self.joint_names)
        if n == 0 or len(set(self.joint_names)) != n or not all(
                isinstance(j, str) and j for j in self.joint_names):
            raise ConfigError(f'joint_names {self.joint_names!r} must be unique, non-empty names')
        if self.law not in LAW_NAMES:
            raise ConfigError(f'law {self.law!r} is not one of {", ".join(LAW_NAMES)}')
        if self.mode not in MODES:
            raise ConfigError(f'mode {self.mode!r} is not one of {", ".join(MODES)}')
        if len(self.joint_limits) != n or any(
                len(lim) != 2 or not all(math.isfinite(x) for x in lim) or lim[0] >= lim[1]
                for lim in self.joint_limits):
            raise ConfigError(f'joint_limits {self.joint_limits!r} must be {n} finite, '
                              'ordered (lower, upper) pairs')
        for name in PER_JOINT:
            values = getattr(self, name)
            if len(values) not in ((0, n) if name in ('output_limit', 'integral_limit') else (n,)):
                raise ConfigError(f'{name} has {len(values)} values for {n} joints: {values!r}')
            _finite(name, values, 0.0, strict=name == 'output_limit')
        if any(v > 2 for v in self.lam + self.mu):
            raise ConfigError(f'fractional orders lam {self.lam} and mu {self.mu} must be <= 2')
        self._scalars()

    def _scalars(self) -> None:
        if not (isinstance(self.memory, int) and not isinstance(self.memory, bool)
                and self.memory >= 2):
            raise ConfigError(f'memory {self.memory!r} must be an integer >= 2 samples')
        for name in ('stale_timeout', 'period'):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ConfigError(f'{name} {v!r} must be a finite number > 0')
        if not (isinstance(self.boundary, (int, float)) and math.isfinite(self.boundary)
                and self.boundary >= 0):
            raise ConfigError(f'boundary {self.boundary!r} must be a finite number >= 0')
        if not isinstance(self.use_model, bool):
            raise ConfigError(f'use_model {self.use_model!r} must be a bool')

    @property
    def n(self) -> int:
        """Number of joints."""
        return len(self.joint_names)

    @classmethod
    def create(cls, robot: RobotParameters | None = None, **values: Any) -> ControllerConfig:
        """Config with joint names and limits from ``robot``; scalar gains repeat per joint."""
        robot = robot or default_robot()
        values.setdefault('joint_names', robot.joint_names)
        values.setdefault('joint_limits', robot.limits())
        n = len(values['joint_names'])
        defaults = {'kp': 0.7, 'kd': 0.009, 'ki': 1.0, 'lam': 0.8, 'mu': 0.4, 'beta': 5.0,
                    'ks': 0.1}
        for key, v in defaults.items():
            values.setdefault(key, v)
        return cls(**_normalise(values, n))

    def with_update(self, changes: Mapping[str, Any]) -> ControllerConfig:
        """A copy with ``changes`` applied; raise ConfigError naming what is wrong."""
        known = {f.name for f in fields(self)}
        unknown = sorted(set(changes) - known)
        if unknown:
            raise ConfigError(f'unknown controller parameter(s): {", ".join(unknown)}')
        n = len(changes.get('joint_names', self.joint_names))
        return replace(self, **_normalise(dict(changes), n))


def _normalise(values: dict[str, Any], n: int) -> dict[str, Any]:
    """Scalars of per-joint fields → n-tuples; sequences → tuples; limits → tuple pairs."""
    out = dict(values)
    for key in PER_JOINT:
        if key not in out:
            continue
        v = out[key]
        if v is None:
            out[key] = ()
        elif isinstance(v, (int, float)) and not isinstance(v, bool):
            out[key] = (float(v),) * n
        else:
            out[key] = tuple(v)
    if 'joint_names' in out:
        out['joint_names'] = tuple(out['joint_names'])
    if 'joint_limits' in out:
        out['joint_limits'] = tuple(tuple(lim) for lim in out['joint_limits'])
    return out
