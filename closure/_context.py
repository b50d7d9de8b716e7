"""Per-check state: the inputs in both number systems, and the filter's counts.

Before anything else the points are scaled by one power of two and each
normal by its own (both exact, checked), so that the float filter works on
numbers near 1 whatever the input's scale. Verdicts are invariant under
these scalings; certificates are mapped back (`point_scale`).
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np

from .contact import Grasp
from .filtered import AF, Stats
from .surd import Field, exact_sign

__all__ = ["Ctx", "STATS"]

#: Cumulative filter counts over every check in this process (a debug counter).
STATS = Stats()


def _pow2_scale(a: np.ndarray) -> tuple[np.ndarray, float]:
    """a * 2**k with max |a| in [0.5, 1), if exact; else (a, 1.0)."""
    m = float(np.max(np.abs(a)))
    if m == 0.0:
        return a, 1.0
    k = -math.frexp(m)[1]
    s = math.ldexp(1.0, k)
    if not math.isfinite(s):
        return a, 1.0
    b = a * s
    if np.all(np.isfinite(b)) and np.array_equal(b / s, a):
        return b, s
    return a, 1.0


class Ctx:
    def __init__(self, grasp: Grasp):
        self.grasp = grasp
        self.dim = grasp.dim
        c, self.point_scale = _pow2_scale(grasp.points)
        n = np.array([_pow2_scale(row)[0] for row in grasp.normals])
        self.c = c
        self.n = n
        self.mu = grasp.mu
        self.stats = Stats()
        self.field = Field()
        self.cf = [[AF(float(x)) for x in row] for row in c]
        self.nf = [[AF(float(x)) for x in row] for row in n]
        self.muf = [AF(float(x)) for x in self.mu]
        self._exact = None

    @property
    def exact(self):
        """(points, normals, mu) as Fractions of the scaled floats."""
        if self._exact is None:
            self._exact = (
                [[Fraction(float(x)) for x in row] for row in self.c],
                [[Fraction(float(x)) for x in row] for row in self.n],
                [Fraction(float(x)) for x in self.mu],
            )
        return self._exact

    def sign(self, approx: AF, exact_value) -> int:
        """Sign of a predicate: the float bound decides, else `exact_value()`."""
        s = approx.sign()
        if s is None:
            self.stats.exact += 1
            return exact_sign(exact_value())
        self.stats.decided += 1
        return s

    def finish(self) -> None:
        STATS.add(self.stats)
