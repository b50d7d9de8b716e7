"""Floating-point values with a rigorous bound on their absolute error.

This is the fast half of every predicate ("approximate, and if unsure,
exact"). A value is a pair ``(v, e)``: the true real number lies in
``[v - e, v + e]``. Inputs are exact floats (``e = 0``). Each operation
adds its own rounding error to the propagated one:

* ``a + b``: the rounding error of the sum is computed exactly (TwoSum), so
  an exact sum adds nothing;
* ``a * b``: ``|a| e_b + |b| e_a + e_a e_b`` plus the rounding error of the
  product, computed exactly with Dekker's TwoProduct when no overflow or
  underflow can spoil it, else bounded by ``u |ab| + eta``;
* ``sqrt``: ``|sqrt(x) - sqrt(y)| <= min(sqrt|x-y|, |x-y| / sqrt(y))``.

The bound itself is computed in floating point; the only loss there is
rounding of nonnegative sums and products (relative ``2u`` per operation),
which `SAFETY` covers for chains of up to 2**30 operations.
So ``e == 0`` means the float computation was exact (dyadic marginal cases
decide in the fast path), and ``|v| > e * SAFETY`` fixes the sign.
Anything non-finite is undecided and goes to the exact path. The constants
and their derivations are in `roundoff`.

A sign is -1, 0 or 1, or `UNDECIDED` (2) where the bound cannot fix it: the
one encoding of "cannot decide" for every filter (`AF.sign`, `AA.signs`, the
compiled batch kernel; it fits the int8 sign arrays). The numpy batch kernel
alone keeps (face-value sign, certain) pairs, since `plain_float` reads its
face values (`closure.batch.driver.F.sign`). `predicate` evaluates a
filtered predicate (approximate value, exact value only when undecided) and
counts it.

`AF` works on Python floats (scalar set-up code), `AA` on numpy arrays
(the vectorised candidate tests). Both count nothing; counting is the
caller's (`Stats`).
"""

from __future__ import annotations

import math

import numpy as np

from closure.exact.roundoff import BIG as _BIG
from closure.exact.roundoff import ETA, SAFETY, SQRT_PROP, U
from closure.exact.roundoff import SPLIT as _SPLIT
from closure.exact.roundoff import TINY as _TINY

__all__ = ["AF", "AA", "Stats", "SAFETY", "UNDECIDED"]

#: the sign of a value the bound cannot decide (see the module docstring)
UNDECIDED = 2


def _two_prod_err(a: float, b: float, p: float) -> float | None:
    """Exact rounding error of p = fl(a*b), or None if it cannot be trusted."""
    if a == 0.0 or b == 0.0:
        return 0.0
    if not (abs(a) < _BIG and abs(b) < _BIG) or abs(p) < _TINY:
        return None
    t = _SPLIT * a
    ah = t - (t - a)
    al = a - ah
    t = _SPLIT * b
    bh = t - (t - b)
    bl = b - bh
    return ((ah * bh - p) + ah * bl + al * bh) + al * bl


class AF:
    """A Python float with an absolute error bound."""

    __slots__ = ("v", "e")

    def __init__(self, v: float, e: float = 0.0):
        self.v = v
        self.e = e

    def __add__(self, o):
        if not isinstance(o, AF):
            o = AF(float(o))
        a, b = self.v, o.v
        z = a + b
        bb = z - a
        err = (a - (z - bb)) + (b - bb)
        return AF(z, self.e + o.e + abs(err))

    __radd__ = __add__

    def __neg__(self):
        return AF(-self.v, self.e)

    def __sub__(self, o):
        return self + (-o if isinstance(o, AF) else AF(-float(o)))

    def __rsub__(self, o):
        return (-self) + o

    def __mul__(self, o):
        if not isinstance(o, AF):
            o = AF(float(o))
        a, b = self.v, o.v
        if (a == 0.0 and self.e == 0.0) or (b == 0.0 and o.e == 0.0):
            return AF(0.0, 0.0)
        p = a * b
        err = _two_prod_err(a, b, p)
        rnd = abs(err) if err is not None else U * abs(p) + ETA
        e = abs(a) * o.e + abs(b) * self.e + self.e * o.e
        if self.e or o.e:
            e += ETA
        return AF(p, e + rnd)

    __rmul__ = __mul__

    def sqrt(self) -> "AF":
        """sqrt of a value known to be >= 0 (the caller has decided the sign)."""
        v = max(self.v, 0.0)
        r = math.sqrt(v)
        if self.e == 0.0 and r * r == v and _two_prod_err(r, r, v) == 0.0:
            return AF(r, 0.0)
        prop = math.sqrt(self.e) if r == 0.0 else min(math.sqrt(self.e), self.e / r)
        return AF(r, prop * SQRT_PROP + U * r + ETA)

    def sign(self) -> int:
        """-1, 0 or 1 if the bound decides, else UNDECIDED."""
        v, e = self.v, self.e
        if not (math.isfinite(v) and math.isfinite(e)):
            return UNDECIDED
        if e == 0.0:
            return (v > 0) - (v < 0)
        if abs(v) > e * SAFETY:
            return 1 if v > 0 else -1
        return UNDECIDED

    def __repr__(self):
        return f"AF({self.v!r} +- {self.e!r})"


class AA:
    """numpy arrays of values with elementwise absolute error bounds."""

    __slots__ = ("v", "e")

    def __init__(self, v, e=None):
        self.v = np.asarray(v, dtype=np.float64)
        self.e = np.zeros_like(self.v) if e is None else np.asarray(e, dtype=np.float64)

    @staticmethod
    def stack(items) -> "AA":
        return AA(np.array([x.v for x in items]), np.array([x.e for x in items]))

    def __getitem__(self, k):
        return AA(self.v[k], self.e[k])

    def __add__(self, o):
        a, b = self.v, o.v
        with np.errstate(all="ignore"):
            z = a + b
            bb = z - a
            err = (a - (z - bb)) + (b - bb)
            return AA(z, self.e + o.e + np.abs(err))

    def __neg__(self):
        return AA(-self.v, self.e)

    def __sub__(self, o):
        return self + (-o)

    def __mul__(self, o):
        a, b = self.v, o.v
        with np.errstate(all="ignore"):
            p = a * b
            t = _SPLIT * a
            ah = t - (t - a)
            al = a - ah
            t = _SPLIT * b
            bh = t - (t - b)
            bl = b - bh
            err = np.abs(((ah * bh - p) + ah * bl + al * bh) + al * bl)
            aa, ab = np.abs(a), np.abs(b)
            if ((aa < _BIG) & (ab < _BIG) & (np.abs(p) >= _TINY)).all():
                # the common case, no zero, overflow or underflow anywhere: the lines below
                # with every mask false, in the same order of operations
                e = aa * o.e + ab * self.e + self.e * o.e
                return AA(p, (e + ETA * ((self.e > 0) | (o.e > 0))) + err)
            zero = (a == 0.0) | (b == 0.0)
            bad = ~((np.abs(a) < _BIG) & (np.abs(b) < _BIG) & (np.abs(p) >= _TINY)) & ~zero
            rnd = np.where(zero, 0.0, np.where(bad, U * np.abs(p) + ETA, err))
            e = np.abs(a) * o.e + np.abs(b) * self.e + self.e * o.e
            exact0 = ((a == 0.0) & (self.e == 0.0)) | ((b == 0.0) & (o.e == 0.0))
            e = e + np.where(((self.e > 0) | (o.e > 0)) & ~exact0, ETA, 0.0)
            e = np.where(exact0, 0.0, e + rnd)
            return AA(np.where(exact0, 0.0, p), e)

    def signs(self) -> np.ndarray:
        """int8 array: -1, 0, 1 where decided, UNDECIDED where the bound cannot decide."""
        v, e = self.v, self.e
        with np.errstate(all="ignore"):
            ok = np.isfinite(v) & np.isfinite(e) & ((e == 0.0) | (np.abs(v) > e * SAFETY))
        s = np.asarray((v > 0).astype(np.int8) - (v < 0).astype(np.int8))  # NaN: 0, never ok
        s[~ok] = UNDECIDED
        return s


class Stats:
    """How often the float filter decided a sign, and how often it fell back.

    Of the fallbacks (`exact`), `expansion` were decided by the double-double
    stage (`closure.exact.expansion`); the rest took exact arithmetic.
    """

    __slots__ = ("decided", "exact", "expansion")

    def __init__(self):
        self.decided = 0
        self.exact = 0
        self.expansion = 0

    def count(self, decided: int, exact: int, expansion: int = 0) -> None:
        """Record `decided` signs fixed by the bound and `exact` that fell back, of which
        `expansion` the double-double stage fixed."""
        self.decided += decided
        self.exact += exact
        self.expansion += expansion

    def add(self, other: "Stats") -> None:
        self.decided += other.decided
        self.exact += other.exact
        self.expansion += other.expansion

    def to_dict(self) -> dict:
        total = self.decided + self.exact
        return {
            "sign_tests": total,
            "exact_fallbacks": self.exact,
            "fallback_rate": (self.exact / total) if total else 0.0,
            "expansion_decided": self.expansion,
            "exact_decided": self.exact - self.expansion,
        }
