"""Independent exact checker for certificates (design section 5).

Uses only `fractions.Fraction` (and, for algebraic certificate numbers, a
few lines of arithmetic in Q(sqrt D_0, sqrt D_1, ...) written here). It
shares no decision code with the algorithm: it reads the input floats
exactly and checks the certificate's claims directly.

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
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np

__all__ = ["verify"]

_VERDICTS = ("FORCE_CLOSURE", "EQUILIBRIUM", "NO_EQUILIBRIUM")


class _Alg:
    """sum_m c[m] prod_{j in m} sqrt(rad[j]), exact."""

    __slots__ = ("c", "rad")

    def __init__(self, c, rad):
        self.c = {m: v for m, v in c.items() if v != 0}
        self.rad = rad

    def _w(self, o):
        return o if isinstance(o, _Alg) else _Alg({0: Fraction(o)}, self.rad)

    def __add__(self, o):
        o = self._w(o)
        c = dict(self.c)
        for m, v in o.c.items():
            c[m] = c.get(m, 0) + v
        return _Alg(c, self.rad)

    __radd__ = __add__

    def __neg__(self):
        return _Alg({m: -v for m, v in self.c.items()}, self.rad)

    def __sub__(self, o):
        return self + (-self._w(o))

    def __rsub__(self, o):
        return self._w(o) + (-self)

    def __mul__(self, o):
        o = self._w(o)
        c: dict = {}
        for m1, v1 in self.c.items():
            for m2, v2 in o.c.items():
                v = v1 * v2
                for j, d in enumerate(self.rad):
                    if (m1 >> j) & 1 and (m2 >> j) & 1:
                        v *= d
                c[m1 ^ m2] = c.get(m1 ^ m2, 0) + v
        return _Alg(c, self.rad)

    __rmul__ = __mul__

    def sign(self):
        c = self.c
        if not c:
            return 0
        top = max(c).bit_length() - 1
        if top < 0:
            return (c[0] > 0) - (c[0] < 0)
        bit = 1 << top
        a = _Alg({m: v for m, v in c.items() if not m & bit}, self.rad)
        b = _Alg({m ^ bit: v for m, v in c.items() if m & bit}, self.rad)
        sa, sb = a.sign(), b.sign()
        if sb == 0:
            return sa
        if sa == 0 or sa == sb:
            return sb
        return sa * (a * a - b * b * self.rad[top]).sign()


def _sign(x):
    if isinstance(x, _Alg):
        return x.sign()
    return (x > 0) - (x < 0)


def _number(v, rad):
    if isinstance(v, bool):
        raise ValueError("boolean")
    if isinstance(v, (int, float, str)):
        return Fraction(v)
    if isinstance(v, list):
        if rad is None or len(v) != 1 << len(rad):
            raise ValueError("algebraic number without matching radicands")
        return _Alg({m: Fraction(s) for m, s in enumerate(v)}, rad)
    raise ValueError(f"not a number: {v!r}")


def _dot(a, b):
    s = Fraction(0)
    for x, y in zip(a, b):
        s = s + x * y
    return s


def _cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def _moment(c, f):
    if len(c) == 2:
        return [c[0] * f[1] - c[1] * f[0]]
    return _cross(c, f)


def _in_cone(f, n, mu, strict):
    fn = _dot(f, n)
    q = _dot(n, n) * _dot(f, f) - (1 + mu * mu) * fn * fn
    if strict:  # relative interior
        if mu == 0:
            return _sign(fn) > 0 and _sign(q) == 0
        return _sign(fn) > 0 and _sign(q) < 0
    return _sign(fn) >= 0 and _sign(q) <= 0


def _in_dual(h, n, mu, strict):
    hn = _dot(h, n)
    q = mu * mu * _dot(n, n) * _dot(h, h) - (1 + mu * mu) * hn * hn
    if strict:
        return _sign(hn) > 0 and _sign(q) < 0
    return _sign(hn) >= 0 and _sign(q) <= 0


def _check_forces(c, n, mu, forces, strict):
    d = len(c[0])
    if len(forces) != 3 or any(len(f) != d for f in forces):
        return False
    total = [sum((f[j] for f in forces), Fraction(0)) for j in range(d)]
    moments = [_moment(ci, f) for ci, f in zip(c, forces)]
    mom = [sum((m[j] for m in moments), Fraction(0)) for j in range(len(moments[0]))]
    if any(_sign(x) != 0 for x in total + mom):
        return False
    if not any(_sign(x) != 0 for f in forces for x in f):
        return False
    return all(_in_cone(f, ni, mi, strict) for f, ni, mi in zip(forces, n, mu))


def _check_wrench(c, n, mu, wrench, strict, rad):
    d = len(c[0])
    wf = [_number(x, rad) for x in wrench["force"]]
    wt_raw = wrench["torque"]
    if d == 2:
        wt = _number(wt_raw, rad)
        if len(wf) != 2:
            return False
        g = [[wf[0] - wt * ci[1], wf[1] + wt * ci[0]] for ci in c]
        nonzero = any(_sign(x) != 0 for x in wf + [wt])
    else:
        wt = [_number(x, rad) for x in wt_raw]
        if len(wf) != 3 or len(wt) != 3:
            return False
        g = [[a + b for a, b in zip(wf, _cross(wt, ci))] for ci in c]
        nonzero = any(_sign(x) != 0 for x in wf + wt)
    if not nonzero:
        return False
    return all(_in_dual([-x for x in gi], ni, mi, strict) for gi, ni, mi in zip(g, n, mu))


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


def _span_rank(c, n, mu):
    """Rank of the wrenches (f, c x f) over a basis f of each cone's span."""
    d = len(c[0])
    rows = []
    for ci, ni, mi in zip(c, n, mu):
        basis = [ni] if mi == 0 else [[Fraction(int(j == k)) for k in range(d)] for j in range(d)]
        for f in basis:
            rows.append(list(f) + _moment(ci, f))
    return _rank(rows)


def _exact_input(points, normals, mu):
    p = np.asarray(points, dtype=np.float64)
    nn = np.asarray(normals, dtype=np.float64)
    m = np.broadcast_to(np.asarray(mu, dtype=np.float64), (3,))
    if p.shape != nn.shape or p.ndim != 2 or p.shape[0] != 3 or p.shape[1] not in (2, 3):
        raise ValueError("shape")
    if not (np.all(np.isfinite(p)) and np.all(np.isfinite(nn)) and np.all(np.isfinite(m))):
        raise ValueError("non-finite")
    if np.any(m < 0) or any(not np.any(row) for row in nn):
        raise ValueError("invalid")
    c = [[Fraction(float(x)) for x in row] for row in p]
    n = [[Fraction(float(x)) for x in row] for row in nn]
    return c, n, [Fraction(float(x)) for x in m]


def verify(points, normals, mu, certificate) -> bool:
    """True iff `certificate` proves its verdict for this grasp, exactly."""
    import sys

    old = sys.get_int_max_str_digits() if hasattr(sys, "get_int_max_str_digits") else None
    if old is not None:  # exact evidence may have numbers of thousands of digits
        sys.set_int_max_str_digits(0)
    try:
        return _verify(points, normals, mu, certificate)
    finally:
        if old is not None:
            sys.set_int_max_str_digits(old)


def _verify(points, normals, mu, certificate) -> bool:
    try:
        c, n, mus = _exact_input(points, normals, mu)
        if not isinstance(certificate, dict):
            return False
        verdict = certificate.get("verdict")
        if verdict not in _VERDICTS or certificate.get("dimension") != len(c[0]):
            return False
        rad = certificate.get("radicands")
        if rad is not None:
            rad = [Fraction(x) for x in rad]
            if any(x < 0 for x in rad):
                return False
        forces = certificate.get("internal_force")
        wrench = certificate.get("wrench")
        if forces is not None:
            forces = [[_number(x, rad) for x in f] for f in forces]
        if verdict == "EQUILIBRIUM" and "algebraic_force" in certificate:
            # a force over a real algebraic number (collinear 3-D marginal cases)
            from .verify_algebraic import check_algebraic_force

            if forces is not None or wrench is None or len(c[0]) != 3:
                return False
            return check_algebraic_force(c, n, mus, certificate["algebraic_force"]) and _check_wrench(
                c, n, mus, wrench, strict=False, rad=rad)
        if "algebraic_force" in certificate:
            return False
        if verdict == "FORCE_CLOSURE":
            if wrench is not None or forces is None:
                return False
            if _span_rank(c, n, mus) != (3 if len(c[0]) == 2 else 6):
                return False
            return _check_forces(c, n, mus, forces, strict=True)
        if verdict == "EQUILIBRIUM":
            if forces is None or wrench is None:
                return False
            return _check_forces(c, n, mus, forces, strict=False) and _check_wrench(
                c, n, mus, wrench, strict=False, rad=rad)
        if forces is not None or wrench is None:
            return False
        return _check_wrench(c, n, mus, wrench, strict=True, rad=rad)
    except (ValueError, TypeError, KeyError, ZeroDivisionError, IndexError, AttributeError):
        return False
