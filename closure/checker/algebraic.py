"""Fraction-only checker of an internal force over a real algebraic number.

Some marginal equilibria of collinear 3-D grasps have no force in a
multi-quadratic extension of Q: the plane of the forces is spanned by the
contacts' line and a direction ``b1 + t* b2`` with t* a root of a polynomial
of higher degree. Such a certificate carries (certificate field
``"algebraic_force"``)::

    {"root": {"polynomial": ["p0", "p1", ..., "pd"],   # integers, low degree first
              "interval": ["l", "r"]},                 # rationals, l < r
     "radicands": [D_0, ...],                           # polynomials in t* (lists of rationals)
     "force": [[x, y, z], [x, y, z], [x, y, z]]}        # numbers, below

A number is a list over bit masks m = 0 .. 2^k - 1 of polynomials in t*
(each a list of rational strings, low degree first): the coefficient of
``prod_{j in m} sqrt(D_j(t*))``. The checker proves, with Fractions only:

* (l, r) holds exactly one root t* of P (Descartes' rule of signs on the
  Moebius transform of P gives exactly one sign variation; then the root is
  simple, and P(l), P(r) have opposite signs);
* every radicand is > 0 at t*;
* the forces are internal (sum f = 0, sum c x f = 0), not all zero, and each
  in its closed cone (f.n >= 0, |n|^2 |f|^2 - (1 + mu^2)(f.n)^2 <= 0).

Signs in Q(t*): q(t*) = 0 is proved by P | q (so an honest certificate uses
an irreducible P); a nonzero sign by bisecting (l, r) with exact rationals
until a derivative bound separates q from zero. A sign in the extension by
``sign(a + b sqrt D) = sign(a) * sign(a^2 - b^2 D)`` when the signs of a, b
differ. Work is bounded before any arithmetic (degree, digits, number of
radicands, bisection steps), so a forged certificate is rejected quickly.
"""

from __future__ import annotations

import re
from fractions import Fraction

__all__ = ["check_algebraic_force", "MAX_DEGREE", "MAX_RADICANDS"]

# What `closure.check` writes is far inside these (degree <= 8, a few hundred digits).
MAX_DEGREE = 8         # degree of P
MAX_RADICANDS = 2      # the forces of `check` use at most two
MAX_DIGITS = 400       # characters of one rational string
MAX_TOTAL = 12000      # characters of all the strings together
MAX_BISECTIONS = 64    # per certificate, in total: an honest interval is already ~2^-300 wide

_RATIONAL = re.compile(r"-?[0-9]+(/[0-9]+)?")
_INTEGER = re.compile(r"-?[0-9]+")


class _Reject(Exception):
    pass


class _Budget:
    chars = 0


def _rational(s, integer=False, budget=None) -> Fraction:
    if not isinstance(s, str) or len(s) > MAX_DIGITS:
        raise _Reject("number")
    if budget is not None:
        budget.chars += len(s)
        if budget.chars > MAX_TOTAL:
            raise _Reject("too large")
    if not (_INTEGER if integer else _RATIONAL).fullmatch(s):
        raise _Reject("number")
    v = Fraction(s)
    return v


def _poly(v, maxlen, budget) -> list:
    if not isinstance(v, list) or len(v) > maxlen:
        raise _Reject("polynomial")
    return _trim([_rational(x, budget=budget) for x in v])


def _trim(p):
    p = list(p)
    while p and p[-1] == 0:
        p.pop()
    return p


# ---- polynomials over Q (lists, low degree first) -------------------------------------

def _add(p, q):
    n = max(len(p), len(q))
    return _trim([(p[i] if i < len(p) else 0) + (q[i] if i < len(q) else 0) for i in range(n)])


def _mul(p, q):
    if not p or not q:
        return []
    out = [Fraction(0)] * (len(p) + len(q) - 1)
    for i, a in enumerate(p):
        if a:
            for j, b in enumerate(q):
                out[i + j] += a * b
    return _trim(out)


def _eval(p, x):
    s = Fraction(0)
    for a in reversed(p):
        s = s * x + a
    return s


def _taylor_shift(p, a):
    """p(x + a)."""
    p = list(p)
    n = len(p)
    for i in range(n):
        for j in range(n - 2, i - 1, -1):
            p[j] += a * p[j + 1]
    return p


def _variations(p):
    s = [x for x in p if x != 0]
    return sum(1 for a, b in zip(s, s[1:]) if (a > 0) != (b > 0))


def _one_root(P, lo, hi) -> bool:
    """Exactly one root of P in (lo, hi), simple (Descartes on the Moebius transform)."""
    q = _taylor_shift(P, lo)                              # roots in (0, hi - lo)
    w = hi - lo
    q = [a * w ** k for k, a in enumerate(q)]             # roots in (0, 1)
    q = list(reversed(q))                                 # roots in (1, inf)
    q = _taylor_shift(q, Fraction(1))                     # roots in (0, inf)
    return _variations(q) == 1


class _Root:
    """t*, the root of P in (lo, hi); bisects on demand within a shared budget."""

    def __init__(self, P, lo, hi):
        self.P, self.lo, self.hi = P, lo, hi
        self.slo = _sgn(_eval(P, lo))
        self.exact = None  # t* itself when a midpoint hits it
        self.budget = MAX_BISECTIONS

    def reduce(self, q):
        """q mod P."""
        q = list(q)
        P = self.P
        d = len(P) - 1
        while len(q) - 1 >= d and q:
            f = q[-1] / P[-1]
            k = len(q) - 1 - d
            for i in range(d + 1):
                q[k + i] -= f * P[i]
            q = _trim(q)
        return q

    def sign(self, q) -> int:
        q = self.reduce(q)
        if not q:
            return 0
        while True:
            if self.exact is not None:
                return _sgn(_eval(q, self.exact))
            mid = (self.lo + self.hi) / 2
            half = (self.hi - self.lo) / 2
            v = _eval(q, mid)
            m = max(abs(self.lo), abs(self.hi))
            bound = sum(k * abs(a) * m ** (k - 1) for k, a in enumerate(q) if k) * half
            if abs(v) > bound:
                return _sgn(v)
            if self.budget <= 0:
                raise _Reject("cannot separate a value from zero")
            self.budget -= 1
            s = _sgn(_eval(self.P, mid))
            if s == 0:
                self.exact = mid
            elif s == self.slo:
                self.lo = mid
            else:
                self.hi = mid


def _sgn(x):
    return (x > 0) - (x < 0)


class _Num:
    """sum_m c[m](t*) prod_{j in m} sqrt(D_j(t*)); c[m] polynomials reduced mod P."""

    __slots__ = ("c", "F")

    def __init__(self, c, F):
        self.F = F
        self.c = {m: v for m, v in c.items() if v}

    def __add__(self, o):
        c = dict(self.c)
        for m, v in o.c.items():
            c[m] = _add(c.get(m, []), v)
        return _Num(c, self.F)

    def __neg__(self):
        return _Num({m: [-a for a in v] for m, v in self.c.items()}, self.F)

    def __sub__(self, o):
        return self + (-o)

    def __mul__(self, o):
        F = self.F
        c: dict = {}
        for m1, v1 in self.c.items():
            for m2, v2 in o.c.items():
                v = _mul(v1, v2)
                for j, D in enumerate(F.rad):
                    if (m1 >> j) & 1 and (m2 >> j) & 1:
                        v = F.root.reduce(_mul(v, D))
                c[m1 ^ m2] = F.root.reduce(_add(c.get(m1 ^ m2, []), v))
        return _Num(c, F)

    def sign(self) -> int:
        c = self.c
        if not c:
            return 0
        top = max(c).bit_length() - 1
        if top < 0:
            return self.F.root.sign(c[0])
        bit = 1 << top
        a = _Num({m: v for m, v in c.items() if not m & bit}, self.F)
        b = _Num({m ^ bit: v for m, v in c.items() if m & bit}, self.F)
        sa, sb = a.sign(), b.sign()
        if sb == 0:
            return sa
        if sa == 0 or sa == sb:
            return sb
        D = _Num({0: self.F.rad[top]}, self.F)
        return sa * (a * a - b * b * D).sign()


class _Field:
    def __init__(self, root, rad):
        self.root, self.rad = root, rad

    def const(self, x):
        return _Num({0: _trim([Fraction(x)])}, self)


def _parse(spec):
    if not isinstance(spec, dict) or set(spec) != {"root", "radicands", "force"}:
        raise _Reject("fields")
    budget = _Budget()
    root = spec["root"]
    if not isinstance(root, dict) or set(root) != {"polynomial", "interval"}:
        raise _Reject("root")
    praw = root["polynomial"]
    if not isinstance(praw, list) or not 2 <= len(praw) <= MAX_DEGREE + 1:
        raise _Reject("degree")
    P = _trim([_rational(x, integer=True, budget=budget) for x in praw])
    if len(P) < 2:
        raise _Reject("degree")
    iv = root["interval"]
    if not isinstance(iv, list) or len(iv) != 2:
        raise _Reject("interval")
    lo, hi = _rational(iv[0], budget=budget), _rational(iv[1], budget=budget)
    if not lo < hi:
        raise _Reject("interval")
    d = len(P) - 1
    rad = spec["radicands"]
    if not isinstance(rad, list) or len(rad) > MAX_RADICANDS:
        raise _Reject("radicands")
    rad = [_poly(D, d, budget) for D in rad]
    forces = spec["force"]
    if not isinstance(forces, list) or len(forces) != 3:
        raise _Reject("force")
    size = 1 << len(rad)
    out = []
    for f in forces:
        if not isinstance(f, list) or len(f) != 3:
            raise _Reject("force")
        row = []
        for x in f:
            if not isinstance(x, list) or len(x) != size:
                raise _Reject("number")
            row.append([_poly(v, d, budget) for v in x])
        out.append(row)
    return P, lo, hi, rad, out


def _dot(a, b):
    s = a[0] * b[0]
    for x, y in zip(a[1:], b[1:]):
        s = s + x * y
    return s


def check_algebraic_force(c, n, mu, spec) -> bool:
    """True iff `spec` proves a nonzero internal force in the closed cones.

    c, n: three 3-vectors of Fractions (the input, exactly); mu: three Fractions.
    """
    try:
        P, lo, hi, rad, forces = _parse(spec)
        if _eval(P, lo) == 0 or _eval(P, hi) == 0 or not _one_root(P, lo, hi):
            return False
        root = _Root(P, lo, hi)
        rad = [root.reduce(D) for D in rad]
        F = _Field(root, rad)
        if any(root.sign(D) <= 0 for D in rad):
            return False
        f = [[_Num({m: root.reduce(v) for m, v in enumerate(x)}, F) for x in row] for row in forces]
        C = [[F.const(x) for x in ci] for ci in c]
        total = [f[0][j] + f[1][j] + f[2][j] for j in range(3)]
        mom = [F.const(0)] * 3
        for ci, fi in zip(C, f):
            m = [ci[1] * fi[2] - ci[2] * fi[1], ci[2] * fi[0] - ci[0] * fi[2], ci[0] * fi[1] - ci[1] * fi[0]]
            mom = [a + b for a, b in zip(mom, m)]
        if any(x.sign() != 0 for x in total + mom):
            return False
        if not any(x.sign() != 0 for row in f for x in row):
            return False
        # the closed-cone test, written here again on purpose (as in `closure.verify`): the
        # checker shares no code with `closure.core.cone`, which it checks
        for fi, ni, mi in zip(f, n, mu):
            N = [F.const(x) for x in ni]
            fn = _dot(fi, N)
            q = F.const(_dot(ni, ni)) * _dot(fi, fi) - F.const(1 + mi * mi) * fn * fn
            if fn.sign() < 0 or q.sign() > 0:
                return False
        return True
    except (_Reject, ValueError, TypeError, ZeroDivisionError, OverflowError):
        return False
