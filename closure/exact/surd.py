"""Exact numbers in a multi-quadratic field Q(sqrt(D_0), sqrt(D_1), ...).

This is the exact half of the 3-D predicates: a planar friction cone's
edges are roots of a quadratic, so its boundary lines have coordinates in
Q(sqrt(D_i)), one radicand per contact. A `Surd` is a sum
``sum_m c_m * prod_{j in m} sqrt(D_j)`` over bit masks m, with Fraction
coefficients; the radicands live in a shared `Field`. All square roots are
the nonnegative ones.

Signs are exact and need no independence of the radicands: write
``x = A + B s`` with s the highest root present; if A and B agree in sign
(or one is zero) that is the sign, otherwise it is
``sign(A) * sign(A^2 - B^2 D)`` (recursively, in the smaller field). The
squarings double the size of the numbers at each level, so evaluations in
binary arithmetic with a derived error bound go first (`_float_sign`), at each
precision of `LADDER` in turn; only a value none of them separates from zero
(an exact zero, or one closer to zero than the last step resolves) takes the
recursion, on integers (`_integers`: the coefficients over one denominator,
integer radicands), where a Fraction recursion spent most of its time in gcds.
"""

from __future__ import annotations

from fractions import Fraction
from math import isqrt, lcm

#: bits of the binary filter in front of the exact sign
BITS = 200
#: the precisions tried in turn before the exact recursion. A grasp whose
#: coordinates mix subnormals (2^-1074) with O(1) values has signs whose
#: leading O(1) terms cancel exactly, leaving terms ~2^-1074k smaller: 200
#: bits cannot see them, 2,400 bits see one subnormal factor per term and
#: 9,600 four; each step costs about its precision squared over 200^2 of the
#: first, far less than the recursion's squarings (which reach 60,000-bit
#: integers on such grasps). Measured on the bench's near-degenerate rows:
#: every sign the first step left was decided at 2,400 bits.
LADDER = (BITS, 2400, 9600)

__all__ = ["Field", "Surd", "exact_sign", "rational_sqrt"]


def rational_sqrt(d: Fraction) -> Fraction | None:
    """sqrt(d) if it is rational, else None (d >= 0)."""
    if d < 0:
        return None
    p, q = d.numerator, d.denominator
    rp, rq = isqrt(p), isqrt(q)
    if rp * rp == p and rq * rq == q:
        return Fraction(rp, rq)
    return None


class Field:
    """The radicands D_0, D_1, ... (Fractions >= 0) shared by a computation."""

    __slots__ = ("radicands",)

    def __init__(self):
        self.radicands: list[Fraction] = []

    def root(self, d: Fraction):
        """sqrt(d) as a Fraction if rational, q sqrt(D_j) if d = q^2 D_j for a radicand
        already here, else a new generator.

        Reusing a generator keeps equal cones cheap: contacts with parallel
        normals and one mu (two fingers on one face of a box, a third on the
        opposite face) have equal radicands, and with one generator per contact
        their exact zeros took products over three independent roots."""
        r = rational_sqrt(d)
        if r is not None:
            return r
        for j, e in enumerate(self.radicands):
            q = rational_sqrt(d / e)
            if q is not None:
                return Surd(self, {1 << j: q})
        self.radicands.append(d)
        return Surd(self, {1 << (len(self.radicands) - 1): Fraction(1)})


class Surd:
    __slots__ = ("f", "c")

    def __init__(self, field: Field, coeffs: dict):
        self.f = field
        self.c = {m: v for m, v in coeffs.items() if v}

    # -- arithmetic ---------------------------------------------------------
    def _lift(self, o) -> "Surd":
        if isinstance(o, Surd):
            return o
        return Surd(self.f, {0: Fraction(o)})

    def __add__(self, o):
        o = self._lift(o)
        c = dict(self.c)
        for m, v in o.c.items():
            c[m] = c.get(m, 0) + v
        return Surd(self.f, c)

    __radd__ = __add__

    def __neg__(self):
        return Surd(self.f, {m: -v for m, v in self.c.items()})

    def __sub__(self, o):
        return self + (-self._lift(o))

    def __rsub__(self, o):
        return self._lift(o) - self

    def __mul__(self, o):
        if not isinstance(o, Surd):
            o = Fraction(o)
            return Surd(self.f, {m: v * o for m, v in self.c.items()})
        rad = self.f.radicands
        c: dict = {}
        for m1, v1 in self.c.items():
            for m2, v2 in o.c.items():
                v = v1 * v2
                both = m1 & m2
                j = 0
                while both:
                    if both & 1:
                        v *= rad[j]
                    both >>= 1
                    j += 1
                m = m1 ^ m2
                c[m] = c.get(m, 0) + v
        return Surd(self.f, c)

    __rmul__ = __mul__

    def __truediv__(self, o):
        o = Fraction(o)  # division by rationals only
        return Surd(self.f, {m: v / o for m, v in self.c.items()})

    # -- queries ------------------------------------------------------------
    def rational(self) -> Fraction | None:
        if not self.c:
            return Fraction(0)
        if set(self.c) == {0}:
            return self.c[0]
        return None

    def __float__(self):
        rad = self.f.radicands
        total = 0.0
        for m, v in self.c.items():
            t = float(v)
            j = 0
            while m:
                if m & 1:
                    t *= float(rad[j]) ** 0.5
                m >>= 1
                j += 1
            total += t
        return total

    def sign(self) -> int:
        if len(self.c) > 1:
            for bits in LADDER:
                s = _float_sign(self.c, self.f.radicands, bits)
                if s is not None:
                    return s
            return _int_sign(*_integers(self.c, self.f.radicands))
        return _sign(self.c, self.f.radicands)

    def __repr__(self):
        return f"Surd({self.c}, radicands={self.f.radicands})"


def _approx(p: int, q: int, bits: int) -> tuple[int, int]:
    """(m, e) with m 2^e = p / q (q > 0) rounded toward zero to `bits` bits: relative error < 2^-bits."""
    if p == 0:
        return 0, 0
    s = bits + q.bit_length() - abs(p).bit_length() + 1  # |p| 2^s / q >= 2^bits
    if q & (q - 1) == 0:  # q = 2^k (every coefficient built from floats): a shift, the same floor
        k = s - q.bit_length() + 1
        m = abs(p) << k if k >= 0 else abs(p) >> -k
    else:
        m = (abs(p) << s) // q if s >= 0 else abs(p) // (q << -s)
    return (m if p > 0 else -m), -s


def _float_sign(c: dict, rad: list, bits: int = BITS) -> int | None:
    """The sign of sum_m c_m prod_{j in m} sqrt(D_j) in `bits`-bit binary arithmetic, or None.

    Integers m 2^e throughout: a coefficient, a square root (isqrt of a
    2 B-bit approximation) and each product truncated to B bits are
    each within 2^-B of their value, relatively, so a term of k roots is
    within (1 + 2k) 2^-B after its k products; the terms are then summed
    exactly. The sign is taken only where the sum exceeds twice that bound.
    """
    B = bits
    roots: dict = {}
    terms = []
    kmax = 0
    for mask, v in c.items():
        m, e = _approx(v.numerator, v.denominator, B)
        j = k = 0
        while mask:
            if mask & 1:
                if j not in roots:
                    d = rad[j]
                    dm, de = _approx(d.numerator, d.denominator, 2 * B + 2)
                    if de % 2:
                        dm, de = dm << 1, de - 1
                    roots[j] = (isqrt(dm), de // 2)
                rm, re = roots[j]
                m, e = m * rm, e + re
                extra = abs(m).bit_length() - (B + 1)
                if extra > 0:  # truncate the magnitude back to B + 1 bits
                    m = (abs(m) >> extra) * (1 if m > 0 else -1)
                    e += extra
                k += 1
            mask >>= 1
            j += 1
        kmax = max(kmax, k)
        terms.append((m, e))
    e0 = min(e for _, e in terms)
    total = sum(m << (e - e0) for m, e in terms)
    mag = sum(abs(m) << (e - e0) for m, e in terms)
    if abs(total) << B > (2 + 4 * kmax) * mag:
        return 1 if total > 0 else -1
    return None


def _sign(c: dict, rad: list) -> int:
    if not c:
        return 0
    top = max(c).bit_length() - 1
    if top < 0:
        v = c[0]
        return (v > 0) - (v < 0)
    bit = 1 << top
    a = {m: v for m, v in c.items() if not m & bit}
    b = {m ^ bit: v for m, v in c.items() if m & bit}
    sa, sb = _sign(a, rad), _sign(b, rad)
    if sb == 0:
        return sa
    if sa == 0 or sa == sb:
        return sb
    # A + B sqrt(D) with sign(A) = -sign(B): compare A^2 with B^2 D.
    f = Field()
    f.radicands = rad
    aa, bb = Surd(f, a), Surd(f, b)
    diff = aa * aa - bb * bb * rad[top]
    return sa * _sign(diff.c, rad)


def _integers(c: dict, rad: list) -> tuple[dict, dict]:
    """Integer coefficients and radicands of a positive multiple of the same number.

    ``sqrt(p/q) = sqrt(p q) / q``: each radicand becomes the integer p q and its
    1/q moves into the coefficients, which are then brought to one denominator
    and multiplied by it (a positive factor: the sign is unchanged). The sign
    recursion then runs on integers alone, without a gcd per operation.
    """
    used = 0
    for m in c:
        used |= m
    irad, dens = {}, {}
    j = 0
    while used >> j:
        if used >> j & 1:
            d = rad[j]
            irad[j] = d.numerator * d.denominator
            dens[j] = d.denominator
        j += 1
    nums = {}
    for m, v in c.items():
        den = v.denominator
        j, mm = 0, m
        while mm:
            if mm & 1:
                den *= dens[j]
            mm >>= 1
            j += 1
        nums[m] = (v.numerator, den)
    common = lcm(*(den for _, den in nums.values()))
    return {m: num * (common // den) for m, (num, den) in nums.items()}, irad


def _int_mul(a: dict, b: dict, rad: dict) -> dict:
    out: dict = {}
    for m1, v1 in a.items():
        for m2, v2 in b.items():
            v = v1 * v2
            both, j = m1 & m2, 0
            while both:
                if both & 1:
                    v *= rad[j]
                both >>= 1
                j += 1
            m = m1 ^ m2
            out[m] = out.get(m, 0) + v
    return out


def _int_sign(c: dict, rad: dict) -> int:
    """`_sign` over integer coefficients and radicands (`_integers`)."""
    c = {m: v for m, v in c.items() if v}
    if not c:
        return 0
    top = max(c).bit_length() - 1
    if top < 0:
        v = c[0]
        return (v > 0) - (v < 0)
    bit = 1 << top
    a = {m: v for m, v in c.items() if not m & bit}
    b = {m ^ bit: v for m, v in c.items() if m & bit}
    sa, sb = _int_sign(a, rad), _int_sign(b, rad)
    if sb == 0:
        return sa
    if sa == 0 or sa == sb:
        return sb
    # A + B sqrt(D) with sign(A) = -sign(B): compare A^2 with B^2 D.
    diff = _int_mul(a, a, rad)
    d = rad[top]
    for m, v in _int_mul(b, b, rad).items():
        diff[m] = diff.get(m, 0) - v * d
    return sa * _int_sign(diff, rad)


def exact_sign(x) -> int:
    if isinstance(x, Surd):
        return x.sign()
    return (x > 0) - (x < 0)
