"""The double-double stage (closure.exact.expansion): its bounds hold and it never returns a wrong sign.

Values are compared with exact Fractions on random and near-zero inputs: ulp-perturbed
determinants, cancellations, huge and tiny exponents, subnormals, square roots and the
signs of a + b sqrt(D). Where the bound cannot decide, the stage must say so (UNDECIDED).
"""

import math
import random
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from closure.contact import as_grasp
from closure.core.decide import decide
from closure.exact.expansion import XF
from closure.exact.filtered import AF, SAFETY, UNDECIDED
from closure.exact.surd import Field, exact_sign
from closure.exact.vector import det3
from closure.studies.bench import workload


def _exact(x: XF) -> Fraction:
    return Fraction(x.h) + Fraction(x.l)


def _sign(q) -> int:
    return (q > 0) - (q < 0)


def check_value(x: XF, truth: Fraction) -> None:
    """The bound contains the truth, and a decided sign is the truth's."""
    if math.isfinite(x.h) and math.isfinite(x.l) and math.isfinite(x.e):
        assert abs(_exact(x) - truth) <= Fraction(x.e) * Fraction(SAFETY), (x, truth)
    s = x.sign()
    if s != UNDECIDED:
        assert s == _sign(truth), (x, truth)


# ---- shrinkable exact floats --------------------------------------------------------

def _float(m: int, k: int) -> float:
    """m 2^k as a float, or 0.0 where it leaves the float range (exact where it is one)."""
    try:
        x = math.ldexp(float(m), k)
    except OverflowError:
        return 0.0
    return x if math.isfinite(x) and Fraction(x) == Fraction(m) * Fraction(2) ** k else 0.0


MANT = st.integers(-(2 ** 53 - 1), 2 ** 53 - 1)
FLOATS = st.one_of(
    st.builds(_float, MANT, st.integers(-60, 8)),  # near 1
    st.builds(_float, st.integers(-64, 64), st.integers(-4, 4)),  # small dyadic: exact cancellations
    st.builds(_float, MANT, st.integers(-1126, -1074)),  # subnormal and tiny
    st.builds(_float, MANT, st.integers(400, 480)),  # huge (products near the top of the range)
)


def ulps(x: float, k: int) -> float:
    for _ in range(abs(k)):
        x = math.nextafter(x, math.copysign(math.inf, k))
    return x


@st.composite
def expressions(draw, depth=3):
    """(XF, AF, Fraction) of one random expression over exact floats."""
    if depth == 0 or draw(st.booleans()):
        x = draw(FLOATS)
        return XF(x), AF(x), Fraction(x)
    a = draw(expressions(depth=depth - 1))
    b = draw(expressions(depth=depth - 1))
    op = draw(st.sampled_from("+-*"))
    if op == "+":
        return a[0] + b[0], a[1] + b[1], a[2] + b[2]
    if op == "-":
        return a[0] - b[0], a[1] - b[1], a[2] - b[2]
    return a[0] * b[0], a[1] * b[1], a[2] * b[2]


@settings(max_examples=400, deadline=None)
@given(expressions(depth=4))
def test_bound_contains_the_value(expr):
    x, _, truth = expr
    check_value(x, truth)


@settings(max_examples=200, deadline=None)
@given(expressions(depth=3), st.integers(-3, 3))
def test_cancellation_against_a_perturbed_copy(expr, k):
    # x - x' with x' the float of x moved by k ulps: the float filter sees noise, the value is tiny
    x, _, truth = expr
    if not math.isfinite(x.h):
        return
    y = ulps(x.h, k)
    check_value(x - XF(y), truth - Fraction(y))
    check_value(x * x - XF(y) * XF(y), truth * truth - Fraction(y) ** 2)


def _sqrt_holds(r: XF, X: Fraction) -> bool:
    """sqrt(X) lies in [h + l - e S, h + l + e S]."""
    mid, rad = _exact(r), Fraction(r.e) * Fraction(SAFETY)
    lo, hi = mid - rad, mid + rad
    return hi >= 0 and hi * hi >= X and (lo <= 0 or lo * lo <= X)


@settings(max_examples=300, deadline=None)
@given(expressions(depth=3))
def test_sqrt_bound(expr):
    x, _, truth = expr
    sq = x * x  # a value >= 0 with its own error
    if not (math.isfinite(sq.h) and math.isfinite(sq.e)):
        return
    r = sq.sqrt()
    if math.isfinite(r.e):
        assert _sqrt_holds(r, truth * truth)
    r0 = XF(abs(x.h)).sqrt()  # an exact input
    if math.isfinite(r0.e):
        assert _sqrt_holds(r0, abs(Fraction(x.h)))


def _surd_value(a, b, d):
    f = Field()
    return a + b * f.root(d)


@settings(max_examples=300, deadline=None)
@given(expressions(depth=2), expressions(depth=2), st.integers(1, 2 ** 40), st.integers(-2, 2))
def test_surd_sign(ea, eb, dm, k):
    # the sign of a + b sqrt(D) from a, b, D as double-doubles, near a cancellation:
    # a is moved to about -b sqrt(D) (k ulps off the rounded product)
    b, _, bq = eb
    d = float(dm) / 64
    root = XF(d).sqrt()
    if not math.isfinite(b.h):
        return
    a_f = ulps(-(b.h * math.sqrt(d)), k)
    for a, aq in ((XF(a_f), Fraction(a_f)), (ea[0], ea[2])):
        x = a + b * root
        truth = exact_sign(_surd_value(aq, bq, Fraction(d)))
        s = x.sign()
        if s != UNDECIDED:
            assert s == truth


def test_exact_zero_through_an_irrational_root_is_undecided():
    r = XF(2.0).sqrt()
    z = r * r - XF(2.0)
    assert z.sign() == UNDECIDED
    assert (XF(0.5) * XF(3.0) - XF(1.5)).sign() == 0  # an exact rational zero: e == 0


def test_overflow_and_nan_are_undecided():
    big = XF(1e300) * XF(1e300)
    assert big.sign() == UNDECIDED
    assert XF(math.nan).sign() == UNDECIDED


def _near_singular(rng):
    """A 3x3 dyadic matrix with row 3 = row 1 + row 2 (singular), every entry moved by -3..3 ulps."""
    r1 = [float(rng.randint(-64, 64)) / 8 for _ in range(3)]
    r2 = [float(rng.randint(-64, 64)) / 8 * rng.choice([1.0, 3.0, 1 / 3]) for _ in range(3)]
    r3 = [a + b for a, b in zip(r1, r2)]
    return [[ulps(x, rng.randint(-3, 3)) for x in row] for row in (r1, r2, r3)]


def test_ulp_perturbed_determinants():
    rng = random.Random(5)
    decided_af = decided_xf = nonzero = 0
    for _ in range(1500):
        M = _near_singular(rng)
        # huge and tiny scales: beyond 2^+-300 the products leave the range (undecided, never wrong)
        e = rng.choice([0, 0, 0, -250, 250, -1000, -600, 500, 900])
        M = [[math.ldexp(x, e) for x in row] for row in M]
        truth = det3(*[[Fraction(x) for x in row] for row in M])
        x = det3(*[[XF(v) for v in row] for row in M])
        check_value(x, truth)
        if abs(e) <= 300:
            nonzero += truth != 0
            decided_af += det3(*[[AF(v) for v in row] for row in M]).sign() != UNDECIDED
            decided_xf += x.sign() != UNDECIDED
    # the stage decides what the float filter cannot (all but exact zeros, which these are not)
    assert decided_xf == nonzero > decided_af


def test_subnormal_products():
    rng = random.Random(11)
    for _ in range(2000):
        a = math.ldexp(rng.randint(1, 2 ** 52), rng.randint(-1130, -1000))
        b = math.ldexp(rng.randint(1, 2 ** 52), rng.randint(-60, 60)) * rng.choice([1, -1])
        c = math.ldexp(rng.randint(1, 2 ** 52), rng.randint(-1130, -1000))
        x = XF(a) * XF(b) + XF(c) * XF(c) - XF(a) * XF(c)
        check_value(x, Fraction(a) * Fraction(b) + Fraction(c) ** 2 - Fraction(a) * Fraction(c))


# ---- the decision path -------------------------------------------------------------

def _rows(n):
    P, N, M = workload("near-degenerate", n, 3)
    return [as_grasp(P[i], N[i], M[i]) for i in range(n)]


def test_near_degenerate_verdicts_with_and_without_the_stage(monkeypatch):
    grasps = _rows(12)
    with_stage = [decide(g, certify=False)[0] for g in grasps]
    monkeypatch.setattr(XF, "sign", lambda self: UNDECIDED)  # every sign past the filter goes exact
    assert with_stage == [decide(g, certify=False)[0] for g in grasps]


def test_stage_counts_are_reported():
    import closure

    P, N, M = workload("near-degenerate", 8, 4)
    tot = {"exact_fallbacks": 0, "expansion_decided": 0, "exact_decided": 0}
    for i in range(8):
        f = closure.check(P[i], N[i], M[i]).details["filter"]
        for k in tot:
            tot[k] += f[k]
    assert tot["exact_fallbacks"] == tot["expansion_decided"] + tot["exact_decided"]
    # (closure.check certifies too: the dual test's signs there still go exact)
    assert tot["expansion_decided"] > 0.8 * tot["exact_fallbacks"] > 0


@pytest.mark.parametrize("seed", [0, 1])
def test_verdicts_with_and_without_the_stage(seed, monkeypatch):
    from closure.testing.generators import cases

    fams = ["near-marginal-3d", "tangent-plane-3d", "marginal-3d", "near-marginal-2d", "near-concurrent-2d"]
    grasps = []
    for fam in fams:
        P, N, M = cases(fam, seed, 0, 6)
        grasps += [as_grasp(P[i], N[i], M[i]) for i in range(6)]
    got = [decide(g)[:2] for g in grasps]
    monkeypatch.setattr(XF, "sign", lambda self: UNDECIDED)
    want = [decide(g)[:2] for g in grasps]
    assert [v for v, _ in got] == [v for v, _ in want]
    assert [c for _, c in got] == [c for _, c in want]  # the same certificates, number for number


def test_numpy_helpers_untouched():
    # XF is a Python-float type: numpy scalars convert exactly
    x = XF(float(np.float64(0.1))) * 3
    check_value(x, Fraction(0.1) * 3)


# ---- the exact stage: surd signs on integers -----------------------------------------

RATS = st.builds(Fraction, st.integers(-10 ** 6, 10 ** 6), st.integers(1, 2 ** 20))


@settings(max_examples=300, deadline=None)
@given(st.lists(RATS, min_size=3, max_size=3), st.lists(RATS, min_size=8, max_size=8), st.booleans())
def test_integer_surd_sign_equals_the_fraction_recursion(rads, coeffs, make_zero):
    from closure.exact.surd import Surd, _int_sign, _integers, _sign

    f = Field()
    f.radicands = [abs(d) + Fraction(1, 3) for d in rads]
    x = Surd(f, dict(enumerate(coeffs)))
    if make_zero:  # dependent radicands D_1 = 4 D_0: 2 sqrt(D_0) - sqrt(D_1) is a zero no mask shows
        f.radicands[1] = 4 * f.radicands[0]
        z = Surd(f, {1: 2 * coeffs[0], 2: -coeffs[0]})
        x = z * x + z * Surd(f, {4: coeffs[1]}) + z
        assert x.c or coeffs[0] == 0
    want = _sign(x.c, f.radicands)
    assert _int_sign(*_integers(x.c, f.radicands)) == want
    assert x.sign() == want


# ---- cone membership: double-double first -------------------------------------------

FRACS = st.one_of(
    st.builds(Fraction, st.integers(-2 ** 60, 2 ** 60), st.integers(1, 2 ** 40)),  # not floats
    st.builds(lambda m, k: Fraction(m) * Fraction(2) ** k, st.integers(-2 ** 53, 2 ** 53), st.integers(-1100, 60)),
)


@settings(max_examples=300, deadline=None)
@given(st.lists(FRACS, min_size=3, max_size=3), st.lists(FRACS, min_size=3, max_size=3), FRACS,
       st.booleans(), st.integers(-2, 2))
def test_cone_membership_equals_the_exact_test(f, n, mu, strict, k):
    from closure.core.cone import _holds, cone_form, dual_form, in_cone, in_dual

    if k:  # onto the cone's boundary (|n| = 5, n.f = 4, |f x n| = 3: mu = 3/4), moved by k 2^-60
        n, mu = [Fraction(0), Fraction(0), Fraction(5)], Fraction(3, 4)
        f = [Fraction(3) + Fraction(k, 2 ** 60), Fraction(0), Fraction(4)]
    want = _holds(*cone_form(f, n, 1 + mu * mu), strict)
    assert in_cone(f, n, mu, strict) == want
    assert in_dual(f, n, mu, strict) == _holds(*dual_form(f, n, mu), strict)
