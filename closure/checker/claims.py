"""Pass 2 of `closure.verify`: a certificate's claims about the grasp, checked exactly.

The grasp's floats are read exactly (`int_vector`: integers over a common denominator); the
certificate's numbers come from `closure.checker.arith.Arith`, which does every operation and sign.
`check_forces`: forces internal (sum f = 0, sum c x f = 0), not all zero, each in its cone
(if strict: each nonzero one in its cone's relative interior); `support`: the contacts with a
nonzero force; `check_wrench`: a nonzero wrench w with ``-g_i`` in each dual cone (its interior
if strict), ``g_i = w_f + w_t x c_i``, at every contact; `span_rank`: the rank of the wrenches of
a basis of each cone's span, over all contacts or a support set (a force closure needs all of
them). One row per contact, k rows (2 <= k <= 16; docs/design.md, section "Certificates").
"""

from __future__ import annotations

import math
from fractions import Fraction

from closure.checker.arith import Arith

__all__ = ["check_forces", "check_wrench", "int_vector", "span_rank", "support"]


def int_vector(row) -> tuple[list, int]:
    """A row of floats as (integers C, L > 0) with row = C / L."""
    fr = [Fraction(float(x)) for x in row]
    L = math.lcm(*(f.denominator for f in fr))
    return [f.numerator * (L // f.denominator) for f in fr], L


def _cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def _strip2(X: list) -> list:
    """X / 2^k for the largest k that keeps it integral (the cone tests are scale-free,
    and common denominators of dyadic data leave such factors)."""
    k = min(((v & -v).bit_length() - 1 for x in X for v in x.values()), default=0)
    return [{m: v >> k for m, v in x.items()} for x in X] if k else X


def _dot_int(A: Arith, X: list, N: list) -> dict:
    """sum_k X[k] N[k] for algebraic X and integer N."""
    out: dict = {}
    for x, n in zip(X, N):
        if n:
            out = A.add(out, x, 1, n)
    return out


def _norm2(A: Arith, X: list) -> dict:
    out: dict = {}
    for x in X:
        out = A.add(out, A.mul(x, x))
    return out


# The cone and dual-cone tests below are a second, independent copy of
# `closure.core.cone.in_cone` / `in_dual` on purpose: the checker must not share
# decision code with what it checks (an error there would otherwise be confirmed by
# its own copy). tests/test_architecture.py holds verify to that.
def _in_cone(A: Arith, X, N, mu: Fraction, strict: bool) -> bool:
    """X in the friction cone of (N, mu) (relative interior if strict); X, N up to positive scale."""
    a, b = mu.numerator, mu.denominator
    X = _strip2(X)
    xn = _dot_int(A, X, N)
    s = A.sign(xn)
    if s < 0 or (strict and s == 0):
        return False
    nn = sum(n * n for n in N)
    # b^2 (|n|^2 |x|^2 - (1 + mu^2)(x.n)^2)
    q = A.sign(A.add(_norm2(A, X), A.mul(xn, xn), b * b * nn, -(a * a + b * b)))
    if strict:
        return q == 0 if a == 0 else q < 0
    return q <= 0


def _in_dual(A: Arith, H, N, mu: Fraction, strict: bool) -> bool:
    """H in the dual cone of (N, mu) (its interior if strict); H, N up to positive scale."""
    a, b = mu.numerator, mu.denominator
    H = _strip2(H)
    hn = _dot_int(A, H, N)
    s = A.sign(hn)
    if s < 0 or (strict and s == 0):
        return False
    nn = sum(n * n for n in N)
    # b^2 (mu^2 |n|^2 |h|^2 - (1 + mu^2)(h.n)^2)
    q = A.sign(A.add(_norm2(A, H), A.mul(hn, hn), a * a * nn, -(a * a + b * b)))
    return q < 0 if strict else q <= 0


def _moment_int(A: Arith, C: list, X: list) -> list:
    """C x X (2-D: the scalar C0 X1 - C1 X0) for integer C and algebraic X."""
    if len(C) == 2:
        return [A.add(X[1], X[0], C[0], -C[1])]
    return [A.add(X[2], X[1], C[1], -C[2]),
            A.add(X[0], X[2], C[2], -C[0]),
            A.add(X[1], X[0], C[0], -C[1])]


def check_forces(A: Arith, cs, ns, mus, forces, strict: bool) -> bool:
    d = len(ns[0])
    L = 1
    for _, Lf in forces:
        L = A.lcm(L, Lf)
    for j in range(d):  # sum f = 0
        total: dict = {}
        for X, Lf in forces:
            total = A.add(total, X[j], 1, A.idiv(L, Lf))
        if A.sign(total):
            return False
    # sum c x f = 0, over a common denominator of the c_i and f_i
    dens = [A.imul(Lc, Lf) for (_, Lc), (_, Lf) in zip(cs, forces)]
    M = 1
    for q in dens:
        M = A.lcm(M, q)
    moments = [(_moment_int(A, C, X), A.idiv(M, q)) for (C, _), (X, _), q in zip(cs, forces, dens)]
    for j in range(len(moments[0][0])):
        total = {}
        for mom, k in moments:
            total = A.add(total, mom[j], 1, k)
        if A.sign(total):
            return False
    S = support(A, forces)
    if not S:
        return False
    if strict:
        # FORCE_CLOSURE: a zero force is allowed (the support S carries the closure, the
        # caller checks the span over S); every nonzero force is in its cone's relative interior
        return all(_in_cone(A, forces[i][0], ns[i], mus[i], True) for i in S)
    return all(_in_cone(A, X, N, mu, False) for (X, _), N, mu in zip(forces, ns, mus))


def support(A: Arith, forces) -> list:
    """The contacts (indices) whose force is not the zero vector."""
    return [i for i, (X, _) in enumerate(forces) if any(A.sign(x) for x in X)]


def check_wrench(A: Arith, cs, ns, mus, wrench, strict: bool) -> bool:
    (Wf, Lf), (Wt, Lt) = wrench
    if not any(A.sign(x) for x in Wf + Wt):
        return False
    for (C, Lc), N, mu in zip(cs, ns, mus):
        # g = w_f + w_t x c (2-D: w_f + w_t perp(c)), times Lf Lt Lc > 0; h = -g
        k = A.imul(Lt, Lc)
        if len(C) == 2:
            t = Wt[0]
            G = [A.add(Wf[0], t, k, -A.imul(C[1], Lf)), A.add(Wf[1], t, k, A.imul(C[0], Lf))]
        else:
            txc = [A.add(Wt[1], Wt[2], C[2], -C[1]),
                   A.add(Wt[2], Wt[0], C[0], -C[2]),
                   A.add(Wt[0], Wt[1], C[1], -C[0])]
            G = [A.add(w, x, k, Lf) for w, x in zip(Wf, txc)]
        if not _in_dual(A, [A.scale(g, -1) for g in G], N, mu, strict):
            return False
    return True


def _rank(rows):
    A = [list(r) for r in rows]
    rank, ncols = 0, len(A[0]) if A else 0
    for col in range(ncols):
        piv = next((i for i in range(rank, len(A)) if A[i][col] != 0), None)
        if piv is None:
            continue
        A[rank], A[piv] = A[piv], A[rank]
        for i in range(rank + 1, len(A)):
            if A[i][col] != 0:
                fac = A[i][col] / A[rank][col]
                A[i] = [a - fac * b for a, b in zip(A[i], A[rank])]
        rank += 1
    return rank


def span_rank(grasp, contacts=None) -> int:
    """Rank of the wrenches (f, c x f) over a basis f of each cone's span, for the
    contacts given (indices; all of them by default)."""
    d = grasp.dim
    rows = []
    idx = range(len(grasp.points)) if contacts is None else contacts
    for ci, ni, mi in ((grasp.points[i], grasp.normals[i], grasp.mu[i]) for i in idx):
        c = [Fraction(float(x)) for x in ci]
        basis = [[Fraction(float(x)) for x in ni]] if mi == 0 else [
            [Fraction(int(j == k)) for k in range(d)] for j in range(d)]
        for f in basis:
            m = [c[0] * f[1] - c[1] * f[0]] if d == 2 else _cross(c, f)
            rows.append(f + m)
    return _rank(rows)
