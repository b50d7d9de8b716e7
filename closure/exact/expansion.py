"""Double-double values with a rigorous bound: the middle stage between the float filter and exact.

A value is ``(h, l, e)``: ``h + l`` is a double-double (``h = fl(h + l)``, so
``|l| <= U |h|``) and the true real number lies in ``[h + l - e, h + l + e]``.
Every operation keeps its rounding in ``l`` through error-free transformations
(TwoSum, Dekker's TwoProduct) and charges only what falls below the
double-double to ``e``, so a value carries about 104 bits where an `AF` carries
53: most signs the float filter leaves undecided (near-degenerate inputs moved
by a few ulps, whose values sit some ulps above the filter's bound) are fixed
here before any Fraction or `Surd` is built. The bounds, derived in `roundoff`:

* ``a + b``: ``h_a + h_b = s + s_e`` and the small parts ``s_e + (l_a + l_b)``
  by TwoSum, so the two remainders that fall below the double-double are
  known exactly and charged as ``|t_e| + |v_e|`` (nothing when both are 0:
  sums of exact values stay exact);
* ``a * b``: ``h_a h_b`` by TwoProduct, the cross terms and their sum rounded:
  ``XF_MUL (|p_e| + |h_a l_b| + |l_a h_b| + |l_a l_b|) + 4 eta``, plus the
  propagated ``|a| e_b + |b| e_a + e_a e_b``; where TwoProduct cannot be trusted
  (overflow, underflow: `filtered._two_prod_err`) the product's rounding is
  charged as ``U |p| + eta``;
* ``sqrt``: one Newton step from ``sqrt(h)``, with the a-posteriori bound
  ``R^2 / (2 r^3)`` of that step (R bounds ``|x - r^2|``), its own roundings,
  and the propagated ``min(sqrt(e), e / sqrt(x))``.

The bound is computed in floats from nonnegative sums, products, quotients
and square roots, covered by `SAFETY` as in `filtered`; the one subtraction
(a lower bound of ``sqrt(x)``) is rounded down by hand. A sign is taken where
``e == 0`` (``h + l`` is then the value) or ``|h| (1 - 2U) > e SAFETY``;
anything non-finite is `UNDECIDED`. Exact zeros through an irrational square
root stay undecided (no approximation can fix them): the exact stage takes them.

`XF` is generic like `AF`: the formulas of `closure.core` (written once for
float, AF, Fraction and `Surd`) evaluate over it unchanged.
"""

from __future__ import annotations

import math

from closure.exact.filtered import UNDECIDED, _two_prod_err
from closure.exact.roundoff import BIG as _BIG
from closure.exact.roundoff import ETA, SAFETY, SQRT_PROP, XF_ADD, XF_LOWER, XF_MUL, XF_ROUND, U
from closure.exact.roundoff import SPLIT as _SPLIT
from closure.exact.roundoff import TINY as _TINY

__all__ = ["XF", "xf_inputs"]

_INF = math.inf


class XF:
    """A double-double ``h + l`` with an absolute error bound ``e``."""

    __slots__ = ("h", "l", "e")

    def __init__(self, h: float, lo: float = 0.0, e: float = 0.0):
        self.h = h
        self.l = lo
        self.e = e

    def __add__(self, o):
        if not isinstance(o, XF):
            o = XF(float(o))
        a, b = self.h, o.h
        s = a + b
        bb = s - a
        se = (a - (s - bb)) + (b - bb)
        al, bl = self.l, o.l
        e = self.e + o.e
        if se == 0.0 and al == 0.0 and bl == 0.0:
            return XF(s, 0.0, e)
        t = al + bl  # the small parts, each sum by TwoSum: what falls off is known exactly
        bb = t - al
        te = (al - (t - bb)) + (bl - bb)
        v = se + t
        bb = v - se
        ve = (se - (v - bb)) + (t - bb)
        h = s + v
        bb = h - s
        lo = (s - (h - bb)) + (v - bb)
        return XF(h, lo, e + abs(te) + abs(ve) if (te or ve) else e)

    __radd__ = __add__

    def __neg__(self):
        return XF(-self.h, -self.l, self.e)

    def __sub__(self, o):
        return self + (-o if isinstance(o, XF) else XF(-float(o)))

    def __rsub__(self, o):
        return (-self) + o

    def __mul__(self, o):
        if not isinstance(o, XF):
            o = XF(float(o))
        ah, al, ae = self.h, self.l, self.e
        bh, bl, be = o.h, o.l, o.e
        if (ah == 0.0 and ae == 0.0) or (bh == 0.0 and be == 0.0):
            return XF(0.0)
        p = ah * bh
        # TwoProduct (Dekker; `filtered._two_prod_err` inlined): ah bh = p + pe exactly
        if abs(ah) < _BIG and abs(bh) < _BIG and abs(p) >= _TINY:
            t = _SPLIT * ah
            x1 = t - (t - ah)
            x2 = ah - x1
            t = _SPLIT * bh
            y1 = t - (t - bh)
            y2 = bh - y1
            pe = ((x1 * y1 - p) + x1 * y2 + x2 * y1) + x2 * y2
            rnd = 0.0
        else:
            pe, rnd = 0.0, U * abs(p) + ETA
        if al == 0.0 and bl == 0.0:
            if ae == 0.0 and be == 0.0:  # p + pe is the product (p = fl(p + pe)): no error
                return XF(p, pe, rnd)
            s = pe
        else:
            t1, t2, t3 = ah * bl, al * bh, al * bl
            s = ((pe + t1) + t2) + t3
            rnd += XF_MUL * (abs(pe) + abs(t1) + abs(t2) + abs(t3)) + 4 * ETA
        h = p + s
        bb = h - p
        lo = (p - (h - bb)) + (s - bb)
        if ae or be:
            rnd += (abs(ah) + abs(al)) * be + (abs(bh) + abs(bl)) * ae + ae * be + ETA
        return XF(h, lo, rnd)

    __rmul__ = __mul__

    def sqrt(self) -> "XF":
        """sqrt of a value known to be >= 0 (the caller has decided the sign)."""
        xh, xl, e = self.h, self.l, self.e
        if not (math.isfinite(xh) and math.isfinite(e)):
            return XF(math.nan, 0.0, _INF)
        if xh <= 0.0:  # then h + l <= 0 and the true value lies in [0, e]
            return XF(0.0, 0.0, math.sqrt(e) * SQRT_PROP + ETA if e else 0.0)
        r = math.sqrt(xh)
        p = r * r
        pe = _two_prod_err(r, r, p)
        if pe is None:
            return XF(r, 0.0, _INF)
        q = xh - p  # exact (Sterbenz: p is within a factor 2 of xh)
        res = (q - pe) + xl  # x - r^2, rounded twice
        res_err = XF_ADD * (abs(q) + abs(pe) + abs(xl))
        if res == 0.0 and res_err == 0.0:
            h, lo, err = r, 0.0, 0.0
        else:
            corr = res / (2.0 * r)
            h = r + corr
            bb = h - r
            lo = (r - (h - bb)) + (corr - bb)
            d = (abs(res) + res_err) / r  # >= |r - sqrt(x)|
            # Newton: r + (x - r^2) / (2r) - sqrt(x) = (r - sqrt(x))^2 / (2r)
            err = d * d / (2.0 * r) + res_err / (2.0 * r) + XF_ROUND * abs(corr)
        if e:
            lo_root = (r - d) * XF_LOWER if (res or res_err) else r * XF_LOWER
            prop = math.sqrt(e) if lo_root <= 0.0 else min(math.sqrt(e), e / lo_root)
            err += prop * SQRT_PROP + ETA
        return XF(h, lo, err)

    def sign(self) -> int:
        """-1, 0 or 1 if the bound decides, else UNDECIDED."""
        h, e = self.h, self.e
        if not (math.isfinite(h) and math.isfinite(e) and math.isfinite(self.l)):
            return UNDECIDED
        if e == 0.0:
            return (h > 0) - (h < 0)
        if abs(h) * XF_LOWER > e * SAFETY:
            return 1 if h > 0 else -1
        return UNDECIDED

    def __repr__(self):
        return f"XF({self.h!r} + {self.l!r} +- {self.e!r})"


def xf_inputs(c, n, mu):
    """(points, normals, mu) as exact `XF` values (float arrays or nested lists in)."""
    return ([[XF(float(x)) for x in row] for row in c],
            [[XF(float(x)) for x in row] for row in n],
            [XF(float(x)) for x in mu])
