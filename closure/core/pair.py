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
-n_1 at most alpha_0 + alpha_1, decided exactly by squaring); the force and the separating
vector (in the interiors of both dual cones) are rounded from floats and proved exactly.
Where two coincident contacts' cones touch along a single ray that no float direction hits, the
ray is written exactly over two square roots (`_touching_ray`; the certificate has radicands).
`closure.ExactnessLimit` is raised where no evidence is found: overlaps and separations of two
coincident contacts' cones thinner than a float direction resolves.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np

from closure.core.certificate import encode
from closure.errors import ExactnessLimit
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
    U = |n|^2 |d|^2 - (d.n)^2 >= 0, and h is in the interior iff mu^2 t^2 U < 1."""
    nd = _dot(n, d)
    nn = _dot(n, n)
    U = nn * _dot(d, d) - nd * nd
    if U == 0:  # d along n: h = n, h . d = n . d
        return n if (nd > 0) - (nd < 0) == sigma else None
    u = _sub(_scale(d, nn), _scale(n, nd))
    t0 = -nd / U  # h . d = 0 here

    def ok(t):
        return mu * mu * t * t * U < 1

    if sigma == 0:
        return tuple(a + t0 * b for a, b in zip(n, u)) if ok(t0) else None
    if (nd > 0) - (nd < 0) == sigma:
        return n
    # move t from t0 towards sigma until inside: t0 itself must be inside (d not in -sigma K)
    if not ok(t0):
        return None
    delta = Fraction(1) + abs(t0)
    for _ in range(4000):
        t = t0 + sigma * delta
        if ok(t):
            return tuple(a + t * b for a, b in zip(n, u))
        delta /= 2
    return None  # pragma: no cover (t0 is strictly inside: a halving reaches it)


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


def _between(a, half_a, b, half_b):
    """Float directions (unit) at angles inside both cones of axes a, b and half-angles given, if
    the float geometry sees an overlap; a few, best first."""
    a = np.array([float(x) for x in a])
    b = np.array([float(x) for x in b])
    a /= math.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])
    b /= math.sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2])
    cos = min(1.0, max(-1.0, a[0] * b[0] + a[1] * b[1] + a[2] * b[2]))
    theta = math.acos(cos)
    out = []
    if theta < 1e-300:
        return [a, b]
    lo, hi = max(theta - half_b, 0.0), min(half_a, theta)
    for frac in (0.5, 0.25, 0.75, 0.0, 1.0):
        phi = lo + frac * (hi - lo)
        out.append((math.sin(theta - phi) * a + math.sin(phi) * b) / math.sin(theta))
    return out


def _rational(v):
    m = max(abs(x) for x in v)
    if not m or not math.isfinite(m):
        return None
    e = math.frexp(m)[1]
    return tuple(Fraction(float(math.ldexp(x, -e))) for x in v)


def _touching_ray(a, ma, b, mb):
    """The one common ray of two cones (axes a, b, tan of the half-angles ma, mb) that touch:
    at angle alpha_a from a towards b, ``sin(alpha_b) a^ + sin(alpha_a) b^`` (the angle between
    the axes is alpha_a + alpha_b), times ``sqrt(1+ma^2) sqrt(1+mb^2) |a| |b|``:
    ``mb sqrt(D_0) a + ma sqrt(D_1) b`` with ``D_0 = (1+ma^2)|b|^2``, ``D_1 = (1+mb^2)|a|^2``,
    exact in Q(sqrt D_0, sqrt D_1) (`closure.exact.surd`)."""
    from closure.exact.surd import Field

    F = Field()
    s0 = F.root((1 + ma * ma) * _dot(b, b))
    s1 = F.root((1 + mb * mb) * _dot(a, a))
    return tuple(s0 * (mb * x) + s1 * (ma * y) for x, y in zip(a, b))


def _coincident(c, n, mu):
    """(verdict, forces, wrench) for two contacts at one point."""
    a, b = n[0], _scale(n[1], -1)
    meet = _cones_meet(a, mu[0], b, mu[1])
    half = [math.atan(float(m)) for m in mu]
    torque = (Fraction(1), Fraction(0), Fraction(0))
    pure = (_scale(_cross(torque, c[0]), -1), torque)  # g_i = 0 at the common point
    if meet >= 0:
        # a and b themselves: a ray (mu = 0) inside the other cone is all of the intersection
        for v in _between(a, half[0], b, half[1]) + [np.array([float(x) for x in v]) for v in (a, b)]:
            f = _rational(v)
            if f is not None and _in_cone(f, n[0], mu[0]) and _in_cone(_scale(f, -1), n[1], mu[1]):
                return Verdict.EQUILIBRIUM, [f, _scale(f, -1)], pure
        if meet == 0:
            r = _touching_ray(a, mu[0], b, mu[1])
            return Verdict.EQUILIBRIUM, [r, tuple(-x for x in r)], pure
        raise ExactnessLimit("two coincident contacts whose cones overlap in a sliver thinner than a float "
                             "direction resolves: no rational common force found")
    # separate: h in the interiors of both dual cones (axes n_0, n_1, half-angles pi/2 - alpha_i)
    for v in _between(n[0], math.pi / 2 - half[0], n[1], math.pi / 2 - half[1]):
        h = _rational(v)
        if h is not None and _in_dual_interior(h, n[0], mu[0]) and _in_dual_interior(h, n[1], mu[1]):
            return Verdict.NO_EQUILIBRIUM, None, (_scale(h, -1), (Fraction(0),) * 3)
    raise ExactnessLimit("two coincident contacts whose dual cones overlap in a sliver: no rational "
                         "separating wrench found")


def decide(grasp, certify: bool = True):
    """(verdict, certificate or None, details) of a 3-D grasp with two contacts."""
    c, n, mu = _exact(grasp)
    details = {"contacts": 2, "certificate_path": "exact"}
    d = _sub(c[1], c[0])
    if not any(d):
        details["points"] = "coincident"
        v, forces, wrench = _coincident(c, n, mu)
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
            wrench = _separate(c, n, mu, d)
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
