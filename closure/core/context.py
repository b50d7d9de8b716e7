"""Per-check state: the inputs in both number systems, and the filter's counts.

Before anything else the points are scaled by one power of two and each
normal by its own (both exact: `_pow2_scale`), so that the float filter works
on numbers near 1 whatever the input's scale (subnormals included). Where
huge and tiny entries meet, the scaling stops where it would drop a bit, and
the filter, seeing overflow or underflow, leaves those signs to the exact
path. Verdicts are invariant under these scalings; certificates are mapped
back (`point_scale`, an exact Fraction).
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np

from closure.contact import Grasp
from closure.exact.expansion import xf_inputs
from closure.exact.filtered import AF, Stats
from closure.exact.predicate import filtered_sign
from closure.exact.surd import Field

__all__ = ["Ctx", "STATS"]

#: Cumulative filter counts over every check in this process (a debug counter).
STATS = Stats()


def _pow2_scale(a: np.ndarray) -> tuple[np.ndarray, Fraction]:
    """(a * 2**k, 2**k) with max |a * 2**k| as close to [0.5, 1) as an exact scaling allows.

    Exponents are applied with ldexp, never as a float 2**k: for subnormal
    inputs 2**k itself is not a float (k up to 1074 + 52). Scaling up is
    exact while nothing overflows; scaling down is exact while no entry
    loses a low bit, so k stops at the smallest entry's last bit (a row
    holding 1e160 and 1e-160 is scaled only as far as 1e-160 allows).
    The scale is returned as a Fraction (2**k need not be a float).
    """
    m = float(np.max(np.abs(a))) if a.size else 0.0
    if m == 0.0:
        return a, Fraction(1)
    k = -math.frexp(m)[1]
    if k < 0:
        # lowest set bit of each nonzero entry: x = mant * 2**(e - 53), mant odd after trimming
        low = min(_lowest_bit(float(x)) for x in np.abs(a).ravel() if x != 0.0)
        k = max(k, -1074 - low)
    if k == 0:
        return a, Fraction(1)
    b = np.ldexp(a, k)
    if not (np.all(np.isfinite(b)) and np.array_equal(np.ldexp(b, -k), a)):  # pragma: no cover (exact by construction)
        return a, Fraction(1)
    return b, Fraction(2) ** k


def _lowest_bit(x: float) -> int:
    """The exponent of the lowest set bit of a nonzero finite float x."""
    num, den = x.as_integer_ratio()  # den is a power of two
    return (num & -num).bit_length() - den.bit_length()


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
        self._xf = None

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

    @property
    def xf(self):
        """(points, normals, mu) of the scaled floats as exact double-doubles (`XF`)."""
        if self._xf is None:
            self._xf = xf_inputs(self.c, self.n, self.mu)
        return self._xf

    def sign(self, approx: AF, exact_value, middle=None) -> int:
        """Sign of a predicate: the float bound decides, else `middle()` (an `XF`, if
        given), else `exact_value()` (`filtered_sign`)."""
        return filtered_sign(self.stats, approx, exact_value, middle)

    def finish(self) -> None:
        STATS.add(self.stats)
