"""
Per-link parameters of the fixed-base planar chain that both dynamics models share.

The chain is the robot with its head link (``link_1``) held fixed: moving link ``p`` (1..N) is the
robot's ``link_{p+1}``, turning about joint ``p`` at its headward end. Every link extends along −x
of its frame for its length ``l_p``; its centre of mass sits ``c_p`` along the link from that
joint, and ``I_p`` is its moment of inertia about the y axis through the centre of mass.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np

from worm_control.errors import ModelError
from worm_description.robot import RobotParameters


__all__ = ['ChainParameters']


def _positive(name: str, values: tuple[float, ...], allow_zero: bool = False) -> None:
    for i, v in enumerate(values):
        ok = math.isfinite(v) and (v >= 0 if allow_zero else v > 0)
        if not ok:
            bound = '>= 0' if allow_zero else '> 0'
            raise ModelError(f'{name}[{i}] = {v} must be finite and {bound}')


@dataclass(frozen=True)
class ChainParameters:
    """Masses m_p [kg], lengths l_p [m], centre-of-mass distances c_p [m], inertias I_p [kg·m²]."""

    masses: tuple[float, ...]
    lengths: tuple[float, ...]
    coms: tuple[float, ...]
    inertias: tuple[float, ...]
    gravity: float = 9.81

    def __post_init__(self) -> None:
        n = len(self.masses)
        if n == 0:
            raise ModelError('a chain needs at least one moving link')
        for name in ('lengths', 'coms', 'inertias'):
            if len(getattr(self, name)) != n:
                raise ModelError(
                    f'{name} has {len(getattr(self, name))} values for {n} links')
        _positive('masses', self.masses)
        _positive('lengths', self.lengths)
        _positive('coms', self.coms, allow_zero=True)
        _positive('inertias', self.inertias, allow_zero=True)
        if not (math.isfinite(self.gravity) and self.gravity >= 0):
            raise ModelError(f'gravity {self.gravity} must be finite and >= 0')

    @property
    def n(self) -> int:
        """Number of moving links (= joints) N."""
        return len(self.masses)

    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(m, l, c, I)`` as float arrays of length N."""
        return (np.asarray(self.masses, float), np.asarray(self.lengths, float),
                np.asarray(self.coms, float), np.asarray(self.inertias, float))

    @classmethod
    def uniform_rods(cls, n: int, mass: float, length: float,
                     gravity: float = 9.81) -> ChainParameters:
        """N identical slender rods: c = l/2, I = m l²/12 (the thesis' assumption under 4.5)."""
        return cls((mass,) * n, (length,) * n, (length / 2,) * n,
                   (mass * length ** 2 / 12,) * n, gravity)

    @classmethod
    def from_robot(cls, robot: RobotParameters, gravity: float | None = None) -> ChainParameters:
        """
        The robot with its head link fixed: links 2..N+1 of ``robot`` move.

        Each link is a box of ``link.size`` (a, b, c) centred at half the pitch, so
        ``I = m (a² + c²) / 12`` about y, as in the URDF that worm_sim generates.
        """
        moving = robot.links[1:]
        n, pitch = len(moving), robot.pitch
        return cls(tuple(k.mass for k in moving), (pitch,) * n, (pitch / 2,) * n,
                   tuple(k.mass * (k.size[0] ** 2 + k.size[2] ** 2) / 12 for k in moving),
                   robot.gravity if gravity is None else gravity)
