"""
A small Clifford (geometric) algebra on numpy arrays, enough for rotors and motors.

A multivector of an algebra with ``n`` basis vectors is an array of ``2**n`` coefficients indexed
by blade bitmask (bit ``k`` set means basis vector ``e_{k+1}`` is a factor, in increasing order).
``G(3,0,0)`` (metric ``(1, 1, 1)``) holds the rotors of chapter 3; ``G(3,0,1)`` (metric
``(1, 1, 1, 0)``, ``e4`` the null vector the thesis calls ``e_4``) holds the motors.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import NDArray


__all__ = ['Algebra', 'Multivector', 'G3', 'G301']

FloatArray = NDArray[np.float64]


def _reorder_sign(a: int, b: int) -> int:
    """Sign of the permutation that sorts the factors of blade ``a`` times blade ``b``."""
    swaps = 0
    a >>= 1
    while a:
        swaps += bin(a & b).count('1')
        a >>= 1
    return -1 if swaps & 1 else 1


class Algebra:
    """A real Clifford algebra given the squares of its basis vectors."""

    def __init__(self, metric: Sequence[float]) -> None:
        self.metric = tuple(float(m) for m in metric)
        self.n = len(self.metric)
        self.size = 1 << self.n
        idx = np.arange(self.size)
        self._blade = idx[:, None] ^ idx[None, :]
        sign = np.empty((self.size, self.size))
        for a in range(self.size):
            for b in range(self.size):
                s = float(_reorder_sign(a, b))
                for k in range(self.n):
                    if (a & b) >> k & 1:
                        s *= self.metric[k]
                sign[a, b] = s
        self._sign = sign
        grades = np.array([bin(i).count('1') for i in range(self.size)])
        self.grades = grades
        self._reverse = np.where((grades * (grades - 1) // 2) % 2 == 0, 1.0, -1.0)

    @cached_property
    def _names(self) -> dict[str, int]:
        names = {'1': 0}
        for i in range(1, self.size):
            names['e' + ''.join(str(k + 1) for k in range(self.n) if i >> k & 1)] = i
        return names

    def blade(self, name: str, value: float = 1.0) -> Multivector:
        """The blade ``name`` ('1', 'e1', 'e12', 'e124', ...; indices ascending) times value."""
        coeffs = np.zeros(self.size)
        coeffs[self._names[name]] = value
        return Multivector(self, coeffs)

    def vector(self, components: Sequence[float] | FloatArray) -> Multivector:
        """The grade-1 element sum(components[k] * e_{k+1})."""
        coeffs = np.zeros(self.size)
        for k, c in enumerate(components):
            coeffs[1 << k] = c
        return Multivector(self, coeffs)

    def product(self, x: FloatArray, y: FloatArray) -> FloatArray:
        """Geometric product of two coefficient arrays."""
        out = np.zeros(self.size)
        np.add.at(out, self._blade, self._sign * np.outer(x, y))
        return out


@dataclass(frozen=True, eq=False)
class Multivector:
    """An element of ``algebra`` with coefficient array ``coeffs`` (see module docstring)."""

    algebra: Algebra
    coeffs: FloatArray

    def __mul__(self, other: Multivector | float) -> Multivector:
        if isinstance(other, Multivector):
            return Multivector(self.algebra, self.algebra.product(self.coeffs, other.coeffs))
        return Multivector(self.algebra, self.coeffs * float(other))

    def __rmul__(self, other: float) -> Multivector:
        return Multivector(self.algebra, self.coeffs * float(other))

    def __add__(self, other: Multivector | float) -> Multivector:
        if isinstance(other, Multivector):
            return Multivector(self.algebra, self.coeffs + other.coeffs)
        coeffs = self.coeffs.copy()
        coeffs[0] += float(other)
        return Multivector(self.algebra, coeffs)

    __radd__ = __add__

    def __sub__(self, other: Multivector) -> Multivector:
        return Multivector(self.algebra, self.coeffs - other.coeffs)

    def __rsub__(self, other: float) -> Multivector:
        return -self + float(other)

    def __neg__(self) -> Multivector:
        return Multivector(self.algebra, -self.coeffs)

    def __invert__(self) -> Multivector:
        """Reverse ``~X``: the order of every blade's factors reversed."""
        return Multivector(self.algebra, self.coeffs * self.algebra._reverse)

    def __getitem__(self, name: str) -> float:
        return float(self.coeffs[self.algebra._names[name]])

    def grade(self, k: int) -> Multivector:
        """The grade-``k`` part."""
        return Multivector(self.algebra, np.where(self.algebra.grades == k, self.coeffs, 0.0))

    def sandwich(self, x: Multivector) -> Multivector:
        """``self * x * ~self``: the versor action of a rotor or motor on ``x``."""
        return self * x * ~self


#: Euclidean 3-D space; its even part G3+ holds the rotors.
G3 = Algebra((1.0, 1.0, 1.0))
#: Degenerate algebra with e4² = 0; its even part G+(3,0,1) is the motor algebra.
G301 = Algebra((1.0, 1.0, 1.0, 0.0))
