"""The Coulomb friction cone: its planar kinds and membership, written once.

The cone of normal n and friction mu holds the forces f with
``n.f >= 0`` and ``|n|^2 |f|^2 - (1+mu^2)(n.f)^2 <= 0`` (its relative
interior: both strict); its dual holds the h with ``n.h >= 0`` and
``mu^2 |n|^2 |h|^2 - (1+mu^2)(n.h)^2 <= 0`` (interior: both strict).
n need not be a unit vector: both tests are invariant under positive
scaling of n, f and h.

`cone_form` and `dual_form` give the two quantities, generic over the number
type (float, Fraction, Surd, and the batch kernel's float arrays with error
bounds, `closure.batch.driver.F`); `in_cone` and `in_dual` take their signs
exactly: rational inputs in double-double first (`closure.exact.expansion.XF`),
then with `exact_sign` (Fraction, Surd, int or float scalars). The
compiled batch kernel keeps its own copy (`closure.batch.numba_kernel._cone_form`),
and `closure.verify` keeps its own on purpose (the independent checker).
Elsewhere the quadratic appears only inside searches whose results are then
proved with these tests: the plane-restricted form of `friction_cone.form_uv`
(on filtered floats), the ball arithmetic screen of `collinear_coincident` and
the barrier of `collinear_thin`.
"""

from __future__ import annotations

import math
from enum import Enum
from fractions import Fraction

from closure.exact.expansion import XF
from closure.exact.filtered import UNDECIDED
from closure.exact.roundoff import ETA, U
from closure.exact.surd import exact_sign
from closure.exact.vector import dot

__all__ = ["ConeKind", "cone_form", "dual_form", "in_cone", "in_dual"]


class ConeKind(Enum):
    """What a contact's cone leaves in the plane the point test works in.

    The value is the name `decide` and `paper` report in ``details["cones"]``.
    """

    WEDGE = "wedge"  # two edges: the plane cuts the cone (2-D: mu > 0)
    RAY = "ray"      # one edge: the plane touches the cone along a ray (2-D: mu = 0)
    ZERO = "zero"    # only the zero force: the plane misses the cone
    LINE = "line"    # forces along a line through the contact (collinear 3-D grasps' candidate planes)


def cone_form(f, n, w):
    """(n.f, |n|^2 |f|^2 - w (n.f)^2) with w = 1 + mu^2 (in f's number type).

    f is in the cone iff the first is >= 0 and the second <= 0. w is taken
    ready-made so the batch kernel's error-bounded arrays can pass theirs;
    the expression tree is the kernel's (its bounds depend on it).
    """
    fn = dot(f, n)
    return fn, dot(n, n) * dot(f, f) - w * (fn * fn)


def dual_form(h, n, mu):
    """(n.h, mu^2 |n|^2 |h|^2 - (1+mu^2)(n.h)^2): h is in the dual cone iff the first is
    >= 0 and the second <= 0."""
    hn = dot(h, n)
    return hn, mu * mu * dot(n, n) * dot(h, h) - (1 + mu * mu) * (hn * hn)


def _holds(linear, quadratic, strict: bool) -> bool:
    """The cone conditions on the two quantities: linear >= 0, quadratic <= 0 (strict: > 0, < 0).

    The quadratic's sign (costly for a Surd) is only taken if the linear one passes.
    """
    s = exact_sign(linear)
    if strict:
        return s > 0 and exact_sign(quadratic) < 0
    return s >= 0 and exact_sign(quadratic) <= 0


def _xf(x):
    """A rational x (Fraction, int or float) as an `XF` whose bound holds it, or None (a Surd,
    or beyond the float range)."""
    if isinstance(x, float):
        return XF(x) if math.isfinite(x) else None
    if not isinstance(x, (int, Fraction)):
        return None
    try:
        h = float(x)  # correctly rounded (integer true division)
    except OverflowError:
        return None
    if not math.isfinite(h):
        return None
    p, q = x.numerator, x.denominator
    k = q.bit_length() - 1
    if q & (q - 1) == 0 and (p == 0 or (abs(p).bit_length() <= 53 and abs(p).bit_length() - 1 >= k - 1022)):
        return XF(h)  # p / 2^k with p of at most 53 bits and |x| >= 2^-1022: a float, h
    return XF(h, 0.0, U * abs(h) + ETA)


def _xf_all(*vectors):
    out = []
    for v in vectors:
        got = [_xf(x) for x in v]
        if any(g is None for g in got):
            return None
        out.append(got)
    return out


def _decided(linear, quadratic, strict: bool):
    """`_holds` from double-double values (`XF`), or None where a sign it needs is undecided."""
    s = linear.sign()
    if s == UNDECIDED:
        return None
    if s < 0 or (strict and s == 0):
        return False
    q = quadratic.sign()
    if q == UNDECIDED:
        return None
    return q < 0 if strict else q <= 0


def in_cone(f, n, mu, strict: bool = False) -> bool:
    """f in the friction cone of (n, mu); in its relative interior if strict. Exact.

    For mu = 0 the strict test never holds (the quadratic is then
    ``|n x f|^2 >= 0``): callers treat such a cone, a ray, on its own.
    Rational inputs are tried in double-double first (`XF`); the exact form is
    built only where that cannot decide.
    """
    x = _xf_all(f, n, [mu])
    if x is not None:
        got = _decided(*cone_form(x[0], x[1], 1 + x[2][0] * x[2][0]), strict)
        if got is not None:
            return got
    return _holds(*cone_form(f, n, 1 + mu * mu), strict)


def in_dual(h, n, mu, strict: bool = False) -> bool:
    """h in the dual cone of (n, mu); in its interior if strict. Exact (double-double first,
    as `in_cone`)."""
    x = _xf_all(h, n, [mu])
    if x is not None:
        got = _decided(*dual_form(x[0], x[1], x[2][0]), strict)
        if got is not None:
            return got
    return _holds(*dual_form(h, n, mu), strict)
