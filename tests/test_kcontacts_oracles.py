"""The oracles on k contacts (2, 4, 5, 6): known answers with their reasons, three-contact results
unchanged through the k-contact code, and agreement with closure.check outside the tolerance bands
on the k-contact families (docs/design.md, section "Oracles and peer conventions")."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import closure
from closure import Verdict
from closure.testing.generators import FAMILIES, cases
from closure.testing.strategies import contact_grasps, extra_contacts
from oracles import hull, lp, socp

FC, EQ, NO, UNK = Verdict.FORCE_CLOSURE, Verdict.EQUILIBRIUM, Verdict.NO_EQUILIBRIUM, Verdict.UNKNOWN

ORACLES = {
    "socp": socp.check,
    "socp-cvxpy": lambda p, n, m: socp.check(p, n, m, path="cvxpy"),
    "hull-inner": hull.check,
    "hull-outer": lambda p, n, m: hull.check(p, n, m, approximation="outer"),
    "lp": lp.check,
}


def _takes_k(fn):
    try:
        fn([[0.0, 0.0], [1.0, 0.0]], [[1.0, 0.0], [-1.0, 0.0]], 0.5)
    except closure.InvalidGrasp:
        return False
    return True


#: closure.contact and closure.verify take k contacts; closure.check decides them
CORE_K = _takes_k(closure.contact.as_grasp)
CHECK_K = _takes_k(closure.check)
needs_core = pytest.mark.skipif(not CHECK_K, reason="closure.check does not decide k != 3 contacts in this tree")


@pytest.fixture(autouse=True)
def k_contacts(monkeypatch):
    """Where closure's validation still takes three contacts only, let it take any k, so the oracles'
    own k-contact code is tested (their certificates are then not asserted: verify needs the core)."""
    if not CORE_K:
        monkeypatch.setattr(closure.contact, "N_CONTACTS", None)
        orig = closure.contact._check_rows

        def rows(arr, name):
            monkeypatch.setattr(closure.contact, "N_CONTACTS", arr.shape[0] if arr.ndim == 2 else 3)
            orig(arr, name)
        monkeypatch.setattr(closure.contact, "_check_rows", rows)
    yield


def run_all(P, N, M):
    return {name: fn(P, N, M) for name, fn in ORACLES.items()}



# ---- known answers ---------------------------------------------------------------------------

ANTIPODAL_2D = ([[-1.0, 0.0], [1.0, 0.0]], [[1.0, 0.0], [-1.0, 0.0]], 0.5)
# the same pair with the second finger offset sideways by exactly mu times the length: the segment
# lies on both cones' boundaries
MARGINAL_PAIR_2D = ([[-1.0, 0.0], [1.0, 1.0]], [[1.0, 0.0], [-1.0, 0.0]], 0.5)
TWO_POINT_3D = ([[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]], [[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]], 0.5)
CROSS_FRICTIONLESS_2D = ([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]],
                         [[-1.0, 0.0], [1.0, 0.0], [0.0, -1.0], [0.0, 1.0]], 0.0)
# a regular tetrahedron's vertices, each finger pushing to the centre: friction closes it
TETRA = np.array([[1.0, 1.0, 1.0], [1.0, -1.0, -1.0], [-1.0, 1.0, -1.0], [-1.0, -1.0, 1.0]])
TETRA_3D = (TETRA, -TETRA, 0.5)


def polygon(k, mu):
    a = 2 * np.pi * np.arange(k) / k
    P = np.c_[np.cos(a), np.sin(a)]
    return P, -P, mu


def _verify(g, r):
    if r.certified and CORE_K:
        assert closure.verify(*g, r.certificate), r.method


def test_antipodal_planar_pair_is_force_closure():
    # both forces along the segment, strictly inside both cones; in the plane the two cones' four
    # edges positively span the three wrench dimensions
    for name, r in run_all(*ANTIPODAL_2D).items():
        assert r.verdict == FC, (name, r.reason)
        _verify(ANTIPODAL_2D, r)


def test_marginal_pair_is_never_decided_wrongly():
    # exactly on the cone boundaries: an equilibrium; float oracles see a margin of 0 within their band
    for name, r in run_all(*MARGINAL_PAIR_2D).items():
        assert r.verdict in (UNK, EQ), (name, r.verdict, r.reason)


def test_two_point_contacts_in_3d_are_never_force_closure():
    # the rotation about the line through the two contacts is free: the wrenches span 5 of 6 dimensions
    for name, r in run_all(*TWO_POINT_3D).items():
        assert r.verdict != FC, name
        assert r.verdict == UNK, (name, r.verdict)  # an interior squeeze exists: not NO_EQUILIBRIUM either
        assert "span" in r.reason or "flat" in r.reason, (name, r.reason)
    rng = np.random.default_rng(3)
    for _ in range(30):
        P, N = rng.normal(size=(2, 3)), rng.normal(size=(2, 3))
        for name, r in run_all(P, N, 1.0).items():
            assert r.verdict != FC, (name, P.tolist(), N.tolist())


def test_four_frictionless_fingers_on_a_cross_are_an_equilibrium():
    # every normal passes through the centre: forces balance, no torque can be resisted; the
    # wrenches span 2 of 3 dimensions, so no float method may claim force closure or no equilibrium
    for name, r in run_all(*CROSS_FRICTIONLESS_2D).items():
        assert r.verdict in (UNK, EQ), (name, r.verdict)
        assert r.verdict != FC and r.verdict != NO


def test_tetrahedral_four_finger_grasp_is_force_closure():
    for name, r in run_all(*TETRA_3D).items():
        assert r.verdict == FC, (name, r.reason)
        _verify(TETRA_3D, r)


@pytest.mark.parametrize("k", [2, 4, 5, 6, 16])
def test_regular_polygon_grasps(k):
    # k fingers on a regular polygon pushing to the centre: with friction force closure; frictionless,
    # every line of action meets the centre: an equilibrium (UNKNOWN to float methods)
    g = polygon(k, 0.5)
    for name, r in run_all(*g).items():
        assert r.verdict == FC, (name, k)
        _verify(g, r)
    for name, r in run_all(*polygon(k, 0.0)).items():
        assert r.verdict == UNK, (name, k, r.verdict)


def test_frictionless_pinwheel_is_force_closure_in_the_plane():
    # four fingers on a square's sides, off-centre: wrenches (-1, 0, 1/2), (1, 0, 1/2), (0, -1, -1/2),
    # (0, 1, -1/2) sum to zero and span R^3, so they positively span it (four frictionless fingers
    # suffice in the plane); a fifth finger cannot lose it
    P = [[1.0, 0.5], [-1.0, -0.5], [0.5, 1.0], [-0.5, -1.0]]
    N = [[-1.0, 0.0], [1.0, 0.0], [0.0, -1.0], [0.0, 1.0]]
    for name, r in run_all(P, N, 0.0).items():
        assert r.verdict == FC, (name, r.reason)
        _verify((P, N, 0.0), r)
    for name, r in run_all(P + [[1.0, 0.0]], N + [[-1.0, 0.0]], 0.0).items():
        assert r.verdict == FC, (name, r.reason)
    # three of them alone: no balance of the forces along y
    for name, r in run_all(P[:3], N[:3], 0.0).items():
        assert r.verdict == NO, (name, r.reason)


def test_k_contact_results_record_their_settings_and_validate():
    P, N, M = polygon(5, 0.5)
    r = socp.check(P, N, M)
    assert r.settings["band"] == socp.BAND and r.settings["clarabel"] == socp.SETTINGS
    assert r.details["status"] == "Solved" and r.details["wrench_space"] == 3
    h = hull.check(P, N, M)
    assert h.details["wrenches"] == 10 and h.settings["edges"] == 2
    h3 = hull.check(*TETRA_3D)
    assert h3.details["wrenches"] == 32 and h3.settings["edges"] == 8
    for fn in ORACLES.values():
        with pytest.raises(closure.InvalidGrasp):
            fn([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [3.0, 0.0]], [[1.0, 0.0]] * 3 + [[0.0, 0.0]], 0.5)
        with pytest.raises(closure.InvalidGrasp):
            fn(P, N, [0.5, 0.5])  # two friction coefficients for five contacts


def test_cvxpy_models_are_kept_per_contact_count():
    socp.clear_cache()
    socp.check(*polygon(4, 0.5), path="cvxpy")
    socp.check(*polygon(5, 0.5), path="cvxpy")
    socp.check(*polygon(4, 0.5), path="cvxpy")
    assert sorted(len(key[1]) for key in socp._CVXPY_CACHE) == [4, 5]
    socp.clear_cache()


# ---- agreement with closure.check on the k-contact families -------------------------------------

K_FAMILIES = [n for n, f in FAMILIES.items() if f.contacts != 3 and not n.startswith("mesh")]


def implied(name, verdict, dim):
    """The true verdicts an oracle's answer allows (tests/test_oracles.py's rule)."""
    if verdict == UNK:
        return {FC, EQ, NO}
    if name.startswith("socp") or dim == 2:
        return {verdict}
    if name in ("hull-inner", "lp"):
        return {FC} if verdict == FC else {FC, EQ, NO}
    return {NO} if verdict == NO else {FC, EQ, NO}  # hull-outer


@needs_core
@pytest.mark.parametrize("family", K_FAMILIES)
def test_oracles_agree_with_check_on_k_contact_families(family):
    P, N, M = cases(family, 21, 0, 8)
    dim = FAMILIES[family].dim
    for i in range(len(P)):
        try:
            true = closure.check(P[i], N[i], M[i]).verdict
        except closure.ExactnessLimit:
            continue
        for name, fn in ORACLES.items():
            r = fn(P[i], N[i], M[i])
            assert true in implied(name, r.verdict, dim), (family, i, name, true, r.verdict)
            if r.certified:
                assert closure.verify(P[i], N[i], M[i], r.certificate), (family, i, name)


# ---- planar grasps of any k against an exact reference (Fractions), and 3-D cross-consistency ----

def _dot(a, b):
    return sum((x * y for x, y in zip(a, b)), Fraction(0))


def _basis(vectors):
    """Indices of a maximal linearly independent subset (exact Gaussian elimination)."""
    rows, chosen = [], []
    for i, v in enumerate(vectors):
        w = list(v)
        for r, p in rows:
            if w[p]:
                f = w[p] / r[p]
                w = [a - f * b for a, b in zip(w, r)]
        nz = next((j for j, x in enumerate(w) if x), None)
        if nz is not None:
            rows.append((w, nz))
            chosen.append(i)
    return chosen


def _coordinates(vectors, basis):
    """Each vector's coordinates in the basis vectors[basis] (they span every vector), exactly."""
    B = [vectors[i] for i in basis]
    r = len(B)
    gram = [[_dot(B[a], B[b]) for b in range(r)] for a in range(r)]
    out = []
    for v in vectors:
        rhs = [_dot(B[a], v) for a in range(r)]
        A = [row[:] + [x] for row, x in zip(gram, rhs)]
        for c in range(r):  # Gauss-Jordan on the (nonsingular) Gram matrix
            p = next(i for i in range(c, r) if A[i][c])
            A[c], A[p] = A[p], A[c]
            A[c] = [x / A[c][c] for x in A[c]]
            for i in range(r):
                if i != c and A[i][c]:
                    A[i] = [x - A[i][c] * y for x, y in zip(A[i], A[c])]
        out.append([A[i][r] for i in range(r)])
    return out


def exact_verdict(vectors):
    """FC, EQ or NO of a finite set of wrenches (the cone they generate): FC iff it is the whole
    space; NO iff some w has w . g > 0 for every g (Gordan); else EQ. In the span's coordinates
    (rank r) the dual cone {w : w . g >= 0} is pointed; its extreme rays are orthogonal to r - 1
    independent g's, so checking those candidates decides everything."""
    basis = _basis(vectors)
    r, full = len(basis), len(vectors[0])
    X = _coordinates(vectors, basis)
    if r == 1:
        cands = [[Fraction(1)], [Fraction(-1)]]
    elif r == 2:
        cands = [[s * -x[1], s * x[0]] for x in X for s in (1, -1)]
    else:
        cands = []
        for a in range(len(X)):
            for b in range(a + 1, len(X)):
                u, v = X[a], X[b]
                c = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]
                if any(c):
                    cands += [c, [-x for x in c]]
    rays = [w for w in cands if all(_dot(w, x) >= 0 for x in X)]
    if not rays and r == full:
        return FC
    if not rays:  # rank-deficient with the span positively spanned: an equilibrium
        return EQ
    w = [sum((ray[j] for ray in rays), Fraction(0)) for j in range(r)]
    return NO if all(_dot(w, x) > 0 for x in X) else EQ


def planar_wrenches(P, N, M):
    out = []
    for p, n, m in zip(P, N, M):
        p, n, m = [Fraction(float(x)) for x in p], [Fraction(float(x)) for x in n], Fraction(float(m))
        t = [-n[1], n[0]]
        edges = [n] if m == 0 else [[n[0] + m * t[0], n[1] + m * t[1]], [n[0] - m * t[0], n[1] - m * t[1]]]
        out += [[e[0], e[1], p[0] * e[1] - p[1] * e[0]] for e in edges]
    return out


def test_exact_reference_on_the_known_planar_grasps():
    assert exact_verdict(planar_wrenches(*np.broadcast_arrays(*ANTIPODAL_2D[:2]), [0.5, 0.5])) == FC
    assert exact_verdict(planar_wrenches(*MARGINAL_PAIR_2D[:2], [0.5, 0.5])) == EQ
    assert exact_verdict(planar_wrenches(*CROSS_FRICTIONLESS_2D[:2], [0.0] * 4)) == EQ
    P, N = [[0.0, 0.0], [1.0, 0.0]], [[0.0, 1.0], [0.0, 1.0]]
    assert exact_verdict(planar_wrenches(P, N, [0.25, 0.25])) == NO  # both pushing up


PLANAR_K = [n for n, f in FAMILIES.items() if f.contacts != 3 and f.dim == 2]


@pytest.mark.parametrize("family", PLANAR_K)
def test_planar_oracles_are_exact_outside_their_bands(family):
    P, N, M = cases(family, 31, 0, 10)
    for i in range(len(P)):
        true = exact_verdict(planar_wrenches(P[i], N[i], M[i]))
        if CHECK_K:
            assert closure.check(P[i], N[i], M[i]).verdict == true, (family, i)
        for name, fn in ORACLES.items():
            r = fn(P[i], N[i], M[i])
            assert r.verdict in (true, UNK), (family, i, name, true, r.verdict)
            if r.certified:
                assert r.verdict == true and closure.verify(P[i], N[i], M[i], r.certificate), (family, i, name)


SPATIAL_K = [n for n, f in FAMILIES.items() if f.contacts != 3 and f.dim == 3 and not n.startswith("mesh")]


@pytest.mark.parametrize("family", SPATIAL_K)
def test_spatial_oracles_are_consistent_with_each_other(family):
    # what each approximation proves must hold of the exact-cone answer: an inscribed pyramid's force
    # closure is force closure, a circumscribed one's NO_EQUILIBRIUM is no equilibrium
    P, N, M = cases(family, 32, 0, 8)
    for i in range(len(P)):
        got = run_all(P[i], N[i], M[i])
        allowed = {FC, EQ, NO}
        for name, r in got.items():
            allowed &= implied(name, r.verdict, 3)
            if r.certified:
                assert closure.verify(P[i], N[i], M[i], r.certificate), (family, i, name)
        assert allowed, (family, i, {n: r.verdict.name for n, r in got.items()})
        if family.startswith("antipodal") or family.endswith("-k2"):
            assert all(r.verdict != FC for r in got.values())  # two contacts in 3-D: never


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(contact_grasps(contacts=(2, 3, 4, 5)).flatmap(lambda g: st.tuples(st.just(g), extra_contacts(g, 1))))
def test_adding_a_contact_never_loses_force_closure(pair):
    # G(K) only grows with a contact: an oracle's FORCE_CLOSURE stays (or drops into its band), and
    # its NO_EQUILIBRIUM of the larger grasp rules out equilibrium of the smaller one
    small, big = pair
    for name in ("socp", "lp", "hull-inner", "hull-outer"):
        a, b = ORACLES[name](*small), ORACLES[name](*big)
        if a.verdict == FC:
            assert b.verdict in (FC, UNK), (name, a.verdict, b.verdict)
        if b.verdict == NO:
            assert a.verdict in (NO, UNK), (name, a.verdict, b.verdict)
    if small[0].shape[1] == 2:
        a, b = exact_verdict(planar_wrenches(*small)), exact_verdict(planar_wrenches(*big))
        rank = {NO: 0, EQ: 1, FC: 2}
        assert rank[b] >= rank[a]
