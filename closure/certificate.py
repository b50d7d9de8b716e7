"""Certificates: exact evidence for a verdict, as JSON-ready data.

Design section 5. A certificate is a dict::

    {"format": "closure-certificate/1", "verdict": "EQUILIBRIUM",
     "dimension": 3,
     "internal_force": [[fx, fy, fz], ...],        # FC (strict), EQUILIBRIUM
     "wrench": {"force": [...], "torque": [...]},  # EQUILIBRIUM (<= 0), NO_EQUILIBRIUM (< 0)
     "radicands": ["D0", ...]}                     # only if a number below uses them

Numbers are exact: a rational is a string ``"p/q"`` (or ``"p"``); an
algebraic number is a list of rational strings, the coefficients of
``prod_{j in m} sqrt(D_j)`` for bit masks m = 0, 1, 2, ... (only where no
rational evidence exists, e.g. a marginal 3-D equilibrium whose only force
direction is irrational). The torque is a scalar in 2-D, about the
input's origin. `closure.verify` checks all of it with Fractions only.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np

from .surd import Surd, exact_sign
from .vector import dot

__all__ = ["interior_point", "some_point", "encode", "FORMAT"]

FORMAT = "closure-certificate/1"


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


def _num(x, radicands):
    if isinstance(x, Surd):
        r = x.rational()
        if r is not None:
            return str(r)
        radicands.extend(x.f.radicands[len(radicands):])
        size = 1 << len(x.f.radicands)
        return [str(x.c.get(m, Fraction(0))) for m in range(size)]
    return str(Fraction(x))


class _BigIntegers:
    """Exact evidence can have numbers of thousands of digits: lift Python's
    integer-string limit while writing them (and restore it)."""

    def __enter__(self):
        import sys

        self.old = sys.get_int_max_str_digits() if hasattr(sys, "get_int_max_str_digits") else None
        if self.old is not None:
            sys.set_int_max_str_digits(0)

    def __exit__(self, *exc):
        import sys

        if self.old is not None:
            sys.set_int_max_str_digits(self.old)


def encode(verdict, dim, forces=None, wrench=None) -> dict:
    with _BigIntegers():
        return _encode(verdict, dim, forces, wrench)


def _encode(verdict, dim, forces=None, wrench=None) -> dict:
    radicands: list = []
    out = {"format": FORMAT, "verdict": verdict.name, "dimension": dim}
    if forces is not None:
        out["internal_force"] = [[_num(x, radicands) for x in f] for f in forces]
    if wrench is not None:
        wf, wt = wrench
        out["wrench"] = {
            "force": [_num(x, radicands) for x in wf],
            "torque": _num(wt, radicands) if dim == 2 else [_num(x, radicands) for x in wt],
        }
    if radicands:
        out["radicands"] = [str(d) for d in radicands]
    return out
