"""Valid grasps at extreme scales: check returns a certified verdict, check_batch the same code.

Every finite input that passes validation is a grasp closure must decide:
subnormal coordinates, 1e-300 next to 1e300 in one grasp, normals whose
components are all tiny or huge, mu from 0 through 5e-324 to 1e300, exact
zeros, parallel and antiparallel normals, coinciding points. (3-D grasps
with collinear contacts are `closure.core.collinear`'s and are left out here.)
"""

import math
from fractions import Fraction

import numpy as np
import pytest
from conftest import KERNELS
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import closure
from closure.core.context import _pow2_scale

BIG = 1.7976931348623157e308


def decided_everywhere(p, n, mu):
    """check's verdict, its certificate verified, and check_batch's code from both kernels."""
    r = closure.check(p, n, mu)
    assert r.certified and closure.verify(p, n, mu, r.certificate), (p, n, mu)
    m = np.broadcast_to(np.asarray(mu, dtype=float), (3,))[None, :]
    for kernel in KERNELS:
        code = closure.check_batch([p], [n], m, kernel=kernel)[0]
        assert code == int(r.verdict), (kernel, code, r.verdict, p, n, mu)
    return r.verdict


# -- the reproducers -------------------------------------------------------------

def test_subnormal_points():
    # _pow2_scale computed 2**1073 as a float (OverflowError): the scale is applied with ldexp now
    p = [[-5e-324, 0, 0], [5e-324, 0, 0], [0, 5e-324, 0]]
    n = [[1, 0, 0], [-1, 0, 0], [0, -1, 0]]
    assert decided_everywhere(p, n, 0.5) == closure.Verdict.FORCE_CLOSURE
    assert decided_everywhere([r[:2] for r in p], [r[:2] for r in n], 0.5) == closure.Verdict.FORCE_CLOSURE


@pytest.mark.parametrize("d", [2, 3])
def test_normal_with_every_component_below_2_to_minus_1024(d):
    # the same overflow, from a normal's own scale
    p = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]
    n = [[1e-310, 1e-310, 0], [-1, 0, 0], [0, -1, 0]]
    assert decided_everywhere([r[:d] for r in p], [r[:d] for r in n], 0.5) == closure.Verdict.FORCE_CLOSURE


def test_huge_and_tiny_points_in_one_grasp():
    # scaling 1e160 to ~1 made 1e-160 inexact, so nothing was scaled, the float guess of the dual
    # wrench overflowed to NaN ("cannot convert NaN"); check_batch's 0 was right
    p = [[0, -1e160, 0], [0, 0, 0], [1e-160, 0, 0]]
    n = [[2, 1, 2], [-2, 2, 1], [1, 1, 2]]
    assert decided_everywhere(p, n, 0.5) == closure.Verdict.NO_EQUILIBRIUM
    # where no scaling can help (1e300 next to 5e-324) the float guess is skipped
    assert decided_everywhere(p, n, 1e300) == closure.Verdict.FORCE_CLOSURE
    decided_everywhere([[0, -1e300, 0], [0, 0, 0], [5e-324, 0, 0]],
                       [[2, 1e-300, 2], [-2, 2e300, 1], [1, 1, 2e-300]], 0.5)


def test_no_offset_found():
    # the lift of a planar dual wrench doubled an offset from 1 at most 4000 times; here the
    # cone the plane misses needs a larger one (AssertionError "no offset found")
    p = [[3e+170, -1e+170, -2e+170], [-5e-324, 0.0, -1.5e-323], [3e+20, 2e+20, 0.0]]
    n = [[-1.0, -2.2250738585072014e-308, 2e-160], [-3.0, 1.5e-323, -3e+170], [-0.375, 1e-170, -0.375]]
    assert decided_everywhere(p, n, [0.25, 2.0, 1e+20]) == closure.Verdict.NO_EQUILIBRIUM


# -- the scaling itself ---------------------------------------------------------------------

FINITE = st.floats(allow_nan=False, allow_infinity=False, allow_subnormal=True)


@settings(max_examples=300, deadline=None)
@given(st.lists(FINITE, min_size=1, max_size=9))
def test_pow2_scale_is_exact_and_brings_the_maximum_near_one(xs):
    a = np.array(xs)
    b, s = _pow2_scale(a)
    assert isinstance(s, Fraction) and s > 0
    assert s.numerator & (s.numerator - 1) == 0 == s.denominator & (s.denominator - 1)  # a power of two
    assert all(Fraction(float(y)) == Fraction(float(x)) * s for x, y in zip(a, b))
    m = float(np.max(np.abs(b)))
    if m > 0:
        if m >= 1.0:  # scaled down only as far as exactness allows: one more halving would lose a bit
            assert not np.array_equal(np.ldexp(np.ldexp(b, -1), 1), b)
        else:
            assert 0.5 <= m < 1.0


# -- the class: extreme-scale valid grasps ---------------------------------------------------

MAGS = [5e-324, 1.5e-323, 1e-320, 2.0 ** -1022, 1e-308, 1e-300, 1e-170, 1e-160, 1e-20, 0.5, 1.0,
        3.0, 1e20, 1e160, 1e170, 1e300, BIG]
MUS = [0.0, 5e-324, 1e-300, 1e-170, 1e-20, 0.25, 0.5, 1.0, 2.0, 1e20, 1e170, 1e300]
MAG = st.sampled_from(MAGS)
SMALL = st.sampled_from([-3.0, -2.0, -1.0, -0.75, 0.0, 0.5, 1.0, 1.25, 2.0, 3.0])


def _finite(x):
    return x if math.isfinite(x) else math.copysign(BIG, x)


@st.composite
def coordinate(draw, scale=None):
    """A small dyadic multiple of a magnitude (the contact's, or its own), or any finite float."""
    if draw(st.integers(0, 5)) == 0:
        return draw(FINITE)
    return _finite(draw(SMALL) * (scale if scale is not None else draw(MAG)))


@st.composite
def extreme_grasps(draw, d):
    per_contact = draw(st.booleans())  # one magnitude per contact, or one per coordinate
    P = []
    for _ in range(3):
        s = draw(MAG) if per_contact else None
        P.append([draw(coordinate(s)) for _ in range(d)])
    N = []
    for _ in range(3):
        s = draw(MAG) if draw(st.booleans()) else None
        n = [draw(coordinate(s)) for _ in range(d)]
        assume(any(n))
        N.append(n)
    shape = draw(st.sampled_from(["free", "coincide", "antiparallel", "parallel"]))
    if shape == "coincide":
        P[1] = list(P[0])
    elif shape == "antiparallel":
        N[1] = [-x for x in N[0]]
    elif shape == "parallel":
        N[2] = [_finite(x * draw(st.sampled_from([1.0, 2.0 ** -600, 2.0 ** 600]))) for x in N[0]]
        assume(any(N[2]))
    mu = draw(st.one_of(st.sampled_from(MUS), st.lists(st.sampled_from(MUS), min_size=3, max_size=3)))
    return P, N, mu


def _collinear_3d(P):
    c = [[Fraction(x) for x in row] for row in P]
    u = [a - b for a, b in zip(c[1], c[0])]
    v = [a - b for a, b in zip(c[2], c[0])]
    return not any([u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]])


EXTREME = settings(max_examples=40, deadline=None,
                   suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])


@EXTREME
@given(extreme_grasps(2))
def test_extreme_planar_grasps_are_decided_and_certified(g):
    decided_everywhere(*g)


@EXTREME
@given(extreme_grasps(3))
def test_extreme_spatial_grasps_are_decided_and_certified(g):
    P, N, mu = g
    assume(not _collinear_3d(P))  # closure.core.collinear's, tested there
    decided_everywhere(P, N, mu)


# -- exact degeneracies survive any exact scaling ---------------------------------------------

@st.composite
def scaled_dyadic(draw):
    """A small dyadic grasp (exactly marginal cases are common) and the same grasp with its points
    scaled by 2^k and each normal by its own 2^k_i, far into the subnormal or huge range, where
    every scaled value is still exact."""
    from strategies import grasps

    p, n, mu = draw(grasps())
    k = draw(st.integers(-1070, 1015))
    ks = [draw(st.integers(-1070, 1020)) for _ in range(3)]
    ps = np.ldexp(p, k)
    ns = np.array([np.ldexp(row, kk) for row, kk in zip(n, ks)])
    assume(np.array_equal(np.ldexp(ps, -k), p))
    assume(all(np.array_equal(np.ldexp(r, -kk), row) for r, row, kk in zip(ns, n, ks)))
    return (p, n, mu), (ps, ns, mu)


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(scaled_dyadic())
def test_verdicts_are_invariant_under_exact_extreme_scaling(pair):
    # a marginal grasp at scale 2^-1060 is exactly as marginal as at scale 1: no sign may come from
    # rounding, underflow or overflow
    (p, n, mu), (ps, ns, mus) = pair
    if p.shape[1] == 3:
        assume(not _collinear_3d(p))
    assert decided_everywhere(ps, ns, mus) == closure.check(p, n, mu).verdict
