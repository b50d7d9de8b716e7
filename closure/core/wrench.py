"""Wrenches and the dual test: a wrench direction no grasp force can produce.

The wrench of a force f at c is (f, c x f). A grasp is not in force closure
iff some w != 0 has ``w . (G f) <= 0`` for every admissible f, and it has no
equilibrium iff some w has ``w . (G f) < 0`` for every nonzero admissible f
(theorems of the alternative). Per contact this reads
``-g_i in K_i*`` (strictly: in its interior) with ``g_i = w_f + w_t x c_i``
(2-D: ``w_f + w_t perp(c_i)``), checked on the cone's edges.

In the plane (2-D, or the contact plane of a 3-D grasp) those conditions
are rows ``-W(e) . w >= 0`` for the edges e of each planar cone, and the same
point test as for internal forces (`point_test`) finds w. A 3-D grasp then
needs w lifted out of the plane: the out-of-plane part of g_i is an affine
function of c_i, free at three non-collinear contacts, so each contact gets
its own offset s_i along the plane normal nu. For a cone the plane cuts,
``-(g_i + s nu) in K_i*`` is a quadratic condition in s whose best value is
the parabola's vertex (rational); for a cone the plane only touches or
misses, a large enough |s| on the cone's side works, or (for the closed
condition) the pure out-of-plane wrench alone.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np

from closure.core.cone import ConeKind, in_dual
from closure.core.point_test import run_point_test
from closure.exact.predicate import lazy
from closure.exact.surd import exact_sign
from closure.exact.vector import cross3, dot, sub

__all__ = ["dual_rows_2d", "dual_rows_3d", "planar_wrench", "lift_3d", "to_input_frame"]




def dual_rows_2d(c, gens):
    rows = []
    for i in range(3):
        d = sub(c[i], c[0])
        for e in gens[i]:
            rows.append([-e[0], -e[1], -(d[0] * e[1] - d[1] * e[0])])
    return rows


def dual_rows_3d(c, gens):
    u0, v0 = sub(c[1], c[0]), sub(c[2], c[0])
    nu = cross3(u0, v0)
    rows = []
    for i in range(3):
        d = sub(c[i], c[0])
        for e in gens[i]:
            rows.append([-dot(u0, e), -dot(v0, e), -dot(cross3(d, e), nu)])
    return rows


def planar_wrench(ctx, rows_af, rows_ex, strict: bool, accept=None):
    """A planar dual wrench (exact), strictly feasible if `strict`, else nonzero.

    Returns None if none exists (then the primal verdict was wrong: a bug).
    """
    from closure.core.certificate import interior_point, some_point

    k = len(rows_af)
    if k == 0:
        return [0, 0, 0] if strict else None
    rows_ex = lazy(rows_ex)  # the exact rows, built once for every test below
    t = run_point_test(ctx, rows_af, rows_ex, [True] * k, 3)
    if strict and t.strict:
        return interior_point(t, accept)
    if not strict and t.nonempty:
        return some_point(t)
    # the rows span at most a plane: work inside their span
    live = [p for p in range(len(t.subsets)) if t.nonzero[p]]
    if live:  # rank 2: basis from an independent pair
        a, b = t.subsets[live[0]]
        basis_af = [rows_af[a], rows_af[b]]
        r2_af = [[dot(r, basis_af[0]), dot(r, basis_af[1])] for r in rows_af]

        def r2_ex():
            R = rows_ex()
            return [[dot(r, R[a]), dot(r, R[b])] for r in R]

        t2 = run_point_test(ctx, r2_af, r2_ex, [True] * k, 2)
        if strict:
            if not t2.strict:
                return None
            if accept is not None:  # a float point of the span, checked exactly by `accept`
                w = _float_span_point(t2, basis_af)
                if w is not None and accept(w):
                    return w
            ab = interior_point(t2)
        else:
            if not t2.nonempty:
                return None
            ab = some_point(t2)
        R = rows_ex()
        return [ab[0] * R[a][j] + ab[1] * R[b][j] for j in range(3)]
    # rank 1: every row is a multiple of the first
    R = rows_ex()
    r0 = R[0]
    if strict:
        for orient in (1, -1):
            w = [orient * x for x in r0]
            if all(exact_sign(dot(r, w)) > 0 for r in R):
                return w
        return None
    for e in ([1, 0, 0], [0, 1, 0], [0, 0, 1]):
        w = cross3(r0, e)
        if any(exact_sign(x) != 0 for x in w):
            return w
    return None


def _float_span_point(t2, basis_af):
    """The rounded float sum of t2's passing candidates mapped through the basis, or None.

    Only a guess for `accept` to check exactly: with huge or tiny rows the
    float values overflow or underflow (inf, NaN, all zero), and then the
    exact interior point serves instead.
    """
    with np.errstate(all="ignore"):
        ab = np.zeros(2)
        for p, o in t2.passing:
            v = t2.approx[p] * o
            m = np.max(np.abs(v))
            if np.isfinite(m) and m > 0:
                ab += v / m
        w = [ab[0] * basis_af[0][j].v + ab[1] * basis_af[1][j].v for j in range(3)]
    if not (all(np.isfinite(w)) and any(w)):
        return None
    return [Fraction(float(x)) for x in w]


def _dual_quadratic(h0, nu, n, mu):
    """q(s) = mu^2 |n|^2 |h|^2 - (1+mu^2)(h.n)^2 for h = h0 - s nu: (a, b, c)."""
    nn, mm, w = dot(n, n), mu * mu, 1 + mu * mu
    hn, vn = dot(h0, n), dot(nu, n)
    a = mm * nn * dot(nu, nu) - w * vn * vn
    b = -2 * mm * nn * dot(h0, nu) + 2 * w * hn * vn
    c = mm * nn * dot(h0, h0) - w * hn * hn
    return a, b, c


def dual_holds(c, n, mu, wf, wt, strict) -> bool:
    """-g_i in K_i* (interior if strict) for every contact; 3-D, moments about c[0]."""
    for ci, ni, mi in zip(c, n, mu):
        g = [a + b for a, b in zip(wf, cross3(wt, sub(ci, c[0])))]
        if not in_dual([-x for x in g], ni, mi, strict):
            return False
    return True


def lift_3d(c, n, mu, kinds, wt, strict: bool):
    """3-D wrench (w_f, w_t), moments about c[0], from the planar one wt = (p, q, tau).

    kinds: each contact's planar `ConeKind`.

    wt None means the pure out-of-plane wrench (closed condition only).
    """
    u0, v0 = sub(c[1], c[0]), sub(c[2], c[0])
    nu = cross3(u0, v0)
    if wt is None:
        i = next(t for t in range(3) if kinds[t] is not ConeKind.WEDGE)
        sv = exact_sign(dot(nu, n[i]))
        s = [0, 0, 0]
        s[i] = -sv if sv else 1
        wf, wtq = [0, 0, 0], [0, 0, 0]
    else:
        p, q, tau = wt
        wf = [p * u0[j] + q * v0[j] for j in range(3)]
        wtq = [tau * nu[j] for j in range(3)]
        s = []
        for i in range(3):
            g = [wf[j] + x for j, x in enumerate(cross3(wtq, sub(c[i], c[0])))]
            h0 = [-x for x in g]
            a, b, cc = _dual_quadratic(h0, nu, n[i], mu[i])
            if kinds[i] is ConeKind.WEDGE:
                si = -b / (2 * a)
            else:
                si = _far_offset(h0, nu, n[i], mu[i], strict)
            s.append(si)
    lam = s[0]
    al, be = s[2] - s[0], s[0] - s[1]
    wf3 = [wf[j] + lam * nu[j] for j in range(3)]
    wt3 = [wtq[j] + al * u0[j] + be * v0[j] for j in range(3)]
    return wf3, wt3


def _far_offset(h0, nu, n, mu, strict):
    """An offset s putting h0 - s nu in K* (strictly if asked), for a cone the plane misses
    or only touches (exact; h0 may be a Surd).

    With s = -sign(nu.n) 2^k, h.n grows like 2^k |nu.n| and the dual form
    ``q = a s^2 + b s + c`` (`_dual_quadratic`) ends up negative: a < 0 for a
    cone the plane misses (nu strictly inside K*), and for one it touches
    along a ray r (a = 0) the linear term wins, as h0 . r > 0. How large 2^k
    must be depends on the ratios of the inputs: 2^4870 for a grasp mixing
    1e170, 5e-324 and mu = 1e20 (a search doubling from 1 gave up at 2^4000).
    So k gallops (0, 1, 2, 4, 8, ...) to a power that works, then bisects
    back to a small one: a few dozen exact tests.
    """
    sv = exact_sign(dot(nu, n))
    if sv == 0:
        return 0

    def works(k):
        s = -sv * Fraction(2) ** k
        return in_dual([a - s * b for a, b in zip(h0, nu)], n, mu, strict)

    if works(0):
        return Fraction(-sv)
    lo, hi = 0, 1
    while not works(hi):
        lo, hi = hi, 2 * hi
        if hi > 1 << 24:  # unreachable: a power of two beyond every root works
            raise AssertionError("no offset found")
    while hi - lo > 1:  # works(hi) holds throughout
        mid = (lo + hi) // 2
        if works(mid):
            hi = mid
        else:
            lo = mid
    return -sv * Fraction(2) ** hi


def to_input_frame(dim, c0, scale, wf, wt):
    """Moments about c0 (scaled frame) to moments about the input origin."""
    if dim == 2:
        wf0 = [wf[0] + wt * c0[1], wf[1] - wt * c0[0]]
        return wf0, wt * scale
    wf0 = [a - b for a, b in zip(wf, cross3(wt, c0))]
    return wf0, [x * scale for x in wt]
