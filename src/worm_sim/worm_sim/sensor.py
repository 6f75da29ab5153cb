"""
The head's ultrasonic range sensor: a cone of rays cast from ``range_link``.

The rays are fixed in ``range_link``'s frame and cast in one batch by the world
(:meth:`World.cast_rays`, which has PyBullet transform them). Hits on the ground
and on the robot itself are masked (a 15° cone a few cm above the floor would otherwise read the
floor forever). The reading follows sensor_msgs/Range and REP 117: the nearest echo [m], +inf when
nothing is within ``max_range``, −inf when the echo is closer than ``min_range``.
"""

from __future__ import annotations

import colorsys
from dataclasses import dataclass
from enum import IntEnum
import math

import numpy as np

from worm_sim.errors import SimConfigError
from worm_sim.world import World


__all__ = ['RadiationType', 'RangeReading', 'RangeSensor', 'RangeSensorConfig', 'cone_directions',
           'nearness_colour']


class RadiationType(IntEnum):
    """sensor_msgs/Range radiation types."""

    ULTRASOUND = 0
    INFRARED = 1


@dataclass(frozen=True)
class RangeSensorConfig:
    """Beam and timing; defaults are an HC-SR04-like ultrasonic sensor."""

    #: Full cone angle [rad].
    field_of_view: float = math.radians(15.0)
    ray_count: int = 16
    min_range: float = 0.02
    max_range: float = 4.0
    #: Update rate [Hz].
    rate: float = 20.0
    #: Mount offset [m] and pitch [rad] (positive looks down, about +y) relative to range_link.
    mount_xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)
    mount_pitch: float = 0.0
    #: Gaussian range noise σ [m], drawn from the world's seeded generator; 0 for none.
    noise: float = 0.0

    def __post_init__(self) -> None:
        checks = [
            (0 < self.field_of_view < math.pi, f'field_of_view {self.field_of_view} rad'
             ' must be in (0, π)'),
            (1 <= self.ray_count <= 1024, f'ray_count {self.ray_count} must be 1..1024'),
            (0 <= self.min_range < self.max_range and math.isfinite(self.max_range),
             f'need 0 <= min_range ({self.min_range}) < max_range ({self.max_range})'),
            (math.isfinite(self.rate) and self.rate > 0, f'rate {self.rate} Hz must be > 0'),
            (math.isfinite(self.noise) and self.noise >= 0, f'noise {self.noise} must be >= 0'),
            (len(self.mount_xyz) == 3 and all(math.isfinite(v) for v in self.mount_xyz),
             f'mount_xyz {self.mount_xyz} must be three finite numbers'),
        ]
        for ok, msg in checks:
            if not ok:
                raise SimConfigError(f'range sensor: {msg}')


@dataclass(frozen=True)
class RangeReading:
    """One measurement, ready for sensor_msgs/Range; ``ray_ranges`` has +inf for misses."""

    range: float
    field_of_view: float
    min_range: float
    max_range: float
    radiation_type: RadiationType
    ray_ranges: tuple[float, ...]


def cone_directions(field_of_view: float, count: int) -> np.ndarray:
    """
    Unit ray directions (count × 3) filling a cone about +x of full angle ``field_of_view``.

    One ray on the axis, then about two thirds of the rest on the rim (the envelope) and the
    remainder on a ring at half the cone angle.
    """
    half = field_of_view / 2.0
    rim = math.ceil(2 * (count - 1) / 3)
    rings = [(half, rim), (half / 2.0, count - 1 - rim)]
    dirs = [(1.0, 0.0, 0.0)]
    for angle, n in rings:
        for k in range(n):
            phi = 2 * math.pi * k / n
            dirs.append((math.cos(angle), math.sin(angle) * math.cos(phi),
                         math.sin(angle) * math.sin(phi)))
    return np.array(dirs[:count])


def nearness_colour(range_m: float, min_range: float, max_range: float) -> tuple[float, ...]:
    """RGB of a reading: white for no echo, red (far) through the spectrum to violet (near)."""
    if not math.isfinite(range_m):
        return (1.0, 1.0, 1.0) if range_m > 0 else colorsys.hsv_to_rgb(0.8, 1.0, 1.0)
    f = min(max((range_m - min_range) / (max_range - min_range), 0.0), 1.0)
    return colorsys.hsv_to_rgb(0.8 * (1.0 - f), 1.0, 1.0)


class RangeSensor:
    """Casts the cone in ``world`` and, in the GUI, draws it (thesis Figure 6.18)."""

    def __init__(self, world: World, config: RangeSensorConfig | None = None,
                 seed: int = 0) -> None:
        """Attach to ``world``'s ``range_link``; ``seed`` drives the range noise."""
        self.world = world
        self.config = cfg = config or RangeSensorConfig()
        c, s = math.cos(cfg.mount_pitch), math.sin(cfg.mount_pitch)
        rot = np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
        self._dirs = cone_directions(cfg.field_of_view, cfg.ray_count) @ rot.T
        origin = np.array(cfg.mount_xyz, dtype=float)
        self._from = np.tile(origin, (cfg.ray_count, 1)).tolist()
        self._to = (origin + cfg.max_range * self._dirs).tolist()
        self._origin = origin
        self._rng = np.random.default_rng(seed)
        self._lines: list[int] = []
        self._masked = {world.ground, world.body}

    def read(self) -> RangeReading:
        """Cast the rays now and return the reading."""
        cfg, w = self.config, self.world
        hits = w.cast_rays(self._from, self._to, w.range_link)
        rays = tuple(fraction * cfg.max_range if body >= 0 and body not in self._masked
                     else math.inf for body, fraction in hits)
        nearest = min(rays)
        if math.isfinite(nearest) and cfg.noise > 0:
            nearest = max(nearest + float(self._rng.normal(0.0, cfg.noise)), 0.0)
        if nearest < cfg.min_range:
            nearest = -math.inf
        elif nearest > cfg.max_range:
            nearest = math.inf
        reading = RangeReading(nearest, cfg.field_of_view, cfg.min_range, cfg.max_range,
                               RadiationType.ULTRASOUND, rays)
        if w.physics.gui:
            self.draw(reading)
        return reading

    def draw(self, reading: RangeReading) -> None:
        """Draw the rays as an envelope coloured by nearness (no-op without a GUI)."""
        cfg, w = self.config, self.world
        colour = list(nearness_colour(reading.range, cfg.min_range, cfg.max_range))
        length = [r if math.isfinite(r) else cfg.max_range for r in reading.ray_ranges]
        ends = self._origin + np.array(length)[:, None] * self._dirs
        for i, end in enumerate(ends):
            item = self._lines[i] if i < len(self._lines) else -1
            line = w.draw_line(self._origin.tolist(), end.tolist(), colour, 1.5, w.range_link,
                               replace=item)
            if i < len(self._lines):
                self._lines[i] = line  # the same id when PyBullet replaced the line in place
            else:
                self._lines.append(line)
