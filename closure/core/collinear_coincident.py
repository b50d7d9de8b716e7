"""A marginal equilibrium of three contacts at one point (`coincident`), exactly.

An equilibrium f_0 + f_1 + f_2 = 0 exists iff the open dual cones int K_i* have no common
point h (Gordan). If the closed duals still share an h != 0 (a marginal equilibrium), every
equilibrium is orthogonal to it: f_i in K_i with h.f_i = 0, so f_i = lambda_i r_i with
r_i = |h|^2 n_i - (h.n_i) h when h is on the boundary of K_i*, and f_i = 0 when it is
inside. Such an h lies on the boundaries of two duals (the duals are strictly convex, or
half-spaces for mu = 0), so it is among the finitely many rays of dK_i* n dK_j*: with
h.n_i = 1, h.n_j = rho = sqrt((1 + mu_i^2) mu_j^2 |n_j|^2 / ((1 + mu_j^2) mu_i^2 |n_i|^2)),
h = alpha n_i + beta n_j +- sqrt(D) (n_i x n_j), alpha, beta in Q(rho), D in Q(rho): an
algebraic certificate over t* = rho (degree 2) with one radicand. The lambdas are the 2x2
minors of the r_i in the plane orthogonal to h (or a two-finger squeeze r_i, r_j).
"""

from __future__ import annotations

from fractions import Fraction

import flint
from flint import arb, fmpq_poly

from closure.core.collinear_exact import (
    POLY_X,
    PREC,
    TNum,
    Tower,
    algebraic_spec,
    fq,
    locked,
    real_roots,
    rsqrt,
)
from closure.core.cone import in_cone, in_dual
from closure.exact.surd import Field, exact_sign
from closure.exact.vector import cross3, dot

__all__ = ["coincident"]


def _det3(a, b, c):
    return dot(a, cross3(b, c))


def _coincident_candidates(n, mu, ring, only=None):
    """[(pair, h)] over the ring (k, sqrt, rho(R)): boundary rays of two duals, two per pair
    (or none), for every pair or `only` one."""
    k, sqrt, rho_of = ring
    out = []
    for i in range(3):
        for j in range(i + 1, 3):
            a, b = (i, j) if mu[i] > 0 or mu[j] == 0 else (j, i)  # a frictionless one second
            if only is not None and (a, b) != only:
                continue
            m = cross3(n[a], n[b])
            det = dot(m, m)
            if det == 0:
                continue
            Na, Nb, G = dot(n[a], n[a]), dot(n[b], n[b]), dot(n[a], n[b])
            if mu[a] > 0 and mu[b] > 0:
                R = (1 + mu[a] ** 2) * mu[b] ** 2 * Nb / ((1 + mu[b] ** 2) * mu[a] ** 2 * Na)
                rho = rho_of(R)
                if rho is None:
                    continue
                al = (k(Nb) - k(G) * rho) * k(1 / det)
                be = (k(Na) * rho - k(G)) * k(1 / det)
                H2 = k((1 + mu[a] ** 2) / (mu[a] ** 2 * Na))
            elif mu[a] > 0:  # b frictionless: h.n_b = 0, h.n_a = 1
                al, be = k(Nb / det), k(-G / det)
                H2 = k((1 + mu[a] ** 2) / (mu[a] ** 2 * Na))
            else:
                al = be = k(0)
                H2 = k(det)
            base = [al * k(x) + be * k(y) for x, y in zip(n[a], n[b])]
            D = (H2 - dot(base, base)) * k(1 / det)
            z = sqrt(D)
            if z is None:
                continue
            for s in (1, -1):
                out.append(((a, b), [x + k(s * w) * z for x, w in zip(base, m)]))
    return out


def _coincident_forces(n, mu, h, k, choice):
    """Forces for a tangent set: ("three",) minors or ("pair", i, j)."""
    hh = dot(h, h)
    r = [[hh * k(x) for x in ni] for ni in n]
    r = [[x - dot(h, [k(y) for y in ni]) * y for x, y in zip(ri, h)] for ri, ni in zip(r, n)]
    zero = [k(0)] * 3
    if choice[0] == "three":
        lam = [_det3(r[1], r[2], h), _det3(r[2], r[0], h), _det3(r[0], r[1], h)]
        sgn = choice[1]
        return [[k(sgn) * lam[i] * x for x in r[i]] for i in range(3)]
    _, i, j = choice
    f = [zero, zero, zero]
    f[i] = [dot(r[j], r[j]) * x for x in r[i]]
    f[j] = [-dot(r[i], r[j]) * x for x in r[j]]
    return f


@locked
def coincident(c, n, mu):
    """A marginal equilibrium of three contacts at one point (Fractions): ("forces", ...),
    ("algebraic", spec) or None."""
    from closure.checker.algebraic import check_algebraic_force

    old = flint.ctx.prec
    flint.ctx.prec = PREC
    try:
        def ak(x):
            return arb(fq(Fraction(x)))

        def asqrt(x):  # a tangency has D = 0 exactly: a tiny negative ball is a zero
            v = x.mid()
            return v.sqrt() if v >= 0 else (arb(0) if v > -arb(2) ** (-PREC // 2) else None)

        num = _coincident_candidates(n, mu, (ak, asqrt, lambda R: ak(R).sqrt()))
        tol = arb(2) ** (-PREC // 3)
        inside = []  # candidates in every closed dual: corners of the common part, if any
        for idx, (pair, h) in enumerate(num):
            hn = [dot(h, [ak(x) for x in ni]) for ni in n]
            hh = dot(h, h)
            choices = []
            tangent = []
            ok = True
            for j in range(3):
                S = ak(1 + mu[j] ** 2) * hn[j] * hn[j] - ak(mu[j] ** 2 * dot(n[j], n[j])) * hh
                scale = tol * (1 + abs(hh.mid()) * ak(dot(n[j], n[j])))
                if hn[j].mid() < -scale or S.mid() < -scale * (1 + abs(S.mid())):
                    ok = False  # h is outside K_j*
                if abs(S.mid()) <= scale * (1 + hh.mid()) or (mu[j] == 0 and abs(hn[j].mid()) <= scale):
                    tangent.append(j)
            if ok:
                inside.append(h)
            if not ok or len(tangent) < 2:
                continue
            if len(tangent) == 3:
                choices += [("three", 1), ("three", -1)]
            choices += [("pair", a, b) for a in tangent for b in tangent if a < b]
            got = _coincident_witness(c, n, mu, pair, idx, choices, check_algebraic_force)
            if got is not None:
                return got
        return _coincident_separator(n, mu, inside)
    finally:
        flint.ctx.prec = old


def _coincident_separator(n, mu, corners):
    """No marginal equilibrium: the open duals may still share only a sliver (a lens of two
    cones, or a triangle of three) too thin for a rounded SOCP point. The mean of its corners
    is strictly inside; rounded at 2^-250 it is kept if h.n_i > 0 and
    mu_i^2 |n_i|^2 |h|^2 < (1 + mu_i^2)(h.n_i)^2 for every contact, exactly.
    ("separator", h) or None."""
    from itertools import combinations

    unit = []
    for h in corners:
        norm = dot(h, h).sqrt()
        unit.append([x / norm for x in h])
    for size in (2, 3, 1):
        for sub_ in combinations(unit, size):
            mean = [sum((v[j] for v in sub_), arb(0)) for j in range(3)]
            h = [Fraction(int((x * arb(2) ** 250).mid().floor().unique_fmpz()), 2 ** 250) for x in mean]
            if all(in_dual(h, ni, mi, strict=True) for ni, mi in zip(n, mu)):
                return "separator", h
    return None



def _coincident_witness(c, n, mu, pair, idx, choices, checker):
    a, b = pair
    if mu[a] > 0 and mu[b] > 0:
        R = (1 + mu[a] ** 2) * mu[b] ** 2 * dot(n[b], n[b]) / ((1 + mu[b] ** 2) * mu[a] ** 2 * dot(n[a], n[a]))
        irrational = rsqrt(R) is None
    else:
        irrational = False
    if not irrational:
        field = Field()

        def root(x):
            return field.root(x) if x >= 0 else None

        def k(x):
            return Fraction(x)
        h = [hh for (p, hh) in _coincident_candidates(n, mu, (k, root, rsqrt), only=pair)]
        h = h[idx % 2] if len(h) == 2 else None
        if h is None:
            return None
        for ch in choices:
            f = _coincident_forces(n, mu, h, k, ch)
            if any(exact_sign(x) != 0 for fi in f for x in fi) and \
                    all(in_cone(fi, ni, mi) for fi, ni, mi in zip(f, n, mu)) and \
                    all(exact_sign(f[0][j] + f[1][j] + f[2][j]) == 0 for j in range(3)):
                return "forces", f
        return None
    P = fmpq_poly([fq(-R), 0, 1])
    got = real_roots([P], PREC)
    if got is None:
        return None
    roots = [r for r in got[0] if not isinstance(r, Fraction) and r.lo > 0]
    if len(roots) != 1:
        return None
    rt = roots[0]
    for ch in choices:
        T = Tower(rt.P)
        tstar = TNum(T, {0: POLY_X % T.P})

        def tsqrt(x, T=T):
            try:
                return T.sqrt(x)
            except ValueError:
                return None
        h = [hh for (p, hh) in _coincident_candidates(n, mu, (T.k, tsqrt, lambda R, t=tstar: t), only=pair)]
        if len(h) != 2:
            return None
        f = _coincident_forces(n, mu, h[idx % 2], T.k, ch)
        spec = algebraic_spec(T, rt, f)
        if checker(c, n, mu, spec):
            return "algebraic", spec
    return None
