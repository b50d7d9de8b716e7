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
import strategies as grasp_strategies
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
    # every edge against every facet: m^2 exact dot products per cone, so fewer cones for m = 64
    many = edges >= 64
    mus = [1e-3, 0.5, 10.0] if many else [m for m in MUS if m <= 1e3]
    normals = AXES3[:5] + _random_normals(3, 2, edges) if many else AXES3 + _random_normals(3, 12, edges)
    for mu in mus:
        for normal in normals:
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


# ---- rank tests and hull decisions against exact ranks and exact verdicts ----
#
# Normals from Pythagorean triples have rational unit vectors, so with dyadic
# points and friction the ideal 2-D cone edges n +- mu perp(n) and their
# wrenches are exact rationals: their ranks, and whether the origin is
# inside, on or outside their hull (closure.check's exact verdict), are
# known exactly, while the oracles see them rounded. Exact degeneracies
# (collinear or coincident contacts, frictionless ones, edges exactly on the
# line between contacts, origin exactly on the hull) are frequent here.

PYTH = [(1, 0), (0, 1), (-1, 0), (0, -1), (3, 4), (4, 3), (-3, 4), (4, -3), (-4, -3), (3, -4),
        (5, 12), (-12, 5), (8, 15), (-15, -8), (1, 1)]  # (1, 1): irrational unit, kept out of exact checks
PYTH_EXACT = PYTH[:-1]
COORD = st.integers(-8, 8).map(lambda k: k / 4)
MU2 = st.sampled_from([0.0, 0.25, 0.5, 0.75, 1.0, 1.5, 2.0])


def _frank(rows):
    """Rank of a list of Fraction rows (Gaussian elimination)."""
    M = [list(r) for r in rows]
    rank, ncol = 0, len(M[0]) if M else 0
    for c in range(ncol):
        piv = next((r for r in range(rank, len(M)) if M[r][c] != 0), None)
        if piv is None:
            continue
        M[rank], M[piv] = M[piv], M[rank]
        for r in range(len(M)):
            if r != rank and M[r][c] != 0:
                k = M[r][c] / M[rank][c]
                M[r] = [a - k * b for a, b in zip(M[r], M[rank])]
        rank += 1
    return rank


@st.composite
def pyth_grasps(draw):
    kind = draw(st.sampled_from(["general", "collinear", "coincident"]))
    if kind == "general":
        pts = [[draw(COORD), draw(COORD)] for _ in range(3)]
    elif kind == "collinear":
        base, dirn = [draw(COORD), draw(COORD)], draw(st.sampled_from(PYTH_EXACT))
        ts = draw(st.lists(st.integers(-3, 3), min_size=3, max_size=3))
        pts = [[base[0] + t * dirn[0] / 4, base[1] + t * dirn[1] / 4] for t in ts]
    else:
        pts = [[draw(COORD), draw(COORD)]] * 3
    normals = [list(draw(st.sampled_from(PYTH_EXACT))) for _ in range(3)]
    mu = draw(st.one_of(MU2, st.lists(MU2, min_size=3, max_size=3)))
    return np.array(pts, dtype=float), np.array(normals, dtype=float), mu


def _ideal_wrenches(points, normals, mu):
    """Exact 2-D edge wrenches (f, c x f) with unit normals n = raw / |raw| rational."""
    mus = mu if isinstance(mu, list) else [mu] * 3
    rows = []
    for c, nr, m in zip(points, normals, mus):
        length = {(3, 4): 5, (4, 3): 5, (5, 12): 13, (12, 5): 13, (8, 15): 17, (15, 8): 17}.get(
            (abs(int(nr[0])), abs(int(nr[1]))), 1)
        n = [F(int(nr[0]), length), F(int(nr[1]), length)]
        t = [-n[1], n[0]]
        m = F(m)
        es = [n] if m == 0 else [[n[0] + m * t[0], n[1] + m * t[1]], [n[0] - m * t[0], n[1] - m * t[1]]]
        cx, cy = F(float(c[0])), F(float(c[1]))
        rows += [[e[0], e[1], cx * e[1] - cy * e[0]] for e in es]
    return rows


@settings(max_examples=150, deadline=None)
@given(pyth_grasps())
def test_rank_decisions_equal_exact_ranks(g):
    from oracles._common import span_rank

    p, n, mu = g
    W = _ideal_wrenches(p, n, mu)
    r = oracles.hull.check(p, n, mu)
    assert r.details["rank"] == _frank(W)
    if "affine_rank" in r.details and not r.details.get("flat"):
        assert r.details["affine_rank"] == _frank([[a - b for a, b in zip(w, W[0])] for w in W[1:]])
    # the span of the cones' wrenches (socp, lp): full for a frictional contact, the ray for mu = 0
    mus = mu if isinstance(mu, list) else [mu] * 3
    span = []
    for c, nr, m in zip(p, n, mus):
        cx, cy = F(float(c[0])), F(float(c[1]))
        for f in ([[F(float(nr[0])), F(float(nr[1]))]] if m == 0 else [[F(1), F(0)], [F(0), F(1)]]):
            span.append([f[0], f[1], cx * f[1] - cy * f[0]])
    assert span_rank(_common.prepare(p, n, mu)) == _frank(span)


def _graspit_exact(truth, W):
    """GraspIt!'s convention in exact arithmetic: the origin in the closed hull of a full-rank wrench set."""
    return truth != closure.Verdict.NO_EQUILIBRIUM and _frank(W) == len(W[0])


@settings(max_examples=150, deadline=None)
@given(pyth_grasps())
def test_planar_decisions_equal_exact_ones(g):
    # 2-D cones are exact in hull, lp and socp: a decided verdict is the exact one;
    # GraspIt!'s convention is exact-zero sensitive (origin on the hull counts):
    # it must give its exact answer, not the sign of a rounded offset
    p, n, mu = g
    truth = closure.check(p, n, mu).verdict
    for name in ("hull-inner", "hull-outer", "lp", "socp"):
        v = oracles.get(name)(p, n, mu).verdict
        assert v in (truth, closure.Verdict.UNKNOWN), (name, v, truth)
    fc = oracles.get("graspit")(p, n, mu).verdict == closure.Verdict.FORCE_CLOSURE
    assert fc == _graspit_exact(truth, _ideal_wrenches(p, n, mu)), (truth, oracles.get("graspit")(p, n, mu).details)


def test_lp_refuses_friction_it_cannot_resolve():
    p, n = [[0, 0], [1, 0], [0, 1]], [[1, 0], [-1, 0], [0, -1]]
    for mu in (1e-12, 1e12):
        r = oracles.lp.check(p, n, mu)
        assert r.verdict == closure.Verdict.UNKNOWN and "mu[0]" in r.reason
    reason = oracles.lp.check(p, n, [0.0, 0.5, 0.5]).reason
    assert reason is None or "mu" not in reason


def test_tiny_and_huge_inputs_keep_their_geometry():
    # np.linalg.norm((0, 1e-184)) underflows to 0 (nan unit normals) and centroid
    # distances of 1e200 overflow: both are scaled by powers of two first
    P = _common.prepare([[0, 0], [1e200, 0], [0, 1e200]], [[0, 1e-184], [-1, 0], [1e-300, -1e-300]], 0.5)
    assert np.all(np.isfinite(P.units)) and np.allclose(P.units[0], [0, 1])
    assert np.allclose(P.units[2], [2 ** -0.5, -(2 ** -0.5)])
    Q = _common.prepare([[0, 0], [1, 0], [0, 1]], [[0, 1], [-1, 0], [1, -1]], 0.5)
    assert np.allclose(P._rel, Q._rel)


def test_every_tolerance_is_in_one_documented_place():
    # a decision near an exact zero is taken against a named tolerance, and every one is listed
    found = {}
    for mod in (oracles.socp, oracles.lp, oracles.hull, oracles.peers, oracles.conventions):
        for name in dir(mod):
            if name.isupper() and any(k in name for k in ("BAND", "TOL", "THRESH", "ON_HULL", "RESOLVED", "CUTOFF")):
                found[f"{mod.__name__.split('.')[-1]}.{name}"] = getattr(mod, name)
    assert found == {k: v for k, (v, _) in oracles.TOLERANCES.items()}
    for key in found:
        assert key.split(".")[1] in oracles.__doc__


@settings(max_examples=100, deadline=None)
@given(grasp_strategies.grasps(d=3) | grasp_strategies.grasps(d=3, collinear=True))
def test_span_rank_3d_equals_exact_rank(g):
    # socp and lp call force closure only at full span rank: the float rank must be the exact one
    from oracles._common import span_rank

    p, n, mu = g
    mus = mu if isinstance(mu, list) else [mu] * 3
    rows = []
    for c, nr, m in zip(p, n, mus):
        c = [F(float(x)) for x in c]
        for f in ([[F(float(x)) for x in nr]] if m == 0 else [[F(int(i == j)) for j in range(3)] for i in range(3)]):
            rows.append(f + [c[1] * f[2] - c[2] * f[1], c[2] * f[0] - c[0] * f[2], c[0] * f[1] - c[1] * f[0]])
    assert span_rank(_common.prepare(p, n, mu)) == _frank(rows)


def test_answers_on_exact_equilibria_do_not_depend_on_rounding():
    # A dyadic translation and scaling the normals by a small odd integer are exact and leave the
    # grasp (its cones, its pyramids) the same; they only change how unit normals, edges and
    # centroid-relative torques round. On exact equilibria GraspIt!'s on-hull test read the sign
    # of an offset that is 0 in exact arithmetic (6 of the 28 grasps here flipped with the rounding,
    # and the LP one); every oracle must answer the same for both.
    rng = np.random.default_rng(1)
    equilibria = 0
    for it in range(1500):
        d = 2 if it % 2 else 3
        p = rng.integers(-6, 7, (3, d)) / 4
        n = rng.integers(-4, 5, (3, d)).astype(float)
        mu = float(rng.choice([0.25, 0.5, 1.0, 0.0]))
        shift, k = rng.integers(-64, 65, d) / 8, float(rng.choice([3.0, 5.0, 7.0]))
        if (np.abs(n).sum(axis=1) == 0).any() or closure.check(p, n, mu).verdict != closure.Verdict.EQUILIBRIUM:
            continue
        equilibria += 1
        for name in oracles.available():
            if name in oracles.registry.OPT_IN:  # the tools' own frames and moment centres: not invariant
                continue
            a, b = oracles.get(name)(p, n, mu), oracles.get(name)(p + shift, k * n, mu)
            assert a.verdict == b.verdict, (name, p.tolist(), n.tolist(), mu, shift.tolist(), k, a.details, b.details)
    assert equilibria >= 15
