"""Pass 2 of `closure.verify`: a certificate's claims about the grasp, checked exactly.

The grasp's floats are read exactly (`int_vector`: integers over a common denominator); the
certificate's numbers come from `closure.checker.arith.Arith`, which does every operation and sign.
`check_forces`: forces internal (sum f = 0, sum c x f = 0), not all zero, each in its cone
(if strict: each nonzero one in its cone's relative interior); `support`: the contacts with a
nonzero force; `check_wrench`: a nonzero wrench w with ``-g_i`` in each dual cone (its interior
if strict), ``g_i = w_f + w_t x c_i``, at every contact; `row_ok`: one force row's cone condition
with its own denominator (checked as rows are read, before anything spans rows); `span_rank`:
the rank of the wrenches of
a basis of each cone's span, over all contacts or a support set (a force closure needs all of
them). One row per contact, k rows (2 <= k <= 16; docs/design.md, section "Certificates").
"""

from __future__ import annotations

import math
from fractions import Fraction

from closure.checker.arith import Arith

__all__ = ["check_forces", "check_wrench", "int_vector", "row_ok", "span_rank", "support"]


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


#: A fixed prime for `_balance_mod` (Mersenne, 2^61 - 1); a random one is drawn per call too.
_PRIME = (1 << 61) - 1


def _is_prime(n: int) -> bool:
    """Miller-Rabin with the first twelve primes as bases: exact for n < 3.3e24."""
    bases = (2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37)
    if n < 2:
        return False
    for b in bases:
        if n % b == 0:
            return n == b
    d, r = n - 1, 0
    while not d & 1:
        d, r = d >> 1, r + 1
    for b in bases:
        x = pow(b, d, n)
        if x in (1, n - 1):
            continue
        for _ in range(r - 1):
            x = x * x % n
            if x == n - 1:
                break
        else:
            return False
    return True


def _random_prime() -> int:
    """A random 61-bit prime (the system's random source): a certificate cannot be written to
    pass `_balance_mod` for a prime it cannot know."""
    import random

    rng = random.SystemRandom()
    while True:
        n = rng.getrandbits(61) | (1 << 60) | 1
        if _is_prime(n):
            return n


def _balance_mod(A: Arith, cs, forces) -> bool:
    """sum f = 0 and sum c x f = 0 modulo primes dividing no denominator (a necessary
    condition, linear in the certificate's size: no common denominator is built), a fixed one
    and a random one: only the time can depend on the draw, never the answer. Rational
    certificates only: with radicands a zero may have nonzero coefficients. True when no
    prime applies."""
    if any(m for X, _ in forces for x in X for m in x):
        return True
    for p in (_PRIME, _random_prime()):
        dens = [Lc * Lf % p for (_, Lc), (_, Lf) in zip(cs, forces)]
        if not all(dens) or not all(Lf % p for _, Lf in forces):
            continue
        A.spend(sum(_limbs(x.get(0, 0)) for X, _ in forces for x in X) + _limbs_all(forces))
        d = len(forces[0][0])
        force = [0] * d
        moment = [0] * (1 if d == 2 else 3)
        for (C, _), (X, Lf), q in zip(cs, forces, dens):
            x = [v.get(0, 0) % p for v in X]
            inv = pow(Lf % p, -1, p)
            for j in range(d):
                force[j] += x[j] * inv
            c = [v % p for v in C]
            m = [c[0] * x[1] - c[1] * x[0]] if d == 2 else [
                c[1] * x[2] - c[2] * x[1], c[2] * x[0] - c[0] * x[2], c[0] * x[1] - c[1] * x[0]]
            inv = pow(q, -1, p)
            for j, v in enumerate(m):
                moment[j] += v * inv
        if any(v % p for v in force + moment):
            return False
    return True


def _limbs_all(forces) -> int:
    return sum((Lf.bit_length() >> 6) + 1 for _, Lf in forces)


def _limbs(v: int) -> int:
    return (abs(v).bit_length() >> 6) + 1


def row_ok(A: Arith, row, N, mu: Fraction, strict: bool) -> bool:
    """One force row's own condition, with its own denominator: in its closed cone, or (strict)
    zero or in its cone's relative interior (FORCE_CLOSURE: a zero force is allowed, the
    support S carries the closure and the caller checks the span over S)."""
    X, _ = row
    if strict and not any(A.sign(x) for x in X):
        return True
    return _in_cone(A, X, N, mu, strict)


def check_forces(A: Arith, cs, ns, mus, forces, strict: bool, rows_checked: bool = False) -> bool:
    """Forces internal, not all zero, each in its cone (strict: each nonzero one in its cone's
    relative interior; rows_checked: `row_ok` already holds for every row, as `closure.verify`
    checks rational rows while it reads them). The balance is checked modulo a prime first: a
    certificate failing it is refused before the common denominator of k rows (a product of up
    to 3k big integers, whose gcds are quadratic) is built. Rows not checked yet are checked
    last (an algebraic row's cone test, over its radicands, costs more than the balance)."""
    if not support(A, forces):
        return False
    if not _balance_mod(A, cs, forces):
        return False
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
    return rows_checked or all(row_ok(A, r, N, mu, strict) for r, N, mu in zip(forces, ns, mus))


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
