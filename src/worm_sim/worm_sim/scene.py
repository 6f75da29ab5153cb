"""
What the robot stands on and runs into: the ground surface and box obstacles.

A surface is a Table 6.2 preset (``worm_description.robot.SURFACES``) or any Coulomb μ; PyBullet
has a single sliding coefficient, so the world uses μk by default and μs as a sensitivity run.
A scene is a tuple of boxes (walls are long boxes), built from dataclasses, a dict or YAML.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
import math
from pathlib import Path
from typing import Any, Literal

import yaml  # type: ignore[import-untyped, unused-ignore]  # typed with types-PyYAML only

from worm_description.errors import ParameterError
from worm_description.robot import Surface
from worm_description.robot import surface as preset_surface
from worm_sim.errors import SceneError


__all__ = ['Box', 'FrictionUse', 'Scene', 'ground_mu', 'resolve_surface', 'wall']

FrictionUse = Literal['kinetic', 'static']
Vec3 = tuple[float, float, float]


def _vec3(value: Any, what: str) -> Vec3:
    try:
        x, y, z = (float(v) for v in value)
    except (TypeError, ValueError) as err:
        raise SceneError(f'{what} must be three numbers, got {value!r}') from err
    if not all(math.isfinite(v) for v in (x, y, z)):
        raise SceneError(f'{what} must be finite, got {value!r}')
    return (x, y, z)


@dataclass(frozen=True)
class Box:
    """A box obstacle: full ``size`` and centre ``position`` [m], ``yaw`` [rad] about z."""

    name: str
    size: Vec3
    position: Vec3
    yaw: float = 0.0
    #: 0 makes the box static; a positive mass lets the robot push it.
    mass: float = 0.0
    #: Box friction coefficient (PyBullet multiplies it with the robot's 1.0).
    mu: float = 0.5
    rgba: tuple[float, float, float, float] = (0.6, 0.6, 0.6, 1.0)

    def __post_init__(self) -> None:
        object.__setattr__(self, 'size', _vec3(self.size, f'box {self.name!r} size'))
        object.__setattr__(self, 'position', _vec3(self.position, f'box {self.name!r} position'))
        if not all(s > 0 for s in self.size):
            raise SceneError(f'box {self.name!r}: size {self.size} must be > 0')
        if not (self.mass >= 0 and self.mu >= 0 and math.isfinite(self.yaw)):
            raise SceneError(
                f'box {self.name!r}: mass {self.mass} and mu {self.mu} must be >= 0, '
                f'yaw {self.yaw} finite')


def wall(name: str, x: float, width: float = 1.0, height: float = 0.2,
         thickness: float = 0.02) -> Box:
    """A static wall across the robot's path whose near face is at ``x`` [m]."""
    return Box(name, (thickness, width, height), (x + thickness / 2, 0.0, height / 2))


@dataclass(frozen=True)
class Scene:
    """Obstacles placed in the world."""

    obstacles: tuple[Box, ...] = field(default_factory=tuple)

    def __post_init__(self) -> None:
        object.__setattr__(self, 'obstacles', tuple(self.obstacles))
        names = [b.name for b in self.obstacles]
        if len(set(names)) != len(names):
            raise SceneError(f'obstacle names must be unique: {names}')

    @classmethod
    def from_dict(cls, data: Mapping[str, Any] | None) -> Scene:
        """Build from ``{'obstacles': [{'name', 'size', 'position', ...}], 'walls': [...]}``."""
        data = dict(data or {})
        unknown = set(data) - {'obstacles', 'walls'}
        if unknown:
            raise SceneError(f'unknown scene key(s): {", ".join(sorted(unknown))}')
        boxes: list[Box] = []
        for i, item in enumerate(data.get('obstacles') or []):
            boxes.append(_build(Box, {'name': f'box_{i}', **item}, 'obstacle'))
        for i, item in enumerate(data.get('walls') or []):
            boxes.append(_build(wall, {'name': f'wall_{i}', **item}, 'wall'))
        return cls(tuple(boxes))

    @classmethod
    def from_yaml(cls, source: str | Path) -> Scene:
        """Build from YAML text or a ``.yaml`` file path."""
        text = Path(source).read_text(encoding='utf-8') if _is_path(source) else str(source)
        try:
            data = yaml.safe_load(text)
        except yaml.YAMLError as err:
            raise SceneError(f'scene YAML does not parse: {err}') from err
        if data is not None and not isinstance(data, Mapping):
            raise SceneError(f'scene YAML must be a mapping, got {type(data).__name__}')
        return cls.from_dict(data)


def _is_path(source: str | Path) -> bool:
    return isinstance(source, Path) or (
        '\n' not in source and source.endswith(('.yaml', '.yml')))


def _build(factory: Any, item: Mapping[str, Any], what: str) -> Box:
    try:
        box: Box = factory(**item)
    except TypeError as err:
        raise SceneError(f'{what} {dict(item)!r}: {err}') from err
    return box


def resolve_surface(value: str | float | Surface) -> Surface:
    """A preset name, a Surface, or a single μ (used as both μs and μk)."""
    if isinstance(value, Surface):
        return value
    if isinstance(value, str):
        try:
            return preset_surface(value)
        except ParameterError as err:
            raise SceneError(str(err)) from err
    mu = float(value)
    if not (math.isfinite(mu) and mu > 0):
        raise SceneError(f'surface mu {value!r} must be a finite number > 0')
    return Surface(f'mu={mu:g}', mu, mu)


def ground_mu(value: str | float | Surface, use: FrictionUse = 'kinetic') -> float:
    """The ground's PyBullet friction: the surface's μk (default) or μs."""
    s = resolve_surface(value)
    if use not in ('kinetic', 'static'):
        raise SceneError(f"friction use {use!r} must be 'kinetic' or 'static'")
    return s.mu_kinetic if use == 'kinetic' else s.mu_static
