"""Grasps of k contacts (2 <= k <= 16): input, dispatch, known answers (docs/design.md, "The model")."""

from __future__ import annotations

import numpy as np
import pytest

import closure


@pytest.mark.parametrize("k", [2, 4, 16])
def test_k_contacts_are_valid_input(k):
    pts = [[float(i), 0.0] for i in range(k)]
    g = closure.Grasp(pts, [[0.0, 1.0]] * k, 0.5)
    assert g.k == k and g.points.shape == (k, 2) and g.mu.shape == (k,)
    g = closure.Grasp(pts, [[0.0, 1.0]] * k, [0.25] * k)
    assert g.mu.tolist() == [0.25] * k


@pytest.mark.parametrize("k", [1, 17])
def test_contact_counts_out_of_range_are_named(k):
    with pytest.raises(closure.InvalidGrasp, match=rf"points has shape \({k}, 2\).*2 <= k <= 16"):
        closure.check([[0.0, 0.0]] * k, [[1.0, 0.0]] * k, 0.5)


def test_mu_needs_one_entry_per_contact():
    with pytest.raises(closure.InvalidGrasp, match="mu has 3 entries.*4 \\(one per contact\\)"):
        closure.Grasp([[0.0, 0.0]] * 4, [[1.0, 0.0]] * 4, [0.5] * 3)
    with pytest.raises(closure.InvalidGrasp, match=r"mu has shape \(1, 4\)"):
        closure.Grasp([[0.0, 0.0]] * 4, [[1.0, 0.0]] * 4, np.full((1, 4), 0.5))
    with pytest.raises(closure.InvalidGrasp, match=r"normals has shape \(4, 2\) but points has shape \(3, 2\)"):
        closure.Grasp([[0.0, 0.0]] * 3, [[1.0, 0.0]] * 4, 0.5)


def test_paper_method_is_three_contacts_only():
    with pytest.raises(closure.InvalidGrasp, match="paper.*three-contact.*4 contacts"):
        closure.check([[0.0, 0.0]] * 4, [[1.0, 0.0]] * 4, 0.5, method="paper")


# --- an independent exact reference (no closure decision code) -----------------------------------

from fractions import Fraction  # noqa: E402
from itertools import combinations  # noqa: E402

from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from closure.core import planar_many  # noqa: E402
from closure.testing import generators  # noqa: E402

FC, EQ, NO = closure.Verdict.FORCE_CLOSURE, closure.Verdict.EQUILIBRIUM, closure.Verdict.NO_EQUILIBRIUM


def _wrenches(points, normals, mu):
    """Primitive wrenches (e, c x e) of the cone edges, Fractions."""
    out = []
    for c, n, m in zip(points, normals, np.broadcast_to(mu, (len(points),))):
        c = [Fraction(float(x)) for x in c]
        n = [Fraction(float(x)) for x in n]
        m = Fraction(float(m))
        for s in ((1, -1) if m else (0,)):
            e = (n[0] - s * m * n[1], n[1] + s * m * n[0])
            out.append((e[0], e[1], c[0] * e[1] - c[1] * e[0]))
    return out


def _det(a, b, c):
    return (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
            + a[2] * (b[0] * c[1] - b[1] * c[0]))


def _in_cone_of(b, V) -> bool:
    """b in cone(V), by Caratheodory: b is a nonnegative combination of at most three
    linearly independent members of V (Cramer's rule over every subset)."""
    if not any(b):
        return True
    for v in V:  # one vector: b = t v, t > 0
        cr = (b[1] * v[2] - b[2] * v[1], b[2] * v[0] - b[0] * v[2], b[0] * v[1] - b[1] * v[0])
        if not any(cr) and sum(x * y for x, y in zip(b, v)) > 0:
            return True
    for u, v in combinations(V, 2):  # b = s u + t v in their plane
        nrm = (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])
        if not any(nrm) or _det(b, u, v) != 0:
            continue
        nn = sum(x * x for x in nrm)
        s = _det(b, v, nrm) / nn
        t = _det(u, b, nrm) / nn
        if s >= 0 and t >= 0:
            return True
    for u, v, w in combinations(V, 3):
        D = _det(u, v, w)
        if D and _det(b, v, w) / D >= 0 and _det(u, b, w) / D >= 0 and _det(u, v, b) / D >= 0:
            return True
    return False


def reference(points, normals, mu):
    """The verdict from cone memberships alone: force closure iff cone(W) holds +-e_1, +-e_2,
    +-e_3; equilibrium iff some -w_j lies in the cone of the others."""
    W = _wrenches(points, normals, mu)
    axes = [tuple(Fraction(s * (i == j)) for j in range(3)) for i in range(3) for s in (1, -1)]
    if all(_in_cone_of(a, W) for a in axes):
        return FC
    for j, w in enumerate(W):
        if _in_cone_of(tuple(-x for x in w), W[:j] + W[j + 1:]):
            return EQ
    return NO


# --- planar grasps of k contacts, drawn with their degeneracies -------------------------------------

COORD = st.integers(-6, 6).map(lambda v: v / 2)
MUS = st.sampled_from([0.0, 0.25, 0.5, 1.0])


def _perp(v):
    return [-v[1], v[0]]


@st.composite
def planar(draw, kmin=2, kmax=6):
    k = draw(st.integers(kmin, kmax))
    shape = draw(st.sampled_from(["random", "collinear", "coincident", "aimed", "parallel"]))
    if shape == "collinear":
        base, step = draw(st.tuples(COORD, COORD)), draw(st.tuples(st.integers(-2, 2), st.integers(-2, 2)))
        ts = draw(st.lists(st.integers(-3, 3), min_size=k, max_size=k))
        pts = [[base[0] + t * step[0], base[1] + t * step[1]] for t in ts]
    elif shape == "coincident":
        p = [draw(COORD), draw(COORD)]
        pts = [p if draw(st.booleans()) else [draw(COORD), draw(COORD)] for _ in range(k)]
    else:
        pts = [[draw(COORD), draw(COORD)] for _ in range(k)]
    normals = []
    for _ in range(k):
        n = draw(st.tuples(st.integers(-3, 3), st.integers(-3, 3)).filter(any))
        normals.append([float(n[0]), float(n[1])])
    mu = draw(st.one_of(MUS, st.lists(MUS, min_size=k, max_size=k)))
    if shape == "parallel":
        n = normals[0]
        normals = [n if draw(st.booleans()) else [-n[0], -n[1]] for _ in range(k)]
    if shape == "aimed":
        # with mu = 1/2, n = d - perp(d) / 2 has an edge exactly along d: contact i aims an edge
        # (or its normal, if frictionless) at contact j (marginal grasps)
        mu = draw(st.sampled_from([0.0, 0.5]))
        for i in range(k):
            j = draw(st.integers(0, k - 1))
            d = [pts[j][0] - pts[i][0], pts[j][1] - pts[i][1]]
            if any(d) and draw(st.booleans()):
                sgn = draw(st.sampled_from([1.0, -1.0]))
                normals[i] = ([d[0], d[1]] if mu == 0 else
                              [d[0] - sgn * _perp(d)[0] / 2, d[1] - sgn * _perp(d)[1] / 2])
    return np.array(pts), np.array(normals), mu


SETTINGS = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@SETTINGS
@given(planar())
def test_planar_k_agrees_with_the_reference_and_verifies(g):
    P, N, M = g
    r = closure.check(P, N, M)
    assert r.verdict == reference(P, N, M), (P.tolist(), N.tolist(), M)
    assert r.certified and closure.verify(P, N, M, r.certificate)


@pytest.mark.parametrize("family", [f for f in generators.family_names(3) if generators.FAMILIES[f].dim == 2])
def test_planar_many_equals_check_on_three_contacts(family):
    # the k-contact path against the paper's three-contact algorithm (check), degenerate
    # families included; every certificate of the k-contact path verifies (three-contact
    # families only: for k != 3, check itself is planar_many)
    P, N, M = generators.cases(family, 7, 0, 150)
    for i in range(len(P)):
        g = closure.Grasp(P[i], N[i], M[i])
        v, cert, _ = planar_many.decide(g)
        assert v == closure.check(g).verdict, (family, i)
        assert closure.verify(g, certificate=cert), (family, i)


def _drop(g, i):
    P, N, M = g
    M = np.broadcast_to(np.asarray(M, dtype=float), (len(P),))
    keep = [j for j in range(len(P)) if j != i]
    return P[keep], N[keep], M[keep]


@SETTINGS
@given(planar(kmin=3, kmax=6), st.data())
def test_removing_a_contact_never_gains_force_closure(g, data):
    i = data.draw(st.integers(0, len(g[0]) - 1))
    whole, part = closure.check(*g).verdict, closure.check(*_drop(g, i)).verdict
    if part == FC:
        assert whole == FC
    if whole == NO:  # and an equilibrium of the part is one of the whole
        assert part == NO


@SETTINGS
@given(planar(kmin=2, kmax=6), st.data())
def test_permutations_and_exact_similarities_keep_the_verdict(g, data):
    P, N, M = g
    M = np.broadcast_to(np.asarray(M, dtype=float), (len(P),)).copy()
    v = closure.check(P, N, M).verdict
    perm = data.draw(st.permutations(range(len(P))))
    assert closure.check(P[perm], N[perm], M[perm]).verdict == v
    # the 3-4-5 rotation (times 5: a similarity, exact in floats for these small dyadics),
    # a reflection, and a translation by small integers
    R = np.array([[3.0, -4.0], [4.0, 3.0]])
    if data.draw(st.booleans()):
        R = R @ np.array([[1.0, 0.0], [0.0, -1.0]])
    t = np.array([data.draw(st.integers(-5, 5)), data.draw(st.integers(-5, 5))], dtype=float)
    P2 = np.array([[R[0, 0] * x + R[0, 1] * y + t[0], R[1, 0] * x + R[1, 1] * y + t[1]] for x, y in P])
    N2 = np.array([[R[0, 0] * x + R[0, 1] * y, R[1, 0] * x + R[1, 1] * y] for x, y in N])
    r = closure.check(P2, N2, M)
    assert r.verdict == v
    assert closure.verify(P2, N2, M, r.certificate)


# --- known answers ----------------------------------------------------------------------------------

def test_antipodal_planar_pair_with_friction_is_force_closure():
    # two fingers squeezing along the line between them, strictly inside both cones
    r = closure.check([[1.0, 0.0], [-1.0, 0.0]], [[-1.0, 0.0], [1.0, 0.0]], 0.5)
    assert r.verdict == FC and closure.verify([[1.0, 0.0], [-1.0, 0.0]], [[-1.0, 0.0], [1.0, 0.0]], 0.5,
                                              r.certificate)


def test_antipodal_pair_offset_onto_the_cone_edge_is_equilibrium():
    # the second finger moved sideways by exactly mu times the distance: the segment between
    # them lies on an edge of both cones, so the squeeze is an equilibrium but no force can be
    # strictly inside both cones
    P, N = [[0.0, 0.0], [2.0, 1.0]], [[1.0, 0.0], [-1.0, 0.0]]
    r = closure.check(P, N, 0.5)
    assert r.verdict == EQ and closure.verify(P, N, 0.5, r.certificate)
    assert closure.check(P, N, 0.625).verdict == FC  # a little more friction: inside
    assert closure.check(P, N, 0.375).verdict == NO  # a little less: outside


def test_four_frictionless_fingers_on_a_cross_are_in_equilibrium():
    # the two squeezes balance, but frictionless normals all pass through the centre: no
    # torque about it is resisted
    P = [[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]]
    N = [[-1.0, 0.0], [1.0, 0.0], [0.0, -1.0], [0.0, 1.0]]
    r = closure.check(P, N, 0.0)
    assert r.verdict == EQ and closure.verify(P, N, 0.0, r.certificate)
    assert closure.check(P, N, 0.1).verdict == FC  # any friction resists the torque


def test_four_frictionless_fingers_on_a_rectangle_offset_are_force_closure():
    # pairs of opposite fingers offset from the centre lines: their normals' lines no longer meet
    # in one point, and the four normals plus their moments span the wrench space positively
    P = [[1.0, 0.5], [-1.0, -0.5], [0.5, -1.0], [-0.5, 1.0], [1.0, -0.5], [-1.0, 0.5]]
    N = [[-1.0, 0.0], [1.0, 0.0], [0.0, 1.0], [0.0, -1.0], [-1.0, 0.0], [1.0, 0.0]]
    r = closure.check(P[:4], N[:4], 0.0)
    assert r.verdict == reference(P[:4], N[:4], 0.0)
    assert closure.verify(P[:4], N[:4], 0.0, r.certificate)
    r = closure.check(P, N, 0.0)
    assert r.verdict == reference(P, N, 0.0) and closure.verify(P, N, 0.0, r.certificate)


def test_a_planar_pair_pushing_the_same_way_is_no_equilibrium():
    P, N = [[0.0, 0.0], [0.0, 1.0]], [[1.0, 0.0], [1.0, 0.0]]
    r = closure.check(P, N, 0.3)
    assert r.verdict == NO and closure.verify(P, N, 0.3, r.certificate)


# --- two contacts in 3-D ----------------------------------------------------------------------------

COORD3 = st.integers(-4, 4).map(lambda v: v / 2)


@st.composite
def pairs3(draw):
    c0 = [draw(COORD3) for _ in range(3)]
    c1 = c0 if draw(st.integers(0, 5)) == 0 else [draw(COORD3) for _ in range(3)]
    ns = [[float(draw(st.integers(-3, 3))) for _ in range(3)] for _ in range(2)]
    for n in ns:
        if not any(n):
            n[0] = 1.0
    if c1 != c0 and draw(st.booleans()):  # antipodal along the segment, or against it
        d = [b - a for a, b in zip(c0, c1)]
        s = draw(st.sampled_from([1.0, -1.0]))
        ns[0] = [s * x for x in d]
        if draw(st.booleans()):
            ns[1] = [-s * x for x in d]
    mu = draw(st.one_of(st.sampled_from([0.0, 0.5, 1.0]), st.lists(st.sampled_from([0.0, 0.5, 1.0]),
                                                                     min_size=2, max_size=2)))
    return np.array([c0, c1]), np.array(ns), mu


def _pair_reference(P, N, mu):
    """Equilibrium iff +-(c1 - c0) in K_0 and -+(c1 - c0) in K_1 (the segment in both cones)."""
    mu = np.broadcast_to(mu, (2,))

    def inside(f, n, m):
        f = [Fraction(float(x)) for x in f]
        n = [Fraction(float(x)) for x in n]
        m = Fraction(float(m))
        fn = sum(a * b for a, b in zip(f, n))
        return fn >= 0 and sum(a * a for a in n) * sum(a * a for a in f) <= (1 + m * m) * fn * fn

    d = P[1] - P[0]
    return EQ if any(inside(s * d, N[0], mu[0]) and inside(-s * d, N[1], mu[1]) for s in (1, -1)) else NO


@SETTINGS
@given(pairs3())
def test_two_contacts_in_3d_are_never_force_closure_and_certified(g):
    P, N, M = g
    r = closure.check(P, N, M)  # exact evidence always, coincident contacts included
    assert r.verdict != FC
    if P[0].tolist() != P[1].tolist():
        assert r.verdict == _pair_reference(P, N, M)
    assert closure.verify(P, N, M, r.certificate)


def test_two_contacts_in_3d_agree_with_the_three_contact_path_on_a_repeated_contact():
    # repeating contact 1 adds no wrench direction (its cone is the same convex cone), so the
    # three-contact algorithm (collinear contacts) answers the same question
    rng = np.random.default_rng(3)
    for _ in range(60):
        P = rng.integers(-3, 4, size=(2, 3)).astype(float)
        N = rng.integers(-3, 4, size=(2, 3)).astype(float)
        N[~N.any(axis=1), 0] = 1.0
        if rng.integers(2):
            N[0] = P[1] - P[0] if P[1].tolist() != P[0].tolist() else N[0]
            N[1] = -(P[1] - P[0]) + rng.integers(-1, 2, size=3) * 0.25 if rng.integers(2) else N[1]
            N[~N.any(axis=1), 0] = 1.0
        mu = float(rng.choice([0.0, 0.5, 1.0]))
        try:
            v = closure.check(P, N, mu).verdict
        except closure.ExactnessLimit:
            continue
        assert v == closure.check(P[[0, 1, 1]], N[[0, 1, 1]], mu).verdict, (P.tolist(), N.tolist(), mu)


def test_antipodal_3d_pair_is_equilibrium_never_force_closure():
    # the squeeze is an equilibrium; the torque about the line through the fingers is free
    P, N = [[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]], [[0.0, 0.0, -1.0], [0.0, 0.0, 1.0]]
    r = closure.check(P, N, 1.0)
    assert r.verdict == EQ and closure.verify(P, N, 1.0, r.certificate)
    assert r.certificate["wrench"]["force"] == ["0", "0", "0"]  # the pure torque about the line
    P2, N2 = [[0.0, 0.0, 1.0], [0.0, 0.0, 1.0]], [[0.0, 0.0, -1.0], [0.0, 1.0, 1.0]]
    r = closure.check(P2, N2, 1.0)  # coincident: the cones (45 degrees each) overlap
    assert r.verdict == EQ and closure.verify(P2, N2, 1.0, r.certificate)
    r = closure.check(P2, N2, 0.25)  # narrow cones at a common point: separated
    assert r.verdict == NO and closure.verify(P2, N2, 0.25, r.certificate)


def test_coincident_3d_pair_whose_cones_touch_along_a_rational_ray():
    # half-angles atan(1/2) and atan(1/4) sum to atan(6/7): -n_1 at exactly that angle from n_0
    # (turned about z by a 3-4-5 rotation): an equilibrium along the one common ray, which is
    # rational ((9, 12, 30): D_0 / D_1 = 2500 in pair._touching_ray); a little less friction
    # separates the cones
    P = [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]
    N = [[0.0, 0.0, 1.0], [-18.0, -24.0, -35.0]]
    r = closure.check(P, N, [0.5, 0.25])
    assert r.verdict == EQ and "radicands" not in r.certificate and closure.verify(P, N, [0.5, 0.25], r.certificate)
    assert r.certificate["internal_force"][0] == ["9", "12", "30"]
    for mu, v in (([0.5, 0.2499], NO), ([0.5, 0.2501], EQ)):
        r = closure.check(P, N, mu)
        assert r.verdict == v and closure.verify(P, N, mu, r.certificate)


def test_coincident_3d_pair_whose_cones_touch_along_an_irrational_ray():
    # rational axes and frictions make the touching ray irrational only when mu_0 mu_1 = 1 (the
    # axes at a right angle) and |n_1| / |n_0| is irrational: here sqrt(2)
    P = [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]
    N = [[0.0, 0.0, 1.0], [-1.0, -1.0, 0.0]]
    r = closure.check(P, N, [2.0, 0.5])
    assert r.verdict == EQ and "radicands" in r.certificate and closure.verify(P, N, [2.0, 0.5], r.certificate)
    for mu, v in (([2.0, 0.4999], NO), ([2.0, 0.5001], EQ)):
        r = closure.check(P, N, mu)
        assert r.verdict == v and closure.verify(P, N, mu, r.certificate)


def test_coincident_3d_pair_with_a_frictionless_ray_inside_the_other_cone():
    # the intersection is the ray itself (no interior): the force is along it
    P = [[1.0, 2.0, 3.0], [1.0, 2.0, 3.0]]
    N = [[0.0, 0.0, 1.0], [-0.25, 0.125, -1.0]]
    r = closure.check(P, N, [0.5, 0.0])
    assert r.verdict == EQ and closure.verify(P, N, [0.5, 0.0], r.certificate)
