"""Independent exact checker for certificates (docs/design.md, section "Certificates").

Uses only integers and `fractions.Fraction` (and, for algebraic certificate
numbers, a few lines of arithmetic in Q(sqrt D_0, sqrt D_1, ...) written
here). It shares no decision code with the algorithm: it reads the input
floats exactly and checks the certificate's claims directly.

* FORCE_CLOSURE: G maps the span of the cones onto the wrench space (rank
  of the wrenches of a basis of each cone's span: all directions if
  mu > 0, the normal if mu = 0), and the forces are internal
  (sum f = 0, sum c x f = 0) and in the relative interior of each cone:
  ``f.n > 0`` and ``|n|^2 |f|^2 - (1+mu^2)(f.n)^2 < 0`` if mu > 0, a
  positive multiple of n if mu = 0. (G(K) is then G(span K), all of it.)
* EQUILIBRIUM: a nonzero internal force in the closed cones, and a nonzero
  wrench w with ``-g_i in K_i*`` for each contact, ``g_i = w_f + w_t x c_i``
  (2-D: ``w_f + w_t perp(c_i)``): ``h.n >= 0`` and
  ``mu^2 |n|^2 |h|^2 <= (1+mu^2)(h.n)^2`` for ``h = -g_i``. Then
  ``w . G f <= 0`` on every admissible f, so G(K) misses an open half-space.
* NO_EQUILIBRIUM: a wrench with the strict dual conditions, so
  ``w . G f < 0`` for every nonzero admissible f.

Inputs. The grasp goes through `closure.contact.as_grasp`, the validation
`check` uses: a grasp `check` rejects raises the same `InvalidGrasp` here.
The certificate is untrusted data, read in two passes: first its shape
(exact keys and types, list lengths before any list is read, canonical
rational strings within `closure.checker.format.BOUNDS`), with no arithmetic;
then the numbers, with every big-integer product, division and gcd charged
to a work budget (`work_budget`, far above what any certificate `check`
writes needs). Anything malformed, beyond the bounds or over the budget
gives False; nothing in a certificate makes `verify` raise. Nothing
process-wide is changed: big integers are read in pieces below Python's
int-string limit.

Signs of algebraic numbers are exact for any radicands D_j > 0 (squares and
products of other radicands included, every root the positive one): write
``x = A + B sqrt(D)`` with D the highest radicand present; if B = 0 or A and
B agree in sign (A = 0 included) that is the sign (sqrt(D) > 0), otherwise
it is ``sign(A) sign(A^2 - B^2 D)``, recursively in the smaller field. A
binary evaluation with a proven error bound (`_Arith.filter_sign`) goes
first and settles every sign it can separate from zero.
"""

from __future__ import annotations

import math
import re
from fractions import Fraction

from closure.checker.format import FORMAT, MAX_INT_DIGITS, MAX_NUMBER_DIGITS, MAX_RADICANDS, MAX_TOTAL_DIGITS
from closure.contact import as_grasp

__all__ = ["verify", "work_budget"]

_NEEDS = {"FORCE_CLOSURE": ("internal_force",), "EQUILIBRIUM": ("internal_force", "wrench"),
          "NO_EQUILIBRIUM": ("wrench",)}
_BASE_KEYS = frozenset(("format", "verdict", "dimension", "radicands"))

#: The work budget, in 64x64-bit limb products (schoolbook below 32 limbs,
#: Karatsuba above, as CPython multiplies; a gcd counts GCD_FACTOR products,
#: a coefficient product _OVERHEAD more and a dict operation _DICT_OP for the
#: interpreter): 3-4 ns of CPU each here. Measured over the corpus, 300
#: grasps of every generator family and 1,000 of the heaviest ten, check's
#: certificates need at most 0.46 of their budget (rational near-marginal 3-D
#: wrenches of ~34,000 digits, 0.0014 digits^2; the biggest, ~320,000 digits,
#: 0.0008 digits^2). A certificate under 64 KB (< 64,000 digits) gets at most
#: 12.3 million units; the worst found (a valid certificate times a positive
#: number over 7-8 dependent radicands, so that every exact zero takes the
#: recursion) stops at its budget after about 32 ms of CPU.
WORK_MIN = 3_000_000
WORK_QUAD = 0.003
_OVERHEAD = 100
_DICT_OP = 16
GCD_FACTOR = 4


def work_budget(digits: int) -> int:
    """The work a certificate of this many digits may take: WORK_QUAD digits^2
    (the products of its numbers), at least WORK_MIN."""
    return max(WORK_MIN, int(WORK_QUAD * digits * digits))


#: int(str) refuses more digits than sys.get_int_max_str_digits() (>= 640 unless
#: 0, unlimited): read big integers in pieces of at most this many digits.
_CHUNK = 512

_RATIONAL = re.compile(r"0|-?[1-9][0-9]*(?:/[1-9][0-9]*)?")


class _Reject(Exception):
    """The certificate is malformed, beyond the bounds, or over the work budget."""


# -- pass 1: the shape, no arithmetic --------------------------------------------------


class _Shape:
    """Checks types, keys, lengths and the rational grammar; counts digits."""

    def __init__(self, R: int):
        self.R = R
        self.total = 0

    def rational(self, s) -> None:
        if type(s) is not str or len(s) > 2 * MAX_INT_DIGITS + 2 or not _RATIONAL.fullmatch(s):
            raise _Reject
        num, _, den = s.lstrip("-").partition("/")
        if len(num) > MAX_INT_DIGITS or len(den) > MAX_INT_DIGITS:
            raise _Reject
        self.total += len(num) + len(den)
        if self.total > MAX_TOTAL_DIGITS:
            raise _Reject

    def number(self, x) -> bool:
        """Checks one number; True if it is algebraic (a list)."""
        if type(x) is str:
            self.rational(x)
            return False
        if type(x) is not list or not self.R or len(x) != 1 << self.R:
            raise _Reject
        limit = self.total + MAX_NUMBER_DIGITS
        for s in x:
            self.rational(s)
            if self.total > limit:
                raise _Reject
        return True

    def vector(self, row, d: int) -> bool:
        if type(row) is not list or len(row) != d:
            raise _Reject
        return any([self.number(x) for x in row])


def _shape(cert, d: int):
    """(verdict, radicands, forces, wrench, algebraic_force, digits) of a well-formed certificate, else _Reject."""
    if type(cert) is not dict or len(cert) > 6:
        raise _Reject
    verdict = cert.get("verdict")
    if type(verdict) is not str or verdict not in _NEEDS:
        raise _Reject
    algebraic = cert.get("algebraic_force")
    needs = set(_NEEDS[verdict])
    if algebraic is not None:
        # a marginal collinear 3-D equilibrium whose force lies over a real algebraic
        # number of higher degree: that field replaces internal_force (closure.checker.algebraic)
        if verdict != "EQUILIBRIUM" or d != 3:
            raise _Reject
        needs = {"algebraic_force", "wrench"}
    if set(cert) - _BASE_KEYS != needs:
        raise _Reject
    if type(cert.get("format")) is not str or cert["format"] != FORMAT:
        raise _Reject
    if type(cert.get("dimension")) is not int or cert["dimension"] != d:
        raise _Reject
    rads = cert.get("radicands", [])
    if "radicands" in cert and (type(rads) is not list or not 1 <= len(rads) <= MAX_RADICANDS):
        raise _Reject
    if (1 << len(rads)) > MAX_NUMBER_DIGITS:
        raise _Reject
    sh = _Shape(len(rads))
    for s in rads:
        sh.rational(s)
        if s.startswith("-") or s == "0":
            raise _Reject  # sqrt(D) for D <= 0 is not a positive real number
    used = False
    forces = wrench = None
    if "internal_force" in cert:
        forces = cert["internal_force"]
        if type(forces) is not list or len(forces) != 3:
            raise _Reject
        used = any([sh.vector(r, d) for r in forces])
    if "wrench" in cert:
        wrench = cert["wrench"]
        if type(wrench) is not dict or len(wrench) != 2 or set(wrench) != {"force", "torque"}:
            raise _Reject
        used |= sh.vector(wrench["force"], d)
        used |= sh.number(wrench["torque"]) if d == 2 else sh.vector(wrench["torque"], 3)
    if rads and not used:
        raise _Reject  # radicands are present only if a number uses them
    return verdict, rads, forces, wrench, algebraic, sh.total


# -- pass 2: exact arithmetic, charged to the budget ----------------------------------


def _int(s: str, pow10: dict) -> int:
    """int(s) for a string of decimal digits, without the int-string limit
    (divide and conquer)."""
    n = len(s)
    if n <= _CHUNK:
        return int(s)
    k = _CHUNK
    while 2 * k < n:
        k *= 2
    p = pow10.get(k)
    if p is None:
        p = pow10[k] = 10 ** k
    return _int(s[:-k], pow10) * p + _int(s[-k:], pow10)


def _limbs(v: int) -> int:
    return (abs(v).bit_length() >> 6) + 1


def _kara(a: int, b: int) -> int:
    """Work of one product of a- and b-limb integers: schoolbook below 32 limbs,
    then Karatsuba on pieces of the shorter one (as CPython does)."""
    if a > b:
        a, b = b, a
    return a * b if a <= 32 else int(4.2 * b * a ** 0.585)


def _size(x: dict) -> tuple[int, int]:
    """(total limbs, largest limbs) of the coefficients of x."""
    bits = list(map(int.bit_length, x.values()))
    return sum(bits) // 64 + len(bits), max(bits, default=0) // 64 + 1


def _mul_cost(x: dict, y: dict) -> int:
    """Work of all coefficient products of x y (an upper bound of the model above)."""
    (sa, ma), (sb, mb) = _size(x), _size(y)
    cost = sa * sb
    if min(ma, mb) > 32:
        cost = min(cost, len(x) * len(y) * _kara(ma, mb))
    return cost + _OVERHEAD * len(x) * len(y)


def _pow2(q: int) -> bool:
    return q & (q - 1) == 0


_BITS = 128  # the filter's working precision


class _Arith:
    """Exact arithmetic for one certificate, with its work budget.

    An algebraic number is a dict {mask: nonzero int}, the value
    ``sum_m c[m] prod_{j in m} sqrt(E_j)`` with integers E_j >= 1; a radicand
    D_j = p/q is kept as sqrt(D_j) = sqrt(E_j) / S_j with E_j = p q' 2^(e mod 2),
    S_j = q' 2^ceil(e/2), q = q' 2^e, q' odd (a float-like denominator 2^e
    then costs half its digits). A certificate number is (dict, L): dict / L.
    """

    def __init__(self, budget: int):
        self.work = 0
        self.budget = budget
        self.pow10: dict = {}
        self.E: list = []
        self.S: list = []
        self.roots: dict = {}
        self.squares: dict = {}

    def spend(self, units: int) -> None:
        self.work += units
        if self.work > self.budget:
            raise _Reject

    # -- integers
    def imul(self, a: int, b: int) -> int:
        self.spend(_kara(_limbs(a), _limbs(b)) + _OVERHEAD)
        return a * b

    def idiv(self, a: int, b: int) -> int:
        self.spend(_limbs(a) * _limbs(b) + _OVERHEAD)
        return a // b

    def lcm(self, a: int, b: int) -> int:
        if a == b:
            return a
        if _pow2(a) and _pow2(b):
            return max(a, b)
        self.spend(GCD_FACTOR * _limbs(a) * _limbs(b) + _OVERHEAD)
        return a // math.gcd(a, b) * b

    def rational(self, s: str) -> tuple[int, int]:
        neg = s.startswith("-")
        num, _, den = s[neg:].partition("/")
        p = _int(num, self.pow10)
        q = _int(den, self.pow10) if den else 1
        if den:  # lowest terms, denominator > 1
            if q == 1:
                raise _Reject
            if _pow2(q):
                if not p & 1:
                    raise _Reject
            else:
                self.spend(GCD_FACTOR * _limbs(p) * _limbs(q) + _OVERHEAD)
                if math.gcd(p, q) != 1:
                    raise _Reject
        return (-p if neg else p), q

    def set_radicands(self, rads: list) -> None:
        for s in rads:
            p, q = self.rational(s)
            e = (q & -q).bit_length() - 1
            odd = q >> e
            self.E.append(self.imul(p, odd) << (e & 1))
            self.S.append(odd << ((e + 1) >> 1))

    def number(self, x) -> tuple[dict, int]:
        if type(x) is str:
            p, q = self.rational(x)
            return ({0: p} if p else {}), q
        parts = []
        for m, s in enumerate(x):
            p, q = self.rational(s)
            if p:
                for j in range(len(self.S)):
                    if m >> j & 1:
                        q = self.imul(q, self.S[j])
                parts.append((m, p, q))
        L = 1
        for _, _, q in parts:
            L = self.lcm(L, q)
        return {m: self.imul(p, self.idiv(L, q)) for m, p, q in parts}, L

    def vector(self, row) -> tuple[list, int]:
        """(C, L): the vector is C / L with C a list of algebraic integers."""
        nums = [self.number(x) for x in row]
        L = 1
        for _, q in nums:
            L = self.lcm(L, q)
        return [self.scale(c, self.idiv(L, q)) for c, q in nums], L

    # -- algebraic numbers
    def scale(self, x: dict, k: int) -> dict:
        if k == 1:
            return x
        if not k:
            return {}
        if k == -1:
            self.spend(len(x))
            return {m: -v for m, v in x.items()}
        lk = _limbs(k)
        total, big = _size(x)
        cost = total * lk if min(big, lk) <= 32 else len(x) * _kara(big, lk)
        self.spend(cost + _OVERHEAD * len(x))
        return {m: v * k for m, v in x.items()}

    def add(self, x: dict, y: dict, kx: int = 1, ky: int = 1) -> dict:
        """kx x + ky y."""
        self.spend(_DICT_OP * (len(x) + len(y)))
        out = dict(self.scale(x, kx))
        get = out.get
        if ky == -1:
            for m, v in y.items():
                s = get(m, 0) - v
                if s:
                    out[m] = s
                else:
                    del out[m]
            return out
        for m, v in self.scale(y, ky).items():
            s = get(m, 0) + v
            if s:
                out[m] = s
            else:
                del out[m]
        return out

    def mul(self, x: dict, y: dict) -> dict:
        if x is y:
            return self.sqr(x)
        self.spend(_mul_cost(x, y))
        out: dict = {}
        get, squares = out.get, self.squares
        for m1, v1 in x.items():
            for m2, v2 in y.items():
                v = v1 * v2
                both = m1 & m2
                if both:  # sqrt(E_j)^2 = E_j for the roots in both
                    v *= squares.get(both) or self.square(both)
                m = m1 ^ m2
                s = get(m, 0) + v
                if s:
                    out[m] = s
                else:
                    del out[m]
        return out

    def sqr(self, x: dict) -> dict:
        """x * x. Split on the highest root s present, x = A + B s:
        x^2 = A^2 + E B^2 + ((A + B)^2 - A^2 - B^2) s, three squares of half the
        terms (3^R coefficient products for a dense x over R roots, not 4^R / 2)."""
        if len(x) <= 8:
            return self._sqr_direct(x)
        self.spend(3 * _DICT_OP * len(x))
        top = max(x).bit_length() - 1
        bit = 1 << top
        a = {m: v for m, v in x.items() if not m & bit}
        b = {m ^ bit: v for m, v in x.items() if m & bit}
        if not a or not b:  # (B s)^2 = E B^2
            return self.scale(self.sqr(b), self.E[top]) if b else self.sqr(a)
        a2, b2 = self.sqr(a), self.sqr(b)
        cross = self.add(self.add(self.sqr(self.add(a, b)), a2, 1, -1), b2, 1, -1)  # 2 A B
        out = self.add(a2, b2, 1, self.E[top])
        for m, v in cross.items():
            out[m | bit] = v
        return out

    def _sqr_direct(self, x: dict) -> dict:
        """x * x: each product of two different terms once, doubled."""
        self.spend((_mul_cost(x, x) + _OVERHEAD * len(x)) // 2)
        items = list(x.items())
        out: dict = {}
        get, squares = out.get, self.squares
        for i, (m1, v1) in enumerate(items):
            v = v1 * v1
            if m1:
                v *= squares.get(m1) or self.square(m1)
            s = get(0, 0) + v
            if s:
                out[0] = s
            else:
                del out[0]
            for m2, v2 in items[i + 1:]:
                v = v1 * v2 << 1
                both = m1 & m2
                if both:
                    v *= squares.get(both) or self.square(both)
                m = m1 ^ m2
                s = get(m, 0) + v
                if s:
                    out[m] = s
                else:
                    del out[m]
        return out

    def square(self, mask: int) -> int:
        """prod_{j in mask} E_j."""
        p = self.squares.get(mask)
        if p is None:
            low = mask & -mask
            j = low.bit_length() - 1
            p = self.E[j] if mask == low else self.imul(self.E[j], self.square(mask ^ low))
            self.squares[mask] = p
        return p

    def filter_sign(self, c: dict) -> int:
        """sign of the value if a BITS-bit evaluation separates it from zero, else 0.

        Each root is R_j = floor(sqrt(E_j) 2^P) with E_j >= 1, so
        R_j / (sqrt(E_j) 2^P) is in [1 - 2^-P, 1]; a term of k roots, computed
        exactly from the R_j, is within k 2^-P of its value relatively, so the
        sum T of the terms (scaled alike) is within 2K 2^-P sum|T_m| of the true
        (scaled) value (K 2^-P <= 1/2). The sign is taken only beyond that bound.
        """
        P = _BITS
        K = max(m.bit_count() for m in c)
        self.spend(sum(map(_limbs, c.values())) * (K * (P >> 6) + K + 1) + _OVERHEAD * K * len(c))
        terms = []
        for m, v in c.items():
            t, j, k = v, 0, 0
            while m:
                if m & 1:
                    r = self.roots.get(j)
                    if r is None:
                        self.spend(4 * _limbs(self.E[j]) ** 2)
                        r = self.roots[j] = math.isqrt(self.E[j] << (2 * P))
                    t *= r
                    k += 1
                m >>= 1
                j += 1
            terms.append(t << (P * (K - k)))
        total = sum(terms)
        mag = sum(map(abs, terms))
        if abs(total) << P > 2 * K * mag:
            return 1 if total > 0 else -1
        return 0

    def sign(self, c: dict) -> int:
        if not c:
            return 0
        if len(c) == 1:  # one term: an integer times a product of positive roots
            return 1 if next(iter(c.values())) > 0 else -1
        s = self.filter_sign(c)
        if s:
            return s
        top = max(c).bit_length() - 1
        bit = 1 << top
        a = {m: v for m, v in c.items() if not m & bit}
        b = {m ^ bit: v for m, v in c.items() if m & bit}
        sa, sb = self.sign(a), self.sign(b)
        if sb == 0:
            return sa
        if sa == 0 or sa == sb:
            return sb
        # A + B sqrt(E) with sign(A) = -sign(B): compare A^2 with B^2 E
        return sa * self.sign(self.add(self.mul(a, a), self.mul(b, b), 1, -self.E[top]))


# -- the grasp, exactly --------------------------------------------------------------


def _int_vector(row) -> tuple[list, int]:
    """A row of floats as (integers C, L > 0) with row = C / L."""
    fr = [Fraction(float(x)) for x in row]
    L = math.lcm(*(f.denominator for f in fr))
    return [f.numerator * (L // f.denominator) for f in fr], L


def _cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


# -- the checks -------------------------------------------------------------------


def _strip2(X: list) -> list:
    """X / 2^k for the largest k that keeps it integral (the cone tests are scale-free,
    and common denominators of dyadic data leave such factors)."""
    k = min(((v & -v).bit_length() - 1 for x in X for v in x.values()), default=0)
    return [{m: v >> k for m, v in x.items()} for x in X] if k else X


def _dot_int(A: _Arith, X: list, N: list) -> dict:
    """sum_k X[k] N[k] for algebraic X and integer N."""
    out: dict = {}
    for x, n in zip(X, N):
        if n:
            out = A.add(out, x, 1, n)
    return out


def _norm2(A: _Arith, X: list) -> dict:
    out: dict = {}
    for x in X:
        out = A.add(out, A.mul(x, x))
    return out


# The cone and dual-cone tests below are a second, independent copy of
# `closure.core.cone.in_cone` / `in_dual` on purpose: the checker must not share
# decision code with what it checks (an error there would otherwise be confirmed by
# its own copy). tests/test_architecture.py holds verify to that.
def _in_cone(A: _Arith, X, N, mu: Fraction, strict: bool) -> bool:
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


def _in_dual(A: _Arith, H, N, mu: Fraction, strict: bool) -> bool:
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


def _moment_int(A: _Arith, C: list, X: list) -> list:
    """C x X (2-D: the scalar C0 X1 - C1 X0) for integer C and algebraic X."""
    if len(C) == 2:
        return [A.add(X[1], X[0], C[0], -C[1])]
    return [A.add(X[2], X[1], C[1], -C[2]),
            A.add(X[0], X[2], C[2], -C[0]),
            A.add(X[1], X[0], C[0], -C[1])]


def _check_forces(A: _Arith, cs, ns, mus, forces, strict: bool) -> bool:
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
    if not any(A.sign(x) for X, _ in forces for x in X):
        return False
    return all(_in_cone(A, X, N, mu, strict) for (X, _), N, mu in zip(forces, ns, mus))


def _check_wrench(A: _Arith, cs, ns, mus, wrench, strict: bool) -> bool:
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


def _span_rank(grasp) -> int:
    """Rank of the wrenches (f, c x f) over a basis f of each cone's span."""
    d = grasp.dim
    rows = []
    for ci, ni, mi in zip(grasp.points, grasp.normals, grasp.mu):
        c = [Fraction(float(x)) for x in ci]
        basis = [[Fraction(float(x)) for x in ni]] if mi == 0 else [
            [Fraction(int(j == k)) for k in range(d)] for j in range(d)]
        for f in basis:
            m = [c[0] * f[1] - c[1] * f[0]] if d == 2 else _cross(c, f)
            rows.append(f + m)
    return _rank(rows)


_MISSING = object()


def verify(points, normals=None, mu=None, certificate=_MISSING) -> bool:
    """True iff `certificate` proves its verdict for this grasp, exactly.

    The grasp is given as for `closure.check`: points, normals, mu, or one
    `closure.Grasp` (then normals and mu are omitted, e.g.
    ``verify(grasp, certificate=cert)``). A grasp that `check` rejects raises
    the same `closure.InvalidGrasp`; a certificate that is not well formed,
    is beyond `closure.checker.format.BOUNDS` or over `work_budget` gives False,
    never an error.
    """
    if certificate is _MISSING:
        raise TypeError("verify() needs the certificate: verify(points, normals, mu, certificate)")
    grasp = as_grasp(points, normals, mu)
    d = grasp.dim
    try:
        try:
            verdict, rads, forces, wrench, algebraic, digits = _shape(certificate, d)
        except _Reject:
            raise
        except Exception:  # not plain JSON data (e.g. a key whose __eq__ or __hash__ raises)
            return False
        A = _Arith(work_budget(digits))
        A.set_radicands(rads)
        if forces is not None:
            forces = [A.vector(r) for r in forces]
        if wrench is not None:
            wf = A.vector(wrench["force"])
            if d == 2:
                t, Lt = A.number(wrench["torque"])
                wrench = (wf, ([t], Lt))
            else:
                wrench = (wf, A.vector(wrench["torque"]))
        if algebraic is not None:
            # an internal force over a real algebraic number (marginal collinear 3-D
            # equilibria); its own bounded, Fraction-only checker
            from closure.checker.algebraic import check_algebraic_force

            exact = ([[Fraction(float(x)) for x in row] for row in grasp.points],
                     [[Fraction(float(x)) for x in row] for row in grasp.normals],
                     [Fraction(float(m)) for m in grasp.mu])
            if not check_algebraic_force(*exact, algebraic):
                return False
        cs = [_int_vector(c) for c in grasp.points]
        ns = [_int_vector(n)[0] for n in grasp.normals]
        mus = [Fraction(float(m)) for m in grasp.mu]
        if verdict == "FORCE_CLOSURE":
            if _span_rank(grasp) != (3 if d == 2 else 6):
                return False
            return _check_forces(A, cs, ns, mus, forces, True)
        if verdict == "EQUILIBRIUM":
            if algebraic is not None:
                return _check_wrench(A, cs, ns, mus, wrench, False)
            return _check_forces(A, cs, ns, mus, forces, False) and _check_wrench(A, cs, ns, mus, wrench, False)
        return _check_wrench(A, cs, ns, mus, wrench, True)
    except _Reject:
        return False
