"""The float filter: its bounds hold, it decides exact zeros, its counts are visible."""

import random
from fractions import Fraction

import numpy as np

import closure
from closure.exact.filtered import AA, AF, UNDECIDED


def exact_and_approx(depth, rng):
    if depth == 0:
        x = rng.choice([rng.uniform(-1, 1), rng.uniform(-1e-8, 1e-8), float(rng.randint(-4, 4)) / 8,
                        rng.uniform(-1e6, 1e6)])
        return Fraction(x), AF(x)
    a, fa = exact_and_approx(depth - 1, rng)
    b, fb = exact_and_approx(depth - 1, rng)
    op = rng.choice("+-*")
    if op == "+":
        return a + b, fa + fb
    if op == "-":
        return a - b, fa - fb
    return a * b, fa * fb


def test_af_bound_contains_the_true_value():
    rng = random.Random(7)
    for _ in range(3000):
        exact, approx = exact_and_approx(rng.randint(1, 6), rng)
        assert abs(Fraction(approx.v) - exact) <= Fraction(approx.e) * Fraction(closure.exact.filtered.SAFETY)
        s = approx.sign()
        if s != UNDECIDED:
            assert s == (exact > 0) - (exact < 0)


def test_aa_matches_af():
    rng = np.random.default_rng(3)
    a, b = rng.standard_normal(200), rng.standard_normal(200) * 1e-9
    A, B = AA(a), AA(b)
    prod = (A * B + A) * (A - B)
    for i in range(200):
        x = (AF(a[i]) * AF(b[i]) + AF(a[i])) * (AF(a[i]) - AF(b[i]))
        assert prod.v[i] == x.v
        assert prod.e[i] <= x.e * 4 + 1e-300 and x.e <= prod.e[i] * 4 + 1e-300


def test_exact_zero_decided_without_fallback():
    # dyadic inputs: every product and sum is exact, so e == 0 decides sign 0
    x = AF(0.5) * AF(3.0) - AF(1.5)
    assert x.e == 0 and x.sign() == 0
    y = AF(0.1) * AF(3.0) - AF(0.3)  # inexact, true value 0.1*3 - 0.3 != 0 in binary
    exact = Fraction(0.1) * 3 - Fraction(0.3)
    assert y.sign() != UNDECIDED and y.sign() == (exact > 0) - (exact < 0)


def test_overflow_is_undecided():
    big = AF(1e300) * AF(1e300)
    assert big.sign() == UNDECIDED


def test_fallback_counts_are_visible():
    before = closure.filter_stats.exact + closure.filter_stats.decided
    # the frictionless 120-degree grasp: concurrent lines through sqrt(3)/2
    # coordinates, genuinely zero determinants that floats cannot certify
    s3 = 0.8660254037844386
    r = closure.check([[1, 0], [-0.5, s3], [-0.5, -s3]], [[-1, 0], [0.5, -s3], [0.5, s3]], 0.0)
    f = r.to_dict()["details"]["filter"]
    assert f["exact_fallbacks"] > 0 and f["sign_tests"] > f["exact_fallbacks"]
    assert 0 < f["fallback_rate"] < 1
    assert closure.filter_stats.exact + closure.filter_stats.decided >= before + f["sign_tests"]
    dyadic = closure.check([[0, 0], [4, 0], [2, 2]], [[1, 0], [-1, 0], [0, -1]], 0.5)
    assert dyadic.details["filter"]["exact_fallbacks"] == 0


def test_huge_and_tiny_scales_agree():
    p = np.array([[0.0, 0.0], [4.0, 0.0], [2.0, 2.0]])
    n = np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, -1.0]])
    v = closure.check(p, n, 0.5).verdict
    for s in (1e150, 1e-150, 2.0 ** 1000, 2.0 ** -1000):
        r = closure.check(p * s, n / s, 0.5)
        assert r.verdict == v and closure.verify(p * s, n / s, 0.5, r.certificate)
