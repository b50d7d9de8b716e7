"""Pass 2 of `closure.verify`: exact arithmetic on a certificate's numbers, charged to a work budget.

Integers only: rationals over a common denominator, algebraic numbers in Q(sqrt D_0, sqrt D_1, ...)
as {mask: int} (`Arith`), exact signs for any radicands D_j > 0 with a proven binary filter first.
Every big-integer product, division and gcd is charged to `work_budget` (far above what any
certificate `check` writes needs); over it, `Reject`. Big integers are read in pieces below
Python's int-string limit (`parse_int`): nothing process-wide is changed.
"""

from __future__ import annotations

import math

from closure.checker.shape import Reject

__all__ = ["Arith", "parse_int", "work_budget"]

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


def parse_int(s: str, pow10: dict) -> int:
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
    return parse_int(s[:-k], pow10) * p + parse_int(s[-k:], pow10)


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


class Arith:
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
            raise Reject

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
        p = parse_int(num, self.pow10)
        q = parse_int(den, self.pow10) if den else 1
        if den:  # lowest terms, denominator > 1
            if q == 1:
                raise Reject
            if _pow2(q):
                if not p & 1:
                    raise Reject
            else:
                self.spend(GCD_FACTOR * _limbs(p) * _limbs(q) + _OVERHEAD)
                if math.gcd(p, q) != 1:
                    raise Reject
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
        # L = lcm of the q's with each cofactor L / q kept as L grows (no division of the big L
        # by a q: with coprime denominators every division here is by the gcd, 1)
        L, ks = 1, []
        for _, q in nums:
            if q == L:
                ks.append(1)
                continue
            if _pow2(L) and _pow2(q):
                g = min(L, q)
            else:
                self.spend(GCD_FACTOR * _limbs(L) * _limbs(q) + _OVERHEAD)
                g = math.gcd(L, q)
            a = self.idiv(q, g)  # L grows by a; the earlier cofactors too
            ks = [self.imul(k, a) for k in ks]
            ks.append(self.idiv(L, g))
            L = self.imul(L, a)
        return [self.scale(c, k) for (c, _), k in zip(nums, ks)], L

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
