"""The oracles' geometric decisions checked against exact arithmetic (fractions.Fraction).

A decision taken from the float sign of a quantity that is exactly zero
depends on how the BLAS kernel rounds (FMA or not), so it passes on one CPU
and fails on another. These tests recompute every such decision from the
floats the oracle used, in Fractions, so a wrong side fails on any CPU.
"""

import math
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import closure
import oracles
from oracles import _common, lp

F = Fraction


def fdot(a, b):
    return sum((F(float(x)) * F(float(y)) for x, y in zip(a, b)), F(0))


def fnorm2(a):
    return fdot(a, a)


def prepared(normal, mu, dim):
    """A grasp whose contact 0 has the given normal and friction (the others do not matter here)."""
    points = np.eye(3)[:, :dim] if dim == 3 else np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    normals = np.array([normal, normal, normal], dtype=float)
    return _common.prepare(points, normals, [mu, 0.5, 0.5])


# cones: random directions and the degenerate ones (axis-aligned normals, zero
# components, tiny and huge friction, few and many pyramid edges)
AXES2 = [[1, 0], [0, 1], [-1, 0], [0, -1], [1, 1], [-3, 4], [1e-300, 1], [1, 1e-300]]
AXES3 = [[1, 0, 0], [0, 1, 0], [0, 0, -1], [1, 1, 0], [1, 1, 1], [-2, 3, 6], [1e-300, 0, 1], [0, 1, 1e-300]]
MUS = [1e-6, 1e-3, 0.1, 0.25, 0.5, 1.0, 1.5, 10.0, 1e3, 1e6]


def _random_normals(dim, k, seed):
    rng = np.random.default_rng(seed)
    return [list(v) for v in rng.standard_normal((k, dim))]


def _check_2d(normal, mu):
    P = prepared(normal, mu, 2)
    E = _common.cone_edges(P, 2, "inner")[0]  # the LP's cone: exactly these two edges
    H = lp._facets(P, 0, 2, "inner")
    assert len(H) == 2
    for k, h in enumerate(H):
        on, other = E[k], E[1 - k]
        # inward: strictly positive on the other edge, in exact arithmetic on the floats used
        assert fdot(h, other) > 0, (normal, mu, k)
        # and on the facet line: zero on its own edge up to rounding
        assert abs(fdot(h, on)) <= F(1e-14) * F(math.sqrt(float(fnorm2(on)))), (normal, mu, k)
        assert abs(fnorm2(h) - 1) < F(1e-14)


def _check_3d(normal, mu, edges, approximation):
    P = prepared(normal, mu, 3)
    E = _common.cone_edges(P, edges, approximation)[0]
    H = lp._facets(P, 0, edges, approximation)
    assert len(H) == edges
    scale = max(math.sqrt(float(fnorm2(e))) for e in E)
    for a, h in enumerate(H):
        on = {a, (a + 1) % edges}
        for c, e in enumerate(E):
            v = fdot(h, e)
            if c in on:
                assert abs(v) <= F(1e-13) * F(scale), (normal, mu, edges, a, c, float(v))
            else:
                assert v > 0, (normal, mu, edges, a, c, float(v))
        assert fdot(h, P.units[0]) > 0  # the axis of the cone is inside too


@pytest.mark.parametrize("mu", MUS)
def test_lp_facets_2d_face_the_other_edge_exactly(mu):
    # The bug this guards: edge 0's side was chosen by h . e0, which is exactly 0
    # (h is perpendicular to e0), so its sign was rounding noise: on an AVX-512
    # CPU about a third of random planar grasps got an outward facet and a wrong verdict.
    for normal in AXES2 + _random_normals(2, 40, 1):
        _check_2d(normal, mu)


@pytest.mark.parametrize("approximation", ["inner", "outer"])
@pytest.mark.parametrize("edges", [3, 4, 8, 17, 64])
def test_lp_facets_3d_face_every_other_edge_exactly(edges, approximation):
    mus = [m for m in MUS if m <= 1e3] if edges < 64 else [m for m in MUS if 1e-3 <= m <= 10]
    for mu in mus:
        for normal in AXES3 + _random_normals(3, 12, edges):
            _check_3d(normal, mu, edges, approximation)


@settings(max_examples=200, deadline=None)
@given(st.lists(st.floats(-1e3, 1e3, allow_nan=False), min_size=2, max_size=3).filter(lambda v: any(v)),
       st.floats(1e-4, 1e4))
def test_lp_facets_property(normal, mu):
    if len(normal) == 2:
        _check_2d(normal, mu)
    else:
        _check_3d(normal, mu, 8, "inner")


def test_lp_facets_of_a_frictionless_contact_are_refused():
    # mu = 0: the cone is the ray n; it has no facets (check() writes T f = 0 for it)
    P = prepared([1.0, 2.0], 0.0, 2)
    with pytest.raises(ValueError, match="frictionless"):
        lp._facets(P, 0, 2, "inner")


def test_lp_2d_reproducer_from_the_issue():
    # the known answer that failed on AVX-512: the squeeze along C1C2 is exactly marginal
    p, n, mu = [[0, 0], [4, 0], [2, 2]], [[2, 1], [-2, 1], [0, 1]], 0.5
    assert closure.check(p, n, mu).verdict == closure.Verdict.EQUILIBRIUM
    assert oracles.lp.check(p, n, mu).verdict in (closure.Verdict.EQUILIBRIUM, closure.Verdict.UNKNOWN)


def test_lp_2d_agrees_with_closure_on_random_grasps():
    # 2-D cones are exact in the LP, so every decided verdict must be the certified one
    rng = np.random.default_rng(0)
    P, N = rng.standard_normal((100, 3, 2)), rng.standard_normal((100, 3, 2))
    wrong = []
    for k in range(100):
        v = oracles.lp.check(P[k], N[k], 0.5).verdict
        if v != closure.Verdict.UNKNOWN and v != closure.check(P[k], N[k], 0.5).verdict:
            wrong.append(k)
    assert wrong == []
