"""Certificates: exact evidence for a verdict, as JSON-ready data.

docs/design.md, section "Certificates". A certificate is a dict with exactly these keys::

    {"format": "closure-certificate/1",            # this string, exactly
     "verdict": "EQUILIBRIUM",                     # FORCE_CLOSURE | EQUILIBRIUM | NO_EQUILIBRIUM
     "dimension": 3,                               # an int (not a bool), the grasp's d
     "internal_force": [[fx, fy, fz], ...],        # FC (strict), EQUILIBRIUM; k rows of d numbers
     "wrench": {"force": [...], "torque": [...]},  # EQUILIBRIUM (<= 0), NO_EQUILIBRIUM (< 0)
     "radicands": ["D0", ...]}                     # present iff a number below is algebraic

FORCE_CLOSURE has internal_force and no wrench, NO_EQUILIBRIUM a wrench and
no internal_force, EQUILIBRIUM both. The wrench has exactly the keys
"force" (d numbers) and "torque" (one number in 2-D, about the input's
origin; three in 3-D).

Numbers are exact. A rational is a string in the canonical form
``str(fractions.Fraction)`` writes::

    rational := "0" | "-"? nonzero ("/" nonzero)?      nonzero := [1-9][0-9]*

in lowest terms with a denominator > 1 when one is written (no "+", no
"-0", no leading zeros, no exponent, no whitespace; JSON numbers are not
accepted). An algebraic number is a list of exactly ``2^len(radicands)``
rationals, the coefficients of ``prod_{j in m} sqrt(D_j)`` for bit masks
m = 0, 1, 2, ... (only where no rational evidence exists, e.g. a marginal
3-D equilibrium whose only force direction is irrational). Radicands are
rationals > 0 (perfect squares and products of other radicands are allowed:
every square root is the positive one, and `closure.verify` takes signs
exactly without assuming independence).

The size bounds (`BOUNDS`, with the table of why each is what it is) live in
`closure.checker.format`, shared with `closure.verify`, which checks them
before any arithmetic. A list is rejected by its length before it is read. The exact arithmetic
then has a work budget growing with the digits (`closure.verify.work_budget`).
Everything else has a fixed size: k force rows of d entries (one per contact,
in input order, 2 <= k <= 16; a FORCE_CLOSURE certificate may give zero rows
outside its support), a wrench of d + (1 or 3) numbers. `closure.verify` checks all of it with integers and
Fractions only.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np

from closure.checker.format import BOUNDS, FORMAT  # BOUNDS: re-exported, part of this module's API
from closure.exact.surd import Surd, exact_sign
from closure.exact.vector import dot

__all__ = ["interior_point", "some_point", "encode", "rational_str", "FORMAT", "BOUNDS"]

#: str(int) refuses more digits than sys.get_int_max_str_digits() (>= 640 unless 0,
#: unlimited): write big integers in pieces of at most this many digits instead of
#: changing that process-wide limit.
_CHUNK = 512


def _pow2_normaliser(v: np.ndarray) -> Fraction:
    m = float(np.max(np.abs(v))) if v.size else 0.0
    if not math.isfinite(m) or m == 0.0:
        return Fraction(1)
    return Fraction(2) ** (-math.frexp(m)[1])


def interior_point(t, accept=None):
    """A point of the cone strict on every needed row of the test t (which is strict).

    First a short rational: the rounded sum of the normalised float
    candidates, kept only if it passes exactly (every needed row strict, the
    others >= 0; or `accept(x)`, a cheaper exact test of the same thing, such
    as the final forces against the true cones); otherwise the exact sum of
    the exact candidates (always strict).
    """
    acc = np.zeros(t.m)
    for p, o in t.passing:
        v = t.approx[p] * o
        m = np.max(np.abs(v))
        if np.isfinite(m) and m > 0:
            acc += v / m
    if np.all(np.isfinite(acc)) and np.any(acc):
        x = [Fraction(float(a)) for a in acc]
        if accept is not None:
            if accept(x):
                return x
        else:
            need = t.need_strict
            if all(exact_sign(dot(r, x)) > (0 if need[j] else -1) for j, r in enumerate(t._exact_rows())):
                return x
    x = [0] * t.m
    for p, o in t.passing:
        cand = t.exact_candidate(p)
        w = _pow2_normaliser(t.approx[p]) * o
        x = [a + b * w for a, b in zip(x, cand)]
    return x


def _is_rational(v) -> bool:
    return not isinstance(v, Surd) or v.rational() is not None


def some_point(t):
    """A nonzero point of the cone (exact), rational when a candidate is."""
    best = None
    for p, o in t.passing:
        cand = [o * x for x in t.exact_candidate(p)]
        if all(_is_rational(x) for x in cand):
            return cand
        if best is None:
            best = cand
    return best


_POW10: dict = {}


def _pow10(k: int) -> int:
    p = _POW10.get(k)
    if p is None:
        p = _POW10[k] = 10 ** k
    return p


def _digits(n: int) -> str:
    """Decimal digits of n >= 0 without the int-string limit (divide and conquer)."""
    if n < _pow10(_CHUNK):
        return str(n)
    k = _CHUNK
    while _pow10(2 * k) <= n:
        k *= 2
    hi, lo = divmod(n, _pow10(k))
    return _digits(hi) + _digits(lo).rjust(k, "0")


def rational_str(x: Fraction) -> str:
    """str(Fraction(x)), for any number of digits: "p/q" or "p"."""
    x = Fraction(x)
    p, q = x.numerator, x.denominator
    s = ("-" if p < 0 else "") + _digits(abs(p))
    return s if q == 1 else s + "/" + _digits(q)


def _irrational(x) -> bool:
    return isinstance(x, Surd) and x.rational() is None


def encode(verdict, dim, forces=None, wrench=None) -> dict:
    """The certificate for `verdict` (see the module docstring for the format).

    Only the radicands that some number uses are written (the exact path's field
    collects every square root it took, often many more than the evidence needs),
    and each algebraic number is written over those alone."""
    out = {"format": FORMAT, "verdict": verdict.name, "dimension": dim}
    numbers = [x for f in forces or () for x in f]
    if wrench is not None:
        wf, wt = wrench
        numbers += list(wf) + ([wt] if dim == 2 else list(wt))
    alg = [x for x in numbers if _irrational(x)]
    field = max((x.f.radicands for x in alg), key=len, default=[])
    used = 0
    for x in alg:
        for m in x.c:
            used |= m
    keep = [j for j in range(len(field)) if used >> j & 1]

    def num(x):
        if not _irrational(x):
            return rational_str(x.rational() if isinstance(x, Surd) else Fraction(x))
        packed = {}
        for m, v in x.c.items():
            packed[sum(1 << b for b, j in enumerate(keep) if m >> j & 1)] = v
        return [rational_str(packed.get(k, Fraction(0))) for k in range(1 << len(keep))]

    if forces is not None:
        out["internal_force"] = [[num(x) for x in f] for f in forces]
    if wrench is not None:
        out["wrench"] = {
            "force": [num(x) for x in wf],
            "torque": num(wt) if dim == 2 else [num(x) for x in wt],
        }
    if keep:
        out["radicands"] = [rational_str(field[j]) for j in keep]
    return out
