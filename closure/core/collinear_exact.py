"""Complete search for an equilibrium of a collinear 3-D grasp (a plane sweep).

Contacts c_i = c_0 + t_i d (not all equal). Every internal force is
``f_i = gamma_i W + a_i d`` with ``gamma = (t_1 - t_2, t_2 - t_0, t_0 - t_1)``,
W orthogonal to d and ``sum a_i = 0``. W = 0 is the forces-along-the-line
case (decided exactly elsewhere). For W != 0 write ``W = w1 b1 + w2 b2``
(b1, b2 a rational orthogonal basis of d's complement). For a fixed W the
admissible a_i of contact i form an interval I_i(W): the line
``gamma_i W + a d`` meets the convex cone K_i. With ``nu = n.d``,
``N = |n|^2``, ``kappa = 1 + mu^2``, ``delta = |d|^2``, ``omega = n.W``::

    Q(a) = A a^2 + 2 B a + C,  A = N delta - kappa nu^2,  B = -kappa gamma omega nu,
    C = gamma^2 (N |W|^2 - kappa omega^2),  B^2 - A C = gamma^2 N E,
    E = kappa (delta omega^2 + nu^2 |W|^2) - N delta |W|^2

* gamma = 0: I = [0, inf) if d in K, (-inf, 0] if -d in K, else {0};
* A < 0 (d or -d strictly inside the double cone): [r, inf) if nu > 0,
  (-inf, r'] if nu < 0, with r, r' the roots ``(-B -+ |gamma| sqrt(N E)) / A``;
* A = 0 (d on the double cone): ``-C / (2B)`` bounds a half-line (below if
  nu > 0), nonempty iff gamma omega > 0;
* A > 0: ``[(-B - |gamma| sqrt(N E)) / A, (-B + |gamma| sqrt(N E)) / A]``,
  nonempty iff gamma omega > 0 and E >= 0.

The W with ``0 in I_0 + I_1 + I_2`` form a convex cone G (the projection of
the convex cone of admissible internal forces). With ``W = +-(b1 + t b2)``
(and t = infinity), G's boundary lies among the real roots of: omega_i(t),
N E_i(t), and the norms of ``L = sum lo_i`` and ``H = sum hi_i`` (after clearing
the denominators 2B of the A = 0 contacts, a polynomial plus radicals
sqrt(N E_i(t)); radicals that are rational multiples of each other are merged
and square radicands taken out first, so the norm is zero only where L or H
is identically zero, which puts no boundary there). So sampling each such
root, one rational point in each gap between consecutive roots, and
t = infinity, both signs, finds an equilibrium iff there is one with W != 0.

At a sample a witness is a vertex of ``{a in prod I_i, sum a = 0}``
(nonempty, pointed): two contacts at an end of their interval, the third
taking the rest (12 choices). Samples are screened in 300-bit ball
arithmetic (python-flint), and a witness is kept only after an exact check:
in Q(sqrt ...) for a rational t (`closure.exact.surd`), and by the Fraction-only
`closure.checker.algebraic` for an algebraic t* (the irreducible factor of a
candidate polynomial, an isolating interval, and the radicands N E_i(t*)).

Two neighbours use this module's flint helpers (`locked`, `fq`, `Tower`, ...):
`closure.core.collinear_coincident` (all three contacts at one point) and
`closure.core.collinear_thin` (a separator too thin for a rounded SOCP point).

Longer than the package's other modules: the sweep is one algorithm (events,
gaps, samples, witnesses) over one tower of exact numbers; the coincident case
and the thin separator, which share only its helpers, live in
`closure.core.collinear_coincident` and `closure.core.collinear_thin`.
"""

from __future__ import annotations

import functools
import threading
from fractions import Fraction
from math import isqrt

import flint
from flint import arb, fmpq, fmpq_poly, fmpz_poly

from closure.core.cone import in_cone
from closure.exact.surd import Field
from closure.exact.vector import cross3, dot, sub

__all__ = ["sweep"]

PREC = 320  # bits of the ball arithmetic that screens samples and isolates roots
INF = None  # an infinite interval end

#: python-flint's working precision is one setting for the whole process: the entry points
#: below set it, and hold this lock meanwhile so that two threads do not undo each other's
#: (a lower precision could only cost a witness, never give a wrong one: all are exact-checked)
_FLINT = threading.RLock()


def locked(fn):
    @functools.wraps(fn)
    def run(*args, **kwargs):
        with _FLINT:
            return fn(*args, **kwargs)
    return run


def fq(x: Fraction) -> fmpq:
    return fmpq(x.numerator, x.denominator)


def _fr(x) -> Fraction:
    x = fmpq(x)
    return Fraction(int(x.p), int(x.q))


def _sgn(x):
    return (x > 0) - (x < 0)


def rsqrt(x: Fraction):
    """sqrt(x) if rational (x >= 0), else None."""
    if x < 0:
        return None
    p, q = isqrt(x.numerator), isqrt(x.denominator)
    if p * p == x.numerator and q * q == x.denominator:
        return Fraction(p, q)
    return None


class _Contact:
    __slots__ = ("gam", "nu", "N", "kap", "A", "o1", "o2", "kind", "fixed")


class Setup:
    """Exact data of the sweep (Fractions)."""

    def __init__(self, c, n, mu):
        j = 1 if c[1] != c[0] else 2
        d = sub(c[j], c[0])
        self.c, self.n, self.mu, self.d = c, n, mu, d
        self.delta = dot(d, d)
        t = [dot(sub(ci, c[0]), d) for ci in c]
        gam = [t[1] - t[2], t[2] - t[0], t[0] - t[1]]
        k = min(range(3), key=lambda i: abs(d[i]))
        ek = [Fraction(int(i == k)) for i in range(3)]
        self.b1 = cross3(d, ek)
        self.b2 = cross3(d, self.b1)
        self.B1, self.B2 = dot(self.b1, self.b1), dot(self.b2, self.b2)
        self.contacts = []
        for i in range(3):
            q = _Contact()
            q.gam, q.nu, q.N, q.kap = gam[i], dot(n[i], d), dot(n[i], n[i]), 1 + mu[i] * mu[i]
            q.A = q.N * self.delta - q.kap * q.nu * q.nu
            q.o1, q.o2 = dot(n[i], self.b1), dot(n[i], self.b2)
            q.fixed = None
            if q.gam == 0:
                q.kind = "fixed"
                if q.nu > 0 and q.A <= 0:
                    q.fixed = (Fraction(0), INF)
                elif q.nu < 0 and q.A <= 0:
                    q.fixed = (INF, Fraction(0))
                else:
                    q.fixed = (Fraction(0), Fraction(0))
            elif q.A < 0:
                q.kind = "lower" if q.nu > 0 else "upper"  # which end is finite
            elif q.A == 0:
                q.kind = "lin_lower" if q.nu > 0 else "lin_upper"
            else:
                q.kind = "seg"
            self.contacts.append(q)

    # -- generic evaluation over a ring (Fraction, arb, fmpq_poly, or the tower) ------------
    def parts(self, q, w1, w2, const):
        """(omega, E, C, B) of contact q at w = (w1, w2)."""
        k = const
        om = k(q.o1) * w1 + k(q.o2) * w2
        WW = k(self.B1) * w1 * w1 + k(self.B2) * w2 * w2
        E = k(q.kap) * (k(self.delta) * om * om + k(q.nu * q.nu) * WW) - k(q.N * self.delta) * WW
        C = k(q.gam * q.gam) * (k(q.N) * WW - k(q.kap) * om * om)
        B = k(-q.kap * q.gam * q.nu) * om
        return om, E, C, B


# ---- candidate polynomials --------------------------------------------------------------

POLY_X = fmpq_poly([0, 1])


def _pk(x):
    return fmpq_poly([fq(Fraction(x))])


def _sum_poly(S: Setup, upper: bool):
    """L (upper=False) or H as (P0, [(u_i, R_i)]) with the A = 0 denominators cleared,
    or None if an end is infinite."""
    qs = S.contacts
    side = 1 if upper else 0
    for q in qs:
        if q.kind == "fixed" and q.fixed[side] is INF:
            return None
        if q.kind in (("lower", "lin_lower") if upper else ("upper", "lin_upper")):
            return None
    parts = [S.parts(q, _pk(1), POLY_X, _pk) for q in qs]
    lin = [i for i, q in enumerate(qs) if q.kind.startswith("lin")]
    Dn = _pk(1)
    for i in lin:
        Dn *= 2 * parts[i][3]
    P0 = fmpq_poly([])
    rad = []
    sgn = 1 if upper else -1
    for i, q in enumerate(qs):
        om, E, C, B = parts[i]
        if q.kind == "fixed":
            continue
        if q.kind.startswith("lin"):
            other = _pk(1)
            for k in lin:
                if k != i:
                    other *= 2 * parts[k][3]
            P0 += -C * other
            continue
        P0 += (-B * Dn) * _pk(1 / q.A)
        rad.append((Dn * _pk(sgn * abs(q.gam) / q.A), _pk(q.N) * E))
    return P0, rad


def _canonical(rad):
    """Split each sqrt(R) into s(t) * k * Y_g (s = 1 or |t - r|; Y_g^2 = c_g m_g with no
    two classes a rational square apart and no class a square), merging equal classes.

    Returns (rational terms [(u, s)], radical terms [(u, s, g)], classes [(c, m)],
    break points)."""
    classes, rat, irr, breaks = [], [], [], []
    for u, R in rad:
        if R == 0 or u == 0:
            continue
        deg = R.degree()
        c = _fr(R.coeffs()[-1])
        m = R / _pk(c)
        s = None
        if deg == 2:
            m1, m0 = _fr(m.coeffs()[1]), _fr(m.coeffs()[0])
            if m1 * m1 == 4 * m0:
                s = -m1 / 2  # R = c (t - s)^2
                breaks.append(s)
                m = _pk(1)
        if m == 1 and c > 0 and rsqrt(c) is not None:
            rat.append((u * _pk(rsqrt(c)), s))
            continue
        for g, (cg, mg) in enumerate(classes):
            if mg == m and c * cg > 0 and rsqrt(c / cg) is not None:
                irr.append((u * _pk(rsqrt(c / cg)), s, g))
                break
        else:
            classes.append((c, m))
            irr.append((u, s, len(classes) - 1))
    return rat, irr, classes, breaks


def _norms(P0, rad):
    """Nonzero polynomials whose real roots contain the zeros of P0 + sum u sqrt(R)."""
    rat, irr, classes, breaks = _canonical(rad)
    absterms = [i for i, (_, s) in enumerate(rat) if s is not None] + \
               [len(rat) + i for i, (_, s, _) in enumerate(irr) if s is not None]
    out = []
    for pattern in range(1 << len(absterms)):
        flip = {k for b, k in enumerate(absterms) if pattern >> b & 1}

        def lin(s, k, flip=flip):  # |t - s| on this piece: (t - s) or (s - t)
            if s is None:
                return _pk(1)
            v = POLY_X - _pk(s)
            return -v if k in flip else v

        el = {0: P0}
        for k, (u, s) in enumerate(rat):
            el[0] = el[0] + u * lin(s, k)
        for k, (u, s, g) in enumerate(irr):
            m = 1 << g
            el[m] = el.get(m, fmpq_poly([])) + u * lin(s, len(rat) + k)
        el = {m: v for m, v in el.items() if v != 0}
        if not el:
            continue  # identically zero on this piece: no boundary
        R = [_pk(cg) * mg for cg, mg in classes]
        for g in range(len(classes)):
            conj = {m: (-v if m >> g & 1 else v) for m, v in el.items()}
            el = _tmul(el, conj, R)
        v = el.get(0, fmpq_poly([]))
        if v != 0:
            out.append(v)
    return out, breaks


def _tmul(x, y, R, mod=None):
    out: dict = {}
    for m1, v1 in x.items():
        for m2, v2 in y.items():
            v = v1 * v2
            both = m1 & m2
            j = 0
            while both:
                if both & 1:
                    v = v * R[j]
                    if mod is not None:
                        v = v % mod
                both >>= 1
                j += 1
            m = m1 ^ m2
            out[m] = out.get(m, fmpq_poly([])) + v
            if mod is not None:
                out[m] = out[m] % mod
    return {m: v for m, v in out.items() if v != 0}


# ---- roots and samples --------------------------------------------------------------------

class _Alg:
    """A real root of the irreducible integer polynomial P, in (lo, hi); `val` a ball."""

    def __init__(self, P, lo, hi, val):
        self.P, self.lo, self.hi, self.val = P, lo, hi, val


def _arb_fraction(x) -> Fraction:
    m, e = x.man_exp()
    m, e = int(m), int(e)
    return Fraction(m * 2 ** e) if e >= 0 else Fraction(m, 2 ** -e)


def real_roots(polys, prec):
    """Real roots of the polynomials: Fractions and _Alg, sorted, distinct."""
    seen, out = set(), []
    for p in polys:
        if p.degree() < 1:
            continue
        z = fmpz_poly(p.numer().coeffs())
        _, facs = z.factor()
        for f, _ in facs:
            if f.degree() < 1:
                continue
            if f.coeffs()[-1] < 0:
                f = -f
            key = tuple(int(a) for a in f.coeffs())
            if key in seen:
                continue
            seen.add(key)
            if f.degree() == 1:
                a0, a1 = key
                out.append(Fraction(-a0, a1))
                continue
            old = flint.ctx.prec
            flint.ctx.prec = prec
            try:
                rts = f.complex_roots()
            finally:
                flint.ctx.prec = old
            for r, _ in rts:
                if r.imag != 0:
                    continue
                x = r.real
                mid, rad = _arb_fraction(x.mid()), _arb_fraction(x.rad())
                rad = max(2 * rad, Fraction(1, 2 ** (prec - 8)))
                out.append(_Alg(f, mid - rad, mid + rad, x))
    def key(r):
        return (r, r) if isinstance(r, Fraction) else (r.lo, r.hi)
    out.sort(key=lambda r: key(r)[0])
    for a, b in zip(out, out[1:]):
        if not key(a)[1] < key(b)[0]:
            return None  # balls overlap: more precision needed
    return out, key


def _between(a: Fraction, b: Fraction) -> Fraction:
    """A short dyadic rational strictly between a < b."""
    from math import floor
    k = 0
    while True:
        m = floor(a * 2 ** k) + 1
        x = Fraction(m, 2 ** k)
        if x < b:
            return x
        k += 1


def _samples(S: Setup):
    """Sample directions: ('t', Fraction), ('alg', _Alg) or ('inf',), in order of cost."""
    polys = []
    for q in S.contacts:
        if q.kind == "fixed":
            continue
        om, E, C, B = S.parts(q, _pk(1), POLY_X, _pk)
        polys.append(om)
        if q.kind == "seg":
            polys.append(_pk(q.N) * E)
    breaks = []
    for upper in (False, True):
        got = _sum_poly(S, upper)
        if got is not None:
            ns, br = _norms(*got)
            polys += ns
            breaks += br
    polys += [POLY_X - _pk(r) for r in breaks]
    polys = [p for p in polys if p != 0]
    for prec in (PREC, 4 * PREC, 16 * PREC):
        got = real_roots(polys, prec)
        if got is not None:
            break
    else:
        return None
    roots, key = got
    gaps = []
    if not roots:
        gaps = [Fraction(0)]
    else:
        from math import ceil, floor
        gaps.append(Fraction(floor(key(roots[0])[0]) - 1))
        for a, b in zip(roots, roots[1:]):
            gaps.append(_between(key(a)[1], key(b)[0]))
        gaps.append(Fraction(ceil(key(roots[-1])[1]) + 1))
    out = [("t", g) for g in gaps] + [("inf", None)]
    out += [("t", r) for r in roots if isinstance(r, Fraction)]
    out += [("alg", r) for r in roots if not isinstance(r, Fraction)]
    return out


# ---- screening (balls) and witnesses (exact) ------------------------------------------------

def _ends_numeric(S, q, w1, w2):
    """(nonempty-ish, lo, hi) in balls' midpoints; None for an infinite end."""
    def k(x):
        return arb(fq(Fraction(x)))
    if q.kind == "fixed":
        lo, hi = q.fixed
        return True, (None if lo is None else arb(0)), (None if hi is None else arb(0))
    om, E, C, B = S.parts(q, w1, w2, k)
    R = k(q.N) * E
    tol = arb(2) ** (-PREC // 2)
    if q.kind.startswith("lin"):
        if (k(q.gam) * om).mid() <= -tol * (1 + abs(om.mid())):
            return False, None, None
        if abs(B.mid()) < tol:
            return False, None, None
        r0 = -C / (2 * B)
        return True, (r0 if q.kind == "lin_lower" else None), (r0 if q.kind == "lin_upper" else None)
    scale = 1 + abs(R.mid())
    if q.kind == "seg":
        if (k(q.gam) * om).mid() <= -tol * (1 + abs(om.mid())) or R.mid() < -tol * scale:
            return False, None, None
    rho = R.mid().sqrt() if R.mid() > 0 else arb(0)
    lo = (-B - k(abs(q.gam)) * rho) / k(q.A)
    hi = (-B + k(abs(q.gam)) * rho) / k(q.A)
    return True, (None if q.kind == "upper" else lo), (None if q.kind == "lower" else hi)


def _vertices(ends):
    """Index choices (m, e) of the vertex witnesses that pass in balls: m the slack
    contact, e[i] in {0: lo, 1: hi} for the others."""
    tol = arb(2) ** (-PREC // 3)
    out = []
    for m in range(3):
        others = [i for i in range(3) if i != m]
        for e0 in (0, 1):
            for e1 in (0, 1):
                e = {others[0]: e0, others[1]: e1}
                vals = [ends[i][1 + e[i]] for i in others]
                if any(v is None for v in vals):
                    continue
                am = -(vals[0] + vals[1])
                lo, hi = ends[m][1], ends[m][2]
                sc = tol * (1 + abs(am.mid()) + abs(vals[0].mid()) + abs(vals[1].mid()))
                if lo is not None and (am - lo).mid() < -sc:
                    continue
                if hi is not None and (hi - am).mid() < -sc:
                    continue
                out.append((m, e))
    return out


def _screen(S, w1, w2):
    ends = [_ends_numeric(S, q, w1, w2) for q in S.contacts]
    if not all(e[0] for e in ends):
        return []
    return _vertices(ends)


def _exact_ends(S, q, w1, w2, k, sqrt, inv):
    """(lo, hi) exactly in a ring: k lifts Fractions, sqrt(R) a root, inv(B) 1/B."""
    if q.kind == "fixed":
        lo, hi = q.fixed
        return (None if lo is None else k(0)), (None if hi is None else k(0))
    om, E, C, B = S.parts(q, w1, w2, k)
    if q.kind.startswith("lin"):
        r0 = -C * inv(2 * B)
        return (r0 if q.kind == "lin_lower" else None), (r0 if q.kind == "lin_upper" else None)
    rho = sqrt(k(q.N) * E)
    lo = (-B - k(abs(q.gam)) * rho) * k(1 / q.A)
    hi = (-B + k(abs(q.gam)) * rho) * k(1 / q.A)
    return (None if q.kind == "upper" else lo), (None if q.kind == "lower" else hi)


def _forces(S, w1, w2, k, sqrt, inv, m, e):
    ends = [_exact_ends(S, q, w1, w2, k, sqrt, inv) for q in S.contacts]
    a = [None] * 3
    for i, side in e.items():
        a[i] = ends[i][side]
    others = list(e)
    a[m] = -(a[others[0]] + a[others[1]])
    W = [k(x) * w1 + k(y) * w2 for x, y in zip(S.b1, S.b2)]
    return [[k(q.gam) * Wj + a[i] * k(dj) for Wj, dj in zip(W, S.d)] for i, q in enumerate(S.contacts)]


def _rational_witness(S, w1: Fraction, w2: Fraction, choices):
    field = Field()

    def root(x):
        if x < 0:
            raise ValueError("negative radicand")
        return field.root(x)

    def k(x):
        return Fraction(x)

    def inv(x):
        return 1 / x

    for m, e in choices:
        try:
            f = _forces(S, w1, w2, k, root, inv, m, e)
        except (ValueError, ZeroDivisionError):
            continue
        if all(in_cone(fi, ni, mi) for fi, ni, mi in zip(f, S.n, S.mu)):
            return f
    return None


class Tower:
    """Q(t*)[sqrt R_0, ...] for the decision side: dicts mask -> fmpq_poly mod P."""

    def __init__(self, P):
        self.P = fmpq_poly(P.coeffs())
        self.rad: list = []

    def k(self, x):
        return TNum(self, {0: _pk(x) % self.P})

    def sqrt(self, x):
        v = x.c.get(0, fmpq_poly([]))
        if len(x.c) > 1:
            raise ValueError("radicand outside Q(t*)")
        if v == 0:
            return self.k(0)
        for j, r in enumerate(self.rad):
            if r == v:
                return TNum(self, {1 << j: _pk(1)})
        self.rad.append(v)
        return TNum(self, {1 << (len(self.rad) - 1): _pk(1)})

    def inv(self, x):
        if len(x.c) > 1:
            raise ValueError("inverse outside Q(t*)")
        v = x.c.get(0, fmpq_poly([]))
        g, s, _ = v.xgcd(self.P)
        if g.degree() != 0:
            raise ZeroDivisionError
        return TNum(self, {0: (s / g) % self.P})


class TNum:
    __slots__ = ("T", "c")

    def __init__(self, T, c):
        self.T = T
        self.c = {m: v for m, v in c.items() if v != 0}

    def _lift(self, o):
        return o if isinstance(o, TNum) else self.T.k(o)

    def __add__(self, o):
        o = self._lift(o)
        c = dict(self.c)
        for m, v in o.c.items():
            c[m] = c.get(m, fmpq_poly([])) + v
        return TNum(self.T, c)

    __radd__ = __add__

    def __neg__(self):
        return TNum(self.T, {m: -v for m, v in self.c.items()})

    def __sub__(self, o):
        return self + (-self._lift(o))

    def __mul__(self, o):
        o = self._lift(o)
        return TNum(self.T, _tmul(self.c, o.c, self.T.rad, self.T.P))

    __rmul__ = __mul__


def _poly_strings(p):
    from closure.core.certificate import rational_str

    return [rational_str(_fr(a)) for a in p.coeffs()]


def _algebraic_witness(S, r: _Alg, choices, sign):
    from closure.checker.algebraic import MAX_DIGITS, check_algebraic_force

    # the checker refuses a spec whose root interval is written in more than MAX_DIGITS characters
    # (mu = 5e-324 makes such intervals): building and checking one would cost seconds for nothing
    bits = int(MAX_DIGITS / 0.30103) + 8  # more bits than that: more than MAX_DIGITS digits
    if any(max(abs(x.numerator).bit_length(), x.denominator.bit_length()) > bits for x in (r.lo, r.hi)):
        return None
    for m, e in choices:
        T = Tower(r.P)
        w1 = T.k(sign)
        w2 = TNum(T, {0: _pk(sign) * POLY_X % T.P})
        try:
            f = _forces(S, w1, w2, T.k, T.sqrt, T.inv, m, e)
        except (ZeroDivisionError, ValueError):
            continue
        spec = algebraic_spec(T, r, f)
        if check_algebraic_force(S.c, S.n, S.mu, spec):
            return spec
    return None


def algebraic_spec(T, r, f):
    """The certificate field of forces f over the tower T of the root r."""
    from closure.core.certificate import rational_str

    # keep only the radicands the forces use (often none: the witness lies in Q(t*))
    used = 0
    for fi in f:
        for x in fi:
            for mm in x.c:
                used |= mm
    keep = [j for j in range(len(T.rad)) if used >> j & 1]

    def pack(mm):
        return sum(1 << b for b, j in enumerate(keep) if mm >> j & 1)

    size = 1 << len(keep)
    spec = {
        # rational_str: str() of an int beyond 4,300 digits raises (mu = 5e-324 makes such bounds);
        # the checker then refuses the spec for its size, and the sweep goes on
        "root": {"polynomial": [rational_str(int(a)) for a in r.P.coeffs()],
                 "interval": [rational_str(r.lo), rational_str(r.hi)]},
        "radicands": [_poly_strings(T.rad[j]) for j in keep],
        "force": [[[_poly_strings(dict((pack(mm), v) for mm, v in x.c.items()).get(k, fmpq_poly([])))
                    for k in range(size)] for x in fi] for fi in f],
    }
    return spec


@locked
def sweep(c, n, mu):
    """An equilibrium with W != 0 of the collinear grasp (exact Fractions, contacts not
    all equal): ("forces", rational or surd forces), ("algebraic", spec), ("none", None)
    when there is none, or None if the sweep could not finish (root isolation)."""
    S = Setup(c, n, mu)
    samples = _samples(S)
    if samples is None:
        return None
    old = flint.ctx.prec
    flint.ctx.prec = PREC
    try:
        for kind, v in samples:
            for sign in (1, -1):
                if kind == "alg":
                    x = v.val
                    choices = _screen(S, arb(sign), sign * x)
                    if choices:
                        got = _algebraic_witness(S, v, choices, sign)
                        if got is not None:
                            return "algebraic", got
                    continue
                w1, w2 = (Fraction(0), Fraction(sign)) if kind == "inf" else (Fraction(sign), sign * v)
                choices = _screen(S, arb(fq(w1)), arb(fq(w2)))
                if choices:
                    got = _rational_witness(S, w1, w2, choices)
                    if got is not None:
                        return "forces", got
        return "none", None
    finally:
        flint.ctx.prec = old
