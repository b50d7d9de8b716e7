"""Two contacts in 3-D: exact decision and rational certificates.

docs/design.md, section "The decision procedure", "3-D, two contacts". With d = c_1 - c_0:

* Never FORCE_CLOSURE: every contact force has zero moment about the line through the two
  points (any line through them when they coincide), so that pure torque is a wrench no grasp
  force produces. The internal forces are ``f_0 = s d, f_1 = -s d`` (any ``f_0 = -f_1`` when
  the points coincide).
* EQUILIBRIUM iff the segment lies in both cones oppositely: ``d in K_0`` and ``-d in K_1``, or
  the reverse (``-d in K_0``, ``d in K_1``: two fingers pushing apart, as from inside a ring).
  Each is a rational quadratic test. The certificate: ``f_0 = s d``, ``f_1 = -f_0`` and the
  pure torque about the line (``w_t = d``, ``w_f = -w_t x c_0``: ``g_0 = g_1 = 0``).
* NO_EQUILIBRIUM otherwise, with a strictly separating wrench built in rationals: vectors
  ``h_i`` in the interiors of the dual cones with ``h_0 . d = h_1 . d`` (``h = n + t u``, u the
  part of d across n, t chosen exactly), then ``w_t = d x (h_0 - h_1) / |d|^2`` and
  ``w_f = -h_0 - w_t x c_0`` give ``-g_i = h_i``.

Coincident points: EQUILIBRIUM iff ``K_0`` meets ``-K_1`` outside 0 (the angle between n_0 and
-n_1 at most alpha_0 + alpha_1, decided exactly by squaring). The evidence is exact too: a
frictionless axis inside the other cone, the one ray along which two cones touch (over two
square roots, `_touching_ray`, rational where it is), or a rational point of two open round
cones that share interior points (`_interior_both`: the cones' interiors for an overlap, the
dual cones' for a separation), found on a line across the first axis with sqrt(U) to growing
precision and proved exactly. With ``certify=False`` only the verdict is computed.
"""

from __future__ import annotations

import math
from fractions import Fraction
from math import isqrt

from closure.core.certificate import encode
from closure.errors import ExactnessLimit
from closure.exact.surd import rational_sqrt
from closure.verdict import Verdict

__all__ = ["decide"]


def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _sub(a, b):
    return tuple(x - y for x, y in zip(a, b))


def _scale(a, s):
    return tuple(s * x for x in a)


def _in_cone(f, n, mu, strict=False) -> bool:
    fn = _dot(f, n)
    q = _dot(n, n) * _dot(f, f) - (1 + mu * mu) * fn * fn
    if strict:
        return fn > 0 and (q < 0 if mu else q == 0)
    return fn >= 0 and q <= 0


def _in_dual_interior(h, n, mu) -> bool:
    hn = _dot(h, n)
    return hn > 0 and mu * mu * _dot(n, n) * _dot(h, h) < (1 + mu * mu) * hn * hn


def _dual_with_sign(n, mu, d, sigma):
    """h in the interior of K* (axis n, friction mu) with sign(h . d) = sigma, or None.

    h = n + t u, u = |n|^2 d - (d.n) n (the part of d across n, scaled): h . d = n.d + t U with
    U = |n|^2 |d|^2 - (d.n)^2 >= 0, and h is in the interior iff mu^2 t^2 U < 1. For sigma != 0
    this is a point of two round open cones, K*'s interior and the half-space sigma h . d > 0
    (`_interior_both`, exact at any scale)."""
    nd = _dot(n, d)
    if (nd > 0) - (nd < 0) == sigma:
        return n
    if sigma:
        return _interior_both(n, mu, _scale(d, sigma), Fraction(0))
    nn = _dot(n, n)
    U = nn * _dot(d, d) - nd * nd
    if U == 0:  # d along n (n . d != 0 here): no h across d
        return None
    t0 = -nd / U  # h . d = 0 here, inside iff neither d nor -d is in K
    if mu * mu * t0 * t0 * U < 1:
        return tuple(x + t0 * (nn * y - nd * x) for x, y in zip(n, d))
    return None


#: precision (bits) at which `_interior_both` gives up: never reached from float input (the
#: interval it searches is open and nonempty, and its ends are continuous in sqrt(U))
_MAX_BITS = 1 << 20


def _in_round(h, a, k) -> bool:
    """h in the open round cone of axis a and half-angle atan(1/k) (the open half-space
    h . a > 0 for k = 0): K*'s interior for k = mu, K's interior for k = 1/mu."""
    return _in_dual_interior(h, a, k)


def _sqrt_approx(x: Fraction, bits: int) -> Fraction:
    """sqrt(x) to about `bits` relative bits (x > 0); exact when sqrt(x) is rational."""
    r = rational_sqrt(x)
    if r is not None:
        return r
    q = bits + 2 - (x.numerator.bit_length() - x.denominator.bit_length()) // 2
    X = (x.numerator << 2 * q) // x.denominator if q >= 0 else x.numerator // (x.denominator << -2 * q)
    return Fraction(isqrt(X)) / Fraction(2) ** q


def _window(c, r, ka, kb):
    """The t with a + t u inside both round cones (`_interior_both`), from r ~ sqrt(U): (lo, hi),
    hi None for no upper end, or None if empty at this r.

    In the plane of a and b, a + t u is at the angle psi = atan(t r) from a, b at theta
    (cos theta ~ c, sin theta ~ r) and the half-angles are beta = atan(1/k): psi in
    (-beta_a, beta_a) and (theta - beta_b, theta + beta_b). With tan beta_b = 1/kb,
    theta -+ beta_b has cos ~ c kb +- r and sin ~ r kb -+ c."""
    lo_cos = c * kb + r
    if lo_cos <= 0:  # theta - beta_b >= pi/2: nothing of b's cone on a's side
        return None
    lo = (r * kb - c) / (r * lo_cos)
    hi_cos = c * kb - r
    hi = (r * kb + c) / (r * hi_cos) if hi_cos > 0 else None  # theta + beta_b < pi/2
    if ka:
        edge = 1 / (ka * r)
        lo, hi = max(lo, -edge), edge if hi is None else min(hi, edge)
    return None if hi is not None and hi <= lo else (lo, hi)


def _pow2_near(x: Fraction) -> Fraction:
    """The largest power of two at most x (x > 0)."""
    e = Fraction(2) ** (x.numerator.bit_length() - x.denominator.bit_length())
    while e > x:
        e /= 2
    while 2 * e <= x:
        e *= 2
    return e


def _short_between(lo, hi):
    """A short dyadic rational in the middle half of (lo, hi) (hi None: (lo, inf), then 0 or a
    power of two above 2 lo), so that a window a little off still holds it."""
    if hi is None:
        return Fraction(0) if lo < 0 else 2 * _pow2_near(2 * lo) if lo else Fraction(1)
    w = (hi - lo) / 4
    lo, hi = lo + w, hi - w
    if lo < 0 < hi:
        return Fraction(0)
    e = _pow2_near(w)  # e <= (hi - lo) / 2: a multiple of e lies inside
    return (math.floor(lo / e) + 1) * e


def _interior_both(a, ka, b, kb):
    """A rational point h of two open round cones (axes a, b; `_in_round` with ka, kb) that
    share interior points, exactly at any scale.

    h = a + t u, u = |a|^2 b - (a.b) a (the part of b across a): every point of both cones
    scales onto this line (by symmetry about the plane of a and b), and a + t u is inside both
    for t in an open interval whose ends are rational functions of sqrt(U),
    U = |a|^2 |b|^2 - (a.b)^2 (`_window`). sqrt(U) is taken to 64, 256, ... bits, a short
    rational t in the window so found is proved exactly; the window is open and nonempty, so a
    precision that resolves it ends the search."""
    c = _dot(a, b)
    U = _dot(a, a) * _dot(b, b) - c * c
    if U == 0:  # parallel axes: a is inside both if they point the same way
        return a if c > 0 and _in_round(a, b, kb) else None
    u = tuple(_dot(a, a) * y - c * x for x, y in zip(a, b))
    bits = 64
    while bits <= _MAX_BITS:
        w = _window(c, _sqrt_approx(U, bits), ka, kb)
        if w is not None:
            t = _short_between(*w)
            h = tuple(x + t * y for x, y in zip(a, u))
            if _in_round(h, a, ka) and _in_round(h, b, kb):
                return h
        bits *= 4
    raise ExactnessLimit("two round cones whose common interior no rational point of "  # pragma: no cover
                         f"{_MAX_BITS}-bit precision resolves")


def _exact(grasp):
    c = [tuple(Fraction(float(x)) for x in r) for r in grasp.points]
    n = [tuple(Fraction(float(x)) for x in r) for r in grasp.normals]
    mu = [Fraction(float(m)) for m in grasp.mu]
    return c, n, mu


def _sign_sqrt_diff(X, P, Y, Q) -> int:
    """sign(X sqrt(P) - Y sqrt(Q)) for rationals, P, Q > 0."""
    if X >= 0 and Y <= 0:
        return 0 if X == 0 and Y == 0 else 1
    if X <= 0 and Y >= 0:
        return 0 if X == 0 and Y == 0 else -1
    s = X * X * P - Y * Y * Q
    s = (s > 0) - (s < 0)
    return s if X > 0 else -s


def _cones_meet(a, ma, b, mb) -> int:
    """Compare angle(a, b) with alpha_a + alpha_b (tan alpha = m): 1 if smaller (the cones share
    interior points), 0 if equal (they touch), -1 if larger (they meet only at 0).

    cos angle >= cos(alpha_a + alpha_b) = (1 - ma mb) / sqrt((1 + ma^2)(1 + mb^2))."""
    return _sign_sqrt_diff(_dot(a, b), (1 + ma * ma) * (1 + mb * mb), 1 - ma * mb, _dot(a, a) * _dot(b, b))


def _touching_ray(a, ma, b, mb):
    """The one common ray of two cones (axes a, b, tan of the half-angles ma, mb) that touch:
    at angle alpha_a from a towards b, ``sin(alpha_b) a^ + sin(alpha_a) b^`` (the angle between
    the axes is alpha_a + alpha_b), times ``sqrt(1+ma^2) sqrt(1+mb^2) |a| |b|``:
    ``mb sqrt(D_0) a + ma sqrt(D_1) b`` with ``D_0 = (1+ma^2)|b|^2``, ``D_1 = (1+mb^2)|a|^2``,
    exact in Q(sqrt D_0, sqrt D_1) (`closure.exact.surd`); rational, divided by sqrt(D_1),
    when D_0 / D_1 is a square (the ray is rational exactly then: a and b are independent)."""
    from closure.exact.surd import Field

    D0, D1 = (1 + ma * ma) * _dot(b, b), (1 + mb * mb) * _dot(a, a)
    q = rational_sqrt(D0 / D1)
    if q is not None:
        return tuple(mb * q * x + ma * y for x, y in zip(a, b))
    F = Field()
    s0, s1 = F.root(D0), F.root(D1)
    return tuple(s0 * (mb * x) + s1 * (ma * y) for x, y in zip(a, b))


def _coincident(c, n, mu, certify):
    """(verdict, forces, wrench) for two contacts at one point; forces and wrench None unless
    certify. Every step is exact: no float direction is taken (docs/design.md, "3-D, two
    contacts")."""
    a, b = n[0], _scale(n[1], -1)
    meet = _cones_meet(a, mu[0], b, mu[1])
    v = Verdict.EQUILIBRIUM if meet >= 0 else Verdict.NO_EQUILIBRIUM
    if not certify:
        return v, None, None
    if meet < 0:
        # the cones meet only at 0: the dual cones (axes n_i, half-angles pi/2 - alpha_i) share
        # interior points, and -h for such an h is strict at both contacts
        h = _interior_both(n[0], mu[0], n[1], mu[1])
        return v, None, (_scale(h, -1), (Fraction(0),) * 3)
    torque = (Fraction(1), Fraction(0), Fraction(0))
    pure = (_scale(_cross(torque, c[0]), -1), torque)  # g_i = 0 at the common point
    if not mu[0] or not mu[1]:
        # a frictionless ray that meets the other cone lies in it: the ray is the intersection
        f = a if not mu[0] else b
    elif meet == 0:
        f = _touching_ray(a, mu[0], b, mu[1])
    else:  # both cones have interiors, and these overlap: K is the round cone of k = 1/mu
        f = _interior_both(a, 1 / mu[0], b, 1 / mu[1])
    return v, [f, tuple(-x for x in f)], pure


def decide(grasp, certify: bool = True):
    """(verdict, certificate or None, details) of a 3-D grasp with two contacts."""
    c, n, mu = _exact(grasp)
    details = {"contacts": 2, "certificate_path": "exact"}
    d = _sub(c[1], c[0])
    if not any(d):
        details["points"] = "coincident"
        v, forces, wrench = _coincident(c, n, mu, certify)
    else:
        details["points"] = "distinct"
        md = _scale(d, -1)
        s = (1 if _in_cone(d, n[0], mu[0]) and _in_cone(md, n[1], mu[1]) else
             -1 if _in_cone(md, n[0], mu[0]) and _in_cone(d, n[1], mu[1]) else 0)
        if s:
            v = Verdict.EQUILIBRIUM
            forces = [_scale(d, s), _scale(d, -s)]
            wrench = (_scale(_cross(d, c[0]), -1), d)
        else:
            v = Verdict.NO_EQUILIBRIUM
            forces = None
            wrench = _separate(c, n, mu, d) if certify else None
    cert = None
    if certify:
        wf, wt = wrench
        cert = encode(v, 3, forces=forces, wrench=(list(wf), list(wt)))
    return v, cert, details


def _value_signs(n, mu, d):
    """The signs h . d takes on the interior of K* (+1 only, -1 only, or all: 0)."""
    if _in_cone(d, n, mu):
        return 1
    if _in_cone(_scale(d, -1), n, mu):
        return -1
    return 0


def _separate(c, n, mu, d):
    """A wrench (w_f, w_t) with -g_i in the interior of K_i* at both contacts (not in equilibrium)."""
    s = [_value_signs(n[i], mu[i], d) for i in range(2)]
    target = s[0] or s[1]  # the common sign of h_i . d: forced by a contact whose cone holds +-d
    h = [_dual_with_sign(n[i], mu[i], d, target) for i in range(2)]
    if h[0] is None or h[1] is None:
        raise AssertionError("pair: no separating wrench although not in equilibrium")
    v0, v1 = _dot(h[0], d), _dot(h[1], d)
    if target:
        h[1] = _scale(h[1], v0 / v1)  # equal values h_i . d; a positive scaling stays inside
    x = _sub(h[0], h[1])  # across d
    wt = _scale(_cross(d, x), 1 / _dot(d, d))
    wf = _sub(_scale(h[0], -1), _cross(wt, c[0]))
    return wf, wt
