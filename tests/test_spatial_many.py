"""3-D grasps with k >= 4 contacts (closure.core.spatial_many): known answers, certificates, properties.

Every certificate is checked by `certified` below: by `closure.verify`, and by a Fraction-only
check of the k-contact rules (docs/design.md, section "3-D grasps with four or more contacts")
written here with no code from closure.core, which must agree with it.
"""

from __future__ import annotations

import json
import math
from fractions import Fraction
from itertools import combinations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from closure.contact import Grasp
from closure.core import spatial_many
from closure.core.decide import decide as decide3
from closure.errors import ExactnessLimit
from closure.verdict import Verdict

FC, EQ, NO = Verdict.FORCE_CLOSURE, Verdict.EQUILIBRIUM, Verdict.NO_EQUILIBRIUM


def kgrasp(points, normals, mu):
    """A validated closure.Grasp of k contacts (mu one number or k)."""
    M = np.broadcast_to(np.array(mu, dtype=float), (len(points),)).copy()
    return Grasp(np.array(points, dtype=float), np.array(normals, dtype=float), M)


# ---- an exact, independent check of k-row certificates ------------------------------------------

def _num(s):
    return Fraction(s)


def _cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def _dot(a, b):
    return sum(x * y for x, y in zip(a, b))


def _in_cone(f, n, mu, strict):
    fn = _dot(f, n)
    q = _dot(n, n) * _dot(f, f) - (1 + mu * mu) * fn * fn
    if strict:
        if mu == 0:
            return fn > 0 and not any(_cross(f, n))
        return fn > 0 and q < 0
    return fn >= 0 and q <= 0


def _in_dual(h, n, mu, strict):
    hn = _dot(h, n)
    q = mu * mu * _dot(n, n) * _dot(h, h) - (1 + mu * mu) * hn * hn
    return (hn > 0 and q < 0) if strict else (hn >= 0 and q <= 0)


def _rank(rows):
    A = [list(r) for r in rows]
    rank = 0
    for col in range(6):
        piv = next((i for i in range(rank, len(A)) if A[i][col] != 0), None)
        if piv is None:
            continue
        A[rank], A[piv] = A[piv], A[rank]
        for i in range(rank + 1, len(A)):
            fac = A[i][col] / A[rank][col]
            A[i] = [a - fac * b for a, b in zip(A[i], A[rank])]
        rank += 1
    return rank


def own_check(g, cert) -> bool:
    """The k-contact rules, in Fractions. Algebraic rows (a subset's certificate with radicands)
    are checked by closure.verify on that three-contact subset, the other rows must be zero."""
    c = [[Fraction(float(x)) for x in r] for r in g.points]
    n = [[Fraction(float(x)) for x in r] for r in g.normals]
    mu = [Fraction(float(m)) for m in g.mu]
    k = len(c)
    v = cert["verdict"]
    assert set(cert) <= {"format", "verdict", "dimension", "internal_force", "wrench", "radicands"}
    assert cert["format"] == "closure-certificate/1" and cert["dimension"] == 3
    if "radicands" in cert:  # a subset's algebraic force (at most three nonzero rows)
        import closure

        rows = cert["internal_force"]
        S = [i for i, r in enumerate(rows) if r != ["0", "0", "0"]]
        S = sorted(S + [i for i in range(k) if i not in S][:3 - len(S)])
        if len(S) != 3 or any(r != ["0", "0", "0"] for i, r in enumerate(rows) if i not in S):
            return False
        if not closure.verify(g.points[S], g.normals[S], g.mu[S], dict(cert, internal_force=[rows[i] for i in S])):
            return False
        if "wrench" not in cert:
            return True
        cert = {key: val for key, val in cert.items() if key not in ("internal_force", "radicands")}
        v = "WEAK"  # the wrench alone, checked at all k contacts below
    forces = None
    if "internal_force" in cert:
        forces = [[_num(x) for x in r] for r in cert["internal_force"]]
        if len(forces) != k:
            return False
        for j in range(3):
            if sum(f[j] for f in forces):
                return False
        m = [_cross(ci, fi) for ci, fi in zip(c, forces)]
        for j in range(3):
            if sum(x[j] for x in m):
                return False
        if not any(x for f in forces for x in f):
            return False
    if v == "FORCE_CLOSURE":
        if "wrench" in cert or forces is None:
            return False
        S = [i for i, f in enumerate(forces) if any(f)]
        if not all(_in_cone(forces[i], n[i], mu[i], True) for i in S):
            return False
        rows = []
        for i in S:
            basis = [n[i]] if mu[i] == 0 else [[Fraction(int(a == b)) for b in range(3)] for a in range(3)]
            rows += [list(f) + _cross(c[i], f) for f in basis]
        return _rank(rows) == 6
    w = cert.get("wrench")
    if w is None:
        return False
    wf = [_num(x) for x in w["force"]]
    wt = [_num(x) for x in w["torque"]]
    if not any(wf + wt):
        return False
    strict = v == "NO_EQUILIBRIUM"
    for i in range(k):
        gi = [a + b for a, b in zip(wf, _cross(wt, c[i]))]
        if not _in_dual([-a for a in gi], n[i], mu[i], strict):
            return False
    if v == "EQUILIBRIUM":
        return forces is not None and all(_in_cone(f, n[i], mu[i], False) for i, f in enumerate(forces))
    return forces is None  # NO_EQUILIBRIUM, or WEAK: the wrench of an algebraic equilibrium


def certified(g, cert) -> bool:
    """closure.verify's answer, which the independent check above must share."""
    import closure

    ok = closure.verify(g, certificate=cert)
    assert own_check(g, cert) == ok
    return ok


def run(points, normals, mu):
    g = kgrasp(points, normals, mu)
    v, cert, details = spatial_many.decide(g)
    assert cert["verdict"] == v.name
    assert certified(g, cert), (v, details, cert)
    return v, details


# ---- known answers --------------------------------------------------------------------------

#: a regular tetrahedron's vertices; its face centres are minus the vertices over 3
TETRA = np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]], dtype=float)
FACES = -TETRA  # face centres times 3: the centre of the face opposite vertex i is -v_i / 3
INWARD = TETRA  # the inward normal at that face points back to the vertex: +v_i


def test_tetrahedron_with_friction_is_force_closure():
    # Four fingers at the face centres pushing inward: the unit forces n_i sum to zero (the
    # face normals of a regular tetrahedron do) and their lines meet at the centre, so they are
    # an internal force strictly inside every cone; with friction G has rank 6. With mu = 1/2
    # each triple is in force closure by itself (the planes through three face centres cut the
    # cones: the normals leave them at asin(1/3) = 19.5 deg < atan(1/2)).
    v, d = run(FACES, INWARD, 0.5)
    assert v is FC


def test_tetrahedron_with_little_friction_needs_all_four():
    # mu = 1/4 < tan(19.5 deg) = 0.354: every triple's plane misses the cones (no triple is
    # even in equilibrium), yet the four unit normals are still an internal force strictly
    # inside every cone: force closure only from all four contacts.
    for t in combinations(range(4), 3):
        idx = list(t)
        assert decide3(Grasp(FACES[idx], INWARD[idx], 0.25), certify=False)[0] is NO
    v, d = run(FACES, INWARD, 0.25)
    assert v is FC
    assert d["path"].startswith("primal")


def test_tetrahedron_frictionless_is_equilibrium():
    # Frictionless: each cone is its normal ray, so G on the cones' span has rank <= 4 < 6
    # (no torque is resisted about any axis): never force closure. The equal normal forces
    # still balance (they sum to zero through the centre): EQUILIBRIUM, with a pure torque
    # about the centre as the weakly separating wrench (every g_i is orthogonal to n_i).
    v, d = run(FACES, INWARD, 0.0)
    assert v is EQ


def test_four_frictionless_coplanar_on_a_cross_is_equilibrium():
    # Four frictionless fingers in the plane z = 0 pushing to the centre: opposite pairs
    # balance, but no force leaves the plane (rank 3): equilibrium, not force closure.
    P = [[1, 0, 0], [-1, 0, 0], [0, 2, 0], [0, -2, 0]]
    N = [[-1, 0, 0], [1, 0, 0], [0, -1, 0], [0, 1, 0]]
    assert run(P, N, 0.0)[0] is EQ


def test_four_frictionless_coplanar_one_way_is_no_equilibrium():
    # All four normals have a positive x component: no balance at all.
    P = [[1, 0, 0], [-1, 0, 0], [0, 2, 0], [0, -2, 0]]
    N = [[1, 1, 0], [1, 0, 0], [2, -1, 0], [1, 1, 0]]
    assert run(P, N, 0.0)[0] is NO


def test_force_closure_triple_plus_a_finger():
    # A triple in force closure keeps it with any fourth finger (G(K) only grows); the
    # triple's certificate, with a zero force at the fourth finger, proves the whole grasp.
    P = [[1, 0, 0], [-0.5, 1, 0], [-0.5, -1, 0]]
    N = [[-1, 0, 0], [0.5, -1, 0], [0.5, 1, 0]]
    sub = Grasp(P, N, 0.5)
    v3, cert3, _ = decide3(sub)
    assert v3 is FC
    for extra, nx in (([0, 0, 3], [0, 0, 1]), ([5, 5, 5], [1, 1, 1])):  # pushing outward even
        g = kgrasp(P + [extra], N + [nx], 0.5)
        assert spatial_many.decide(g)[0] is FC
        ext = spatial_many._extend(cert3, (0, 1, 2), 4)
        assert ext["internal_force"][3] == ["0", "0", "0"]
        assert certified(g, ext)


def test_marginal_triple_plus_a_copy_of_a_finger():
    # An exactly marginal three-contact squeeze (the generator family marginal-3d: the cone's
    # edge lies along the segment between two contacts) plus a copy of one of its contacts:
    # a repeated contact adds nothing to G(K), so the verdict is the triple's, EQUILIBRIUM.
    from closure.testing.generators import case

    for i in range(6):
        P, N, M = case("marginal-3d", 5, i)
        v3 = decide3(Grasp(P, N, M), certify=False)[0]
        j = i % 3
        v, d = run(np.vstack([P, P[j:j + 1]]), np.vstack([N, N[j:j + 1]]), np.r_[M, M[j]])
        assert v is v3


def test_all_normals_parallel_one_way_is_no_equilibrium():
    # Every admissible force has a positive component along the common normal: no balance.
    P = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 1]]
    N = [[0, 0, 1], [0, 0, 2], [0, 0, 1], [0, 0, 3], [0, 0, 1]]
    assert run(P, N, 0.5)[0] is NO


def test_all_normals_parallel_frictionless_squeezes_are_equilibrium():
    # Vertical frictionless fingers pressing on a plate from both sides along two vertical
    # lines: the squeezes balance, but every force is vertical (rank 3): EQUILIBRIUM.
    P = [[0, 0, 0], [0, 0, 1], [1, 0, 0], [1, 0, 1]]
    N = [[0, 0, 1], [0, 0, -1], [0, 0, 1], [0, 0, -1]]
    assert run(P, N, 0.0)[0] is EQ


def test_sphere_grasp_with_friction_is_force_closure():
    # Six fingers at the ends of the axes, pushing to the centre, with friction: the unit
    # normals balance through the centre, strictly inside every cone; rank 6.
    P = [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]]
    assert run(P, [[-a for a in p] for p in P], 0.25)[0] is FC


def test_fewer_than_four_contacts_are_refused():
    # three contacts are the paper's algorithm (closure.core.decide)
    with pytest.raises(ValueError):
        spatial_many.decide(kgrasp(FACES[:3], INWARD[:3], 0.5))


# ---- properties -----------------------------------------------------------------------------

COORD = st.integers(-4, 4).map(float)
NORMAL = st.lists(st.integers(-3, 3), min_size=3, max_size=3).filter(any).map(lambda v: [float(x) for x in v])
MU = st.sampled_from([0.0, 0.25, 0.5, 1.0])


@st.composite
def contacts(draw, k):
    P = draw(st.lists(st.lists(COORD, min_size=3, max_size=3), min_size=k, max_size=k))
    N = draw(st.lists(NORMAL, min_size=k, max_size=k))
    M = draw(st.one_of(MU.map(lambda m: [m] * k), st.lists(MU, min_size=k, max_size=k)))
    return np.array(P), np.array(N), np.array(M)


def decide_or_none(P, N, M):
    """The verdict, None where the decision reaches ExactnessLimit (counted by the caller)."""
    try:
        return run(P, N, M)[0]
    except ExactnessLimit:
        return None


SETTINGS = settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@SETTINGS
@given(st.integers(4, 5).flatmap(contacts), contacts(1))
def test_adding_a_contact_never_loses_force_closure(g, extra):
    P, N, M = g
    v = decide_or_none(P, N, M)
    w = decide_or_none(np.vstack([P, extra[0]]), np.vstack([N, extra[1]]), np.r_[M, extra[2]])
    if v is FC:
        assert w in (FC, None)
    if w is not None and w is not FC:
        assert v is not FC


@SETTINGS
@given(contacts(4))
def test_a_force_closure_triple_gives_force_closure(g):
    P, N, M = g
    triple = decide3(Grasp(P[:3], N[:3], M[:3]), certify=False)[0]
    v = decide_or_none(P, N, M)
    if triple is FC:
        assert v is FC


@SETTINGS
@given(st.integers(4, 6).flatmap(contacts), st.randoms(use_true_random=False))
def test_permutation_invariance(g, rnd):
    P, N, M = g
    order = list(range(len(P)))
    rnd.shuffle(order)
    v = decide_or_none(P, N, M)
    w = decide_or_none(P[order], N[order], M[order])
    if v is not None and w is not None:
        assert v is w


def _rotation(q):
    """s R for the quaternion q = (w, x, y, z), s = |q|^2: an integer matrix."""
    w, x, y, z = q
    return np.array([[w * w + x * x - y * y - z * z, 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), w * w - x * x + y * y - z * z, 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), w * w - x * x - y * y + z * z]], dtype=float)


#: quaternions of norm 9 (rotations with denominator 9: the Pythagorean quadruples 1^2 + 4^2 + 8^2 = 9^2, ...)
QUATERNIONS = [(1, 2, 2, 0), (2, 1, 0, 2), (0, 1, 2, 2), (2, 2, 1, 0), (1, 0, 2, 2)]


@SETTINGS
@given(st.integers(4, 6).flatmap(contacts), st.sampled_from(QUATERNIONS),
       st.lists(st.integers(-5, 5), min_size=3, max_size=3))
def test_exact_rigid_motions(g, q, shift):
    # points 9 c, rotated to (9R) c + t (integers: exact), normals (9R) n (a positive multiple
    # of R n, exact): the same grasp moved rigidly
    P, N, M = g
    R9 = _rotation(q)
    assert np.array_equal(R9 @ R9.T, 81 * np.eye(3))
    P9 = 9 * P
    P2 = np.array([[sum(R9[a, b] * p[b] for b in range(3)) + shift[a] for a in range(3)] for p in P])
    N2 = np.array([[sum(R9[a, b] * n[b] for b in range(3)) for a in range(3)] for n in N])
    v = decide_or_none(P9, N, M)
    w = decide_or_none(P2, N2, M)
    if v is not None and w is not None:
        assert v is w


# ---- agreement with an exact-cone SOCP ----------------------------------------------------------

def _reference_margin(P, N, M):
    """The margin of an SOCP written independently (cvxpy, moments about the origin, normals
    scaled to unit length): max t with G f = 0, sum n.f = 1, |f_i - (f_i.n)n| <= mu (f_i.n) - t."""
    import cvxpy as cp

    k = len(P)
    f = cp.Variable((k, 3))
    t = cp.Variable()
    U = N / np.linalg.norm(N, axis=1)[:, None]
    cons = [cp.sum(f, axis=0) == 0, t <= 1,
            sum(cp.hstack([P[i, 1] * f[i, 2] - P[i, 2] * f[i, 1], P[i, 2] * f[i, 0] - P[i, 0] * f[i, 2],
                           P[i, 0] * f[i, 1] - P[i, 1] * f[i, 0]]) for i in range(k)) == 0,
            sum(U[i] @ f[i] for i in range(k)) == 1]
    for i in range(k):
        fn = U[i] @ f[i]
        tang = f[i] - fn * U[i]
        if M[i] == 0:
            cons += [tang == 0, fn >= t]
        else:
            cons.append(cp.norm(tang) <= M[i] * fn - t)
    prob = cp.Problem(cp.Maximize(t), cons)
    prob.solve(solver=cp.CLARABEL)
    if prob.status == "infeasible":
        return -math.inf
    return float(t.value) if prob.status == "optimal" else None


def _socp(P, N, M):
    from oracles import socp

    try:
        r = socp.check(P, N, M)
    except Exception:  # a three-contact oracle refuses k rows
        return None
    return None if r.verdict is Verdict.UNKNOWN else r.verdict


def _oracle_takes_k() -> bool:
    # the tetrahedron with mu = 1/4 is in force closure through all four contacts only: an
    # oracle reading three of them would say otherwise
    return _socp(FACES, INWARD, np.full(4, 0.25)) is FC


def _oracle(P, N, M):
    """oracles.socp's verdict where it takes k contacts (None before it does, or UNKNOWN)."""
    return _socp(P, N, M) if ORACLE_K else None


ORACLE_K = _oracle_takes_k()


@pytest.mark.parametrize("k", [4, 5, 6])
def test_agrees_with_socp_outside_its_band(k):
    rng = np.random.default_rng(100 + k)
    decided = 0
    for _ in range(25):
        P = rng.standard_normal((k, 3))
        N = -P + 0.9 * rng.standard_normal((k, 3))
        M = rng.uniform(0.1, 1.0, k)
        v, _ = run(P, N, M)
        o = _oracle(P, N, M)
        assert o in (None, v)
        t = _reference_margin(P, N, M)
        if t is None or abs(t) <= 1e-6:
            continue
        decided += 1
        assert v is (FC if t > 0 else NO), (t, v)
    assert decided >= 20


#: the tetrahedron's normals tilted (still force closure at mu = 1/4, from all four contacts
#: only): the normals' lines no longer meet, so no internal force lies along them
TILT = np.array([[0.125, 0, 0], [0, 0.125, 0], [0, 0, 0.125], [0.125, 0.125, 0]])


def test_solver_failure_is_an_exactness_limit_never_a_guess(monkeypatch):
    # With every solve failing, the tilted tetrahedron with mu = 1/4 (no antipodal pair, no
    # internal force along the normals) has no certificate the exact constructions reach:
    # ExactnessLimit naming the (unknown) margin bracket and the statuses.
    def failing(X, F, settings):
        return "NumericalError", None, None, None

    assert run(FACES, INWARD + TILT, 0.25)[0] is FC
    monkeypatch.setattr(spatial_many, "_solve", failing)
    with pytest.raises(ExactnessLimit, match=r"margin t lies in \[None, None\].*NumericalError"):
        spatial_many.decide(kgrasp(FACES, INWARD + TILT, 0.25))


def test_normal_forces_solved_exactly_need_no_solver(monkeypatch):
    # the regular tetrahedron's f_i = n_i is internal and on every cone's axis: found exactly
    def failing(X, F, settings):
        return "NumericalError", None, None, None

    monkeypatch.setattr(spatial_many, "_solve", failing)
    v, d = run(FACES, INWARD, 0.25)
    assert v is FC and d["path"] == "normal"


@pytest.mark.parametrize("mu", [1e-20, 1e-40, 1e-300, 5e-324])
def test_tiny_friction_tetrahedron_is_force_closure(mu):
    # the margin is below every solve's resolution (t is noise around 0): the rounded primal
    # is tried whatever the sign of t, and f_i = n_i is exact
    assert run(FACES, INWARD, mu)[0] is FC


@pytest.mark.parametrize("mu", [1e6, 1e15, 1e300, 1.7e308])
def test_huge_friction_keeps_a_force_closure(mu):
    # force closure at mu = 1e6 (margin 0.22) stays one at every larger mu; the solver sees
    # mu clamped to MU_SOLVER (Clarabel fails on every setting from about 1e15 unclamped)
    P = [[-4.0, -1.0, -4.0], [-2.0, 0.0, 0.0], [-4.0, -3.0, -3.0], [0.0, 2.0, 0.0]]
    N = [[3.0, -1.0, 3.0], [2.0, 3.0, 0.0], [0.0, 1.0, -3.0], [3.0, -1.0, 3.0]]
    assert run(P, N, [mu, mu, 0.0, 0.0])[0] is FC


def test_statuses_are_a_closed_set():
    import clarabel

    names = {n for n in dir(clarabel.SolverStatus) if not n.startswith("_")}
    assert set(spatial_many.STATUSES) >= names - {"name", "value"}
    for P, N, mu in ((FACES, INWARD, 0.5), (FACES, INWARD, 0.0)):
        _, _, d = spatial_many.decide(kgrasp(P, N, mu))
        json.dumps(d, allow_nan=False)  # details are JSON-ready
        for rec in d["solves"]:
            assert rec["outcome"] == spatial_many.STATUSES.get(rec["status"], "failed")


@pytest.mark.parametrize("family", ["random-3d", "marginal-3d", "near-marginal-3d", "frictionless-3d", "huge-3d"])
def test_three_contacts_through_the_k_path_agree_with_the_paper(family):
    # With the subsets left out (for three contacts the subset is the paper's algorithm), the
    # margin problem, its exact rounding, the central path and the equilibrium constructions
    # must give the verdict of closure.core.decide on three-contact grasps, certified, or
    # ExactnessLimit on an equilibrium they do not reach (never a wrong verdict).
    from closure.testing.generators import case

    limits = 0
    for i in range(12):
        P, N, M = case(family, 3, i)
        g = Grasp(P, N, M)
        ref = decide3(g, certify=False)[0]
        try:
            v, cert, _ = spatial_many._decide(g, subsets=False)
        except ExactnessLimit:
            assert ref is EQ
            limits += 1
            continue
        assert v is ref
        assert certified(g, cert)
    assert limits <= 1


def _hex(rows):
    return [[float.fromhex(x) for x in r] for r in rows]


#: two near-marginal triples (the generator family near-marginal-3d: marginal squeezes moved by a
#: few ulps) with a fourth finger: margins of 1e-17 and -7e-10 relative to the solver's scale,
#: below what the float solves resolve
NEAR_MARGINAL = [
    (_hex([["0x1.4000000000001p+0", "-0x1.a000000000000p+1", "0x1.8000000000003p+0"],
           ["0x1.4ffffffffffffp+2", "-0x1.a000000000003p+1", "0x1.8000000000000p+0"],
           ["-0x1.0000000000002p-1", "-0x1.9fffffffffffdp+1", "-0x1.0000000000000p+0"],
           ["0x1.8000000000000p+1", "0x1.e000000000000p+1", "-0x1.8000000000000p+1"]]),
     _hex([["0x1.0000000000002p+2", "0x1.0000000000000p+2", "0x1.7fffffffffffdp+1"],
           ["-0x1.0000000000002p+2", "0x1.fffffffffffffp+1", "-0x1.7fffffffffffep+1"],
           ["-0x1.7ffffffffffffp+1", "-0x1.ffffffffffffdp+0", "-0x1.0000000000001p+0"],
           ["-0x1.0000000000000p+0", "0x1.8000000000000p+1", "-0x1.0000000000000p+1"]]),
     [1.25, 1.25, 0.25, 0.25], FC),
    (_hex([["-0x1.5ffffffffffffp+1", "0x1.c000000000003p+0", "-0x1.7fffffffffffep+1"],
           ["-0x1.5ffffffffffffp+1", "-0x1.9000000000002p+2", "-0x1.7ffffffffffffp+1"],
           ["-0x1.ffffffffffffep+0", "0x1.2000000000003p+2", "-0x1.7fffffffffffdp+1"],
           ["-0x1.2000000000000p+1", "0x1.8000000000000p-1", "-0x1.0000000000000p+2"]]),
     _hex([["0x1.7fffffffffffep+2", "-0x1.0000000000000p+3", "0x1.0000000000003p+3"],
           ["-0x1.8000000000001p+2", "0x1.0000000000000p+3", "0x1.0000000000000p+3"],
           ["-0x1.0000000000002p+0", "-0x1.ffffffffffffdp+0", "0x1.8000000000001p+1"],
           ["0x1.0000000000000p+1", "-0x1.0000000000000p+1", "-0x1.0000000000000p+0"]]),
     [1.25, 1.25, 1.0, 0.25], NO),
]


@pytest.mark.parametrize("case", range(len(NEAR_MARGINAL)))
def test_near_marginal_grasps_need_the_central_path(case):
    # the float solves' answers do not round to certificates; the 256-bit central path's do
    P, N, M, expected = NEAR_MARGINAL[case]
    v, d = run(P, N, M)
    assert v is expected
    assert d["path"].startswith("refined")
    assert d["refine"]["end"] == "accepted"


# ---- scales: nothing read or formed as a number may fail ----------------------------------------

def test_mixed_scale_subset_certificates_are_read_without_the_int_string_limit():
    # every three-contact subset is decided and certified; the subset (0, 1, 2)'s wrench has
    # numbers of about 8,700 characters, past Python's 4300-digit int-string limit
    import closure

    P = [[7.074749280333369e-74, 2.1224247841000107e-73, 0.0],
         [-1.9406476153758862e+230, 5.8219428461276585e+230, 7.762590461503545e+230],
         [-2.3714219875802357e+80, 2.3714219875802357e+80, -9.485687950320943e+80],
         [1.329227995784916e+36, 9.969209968386869e+35, -1.329227995784916e+36]]
    N = [[-3.0, 1.0, 1.0], [-2.0, 0.0, 0.0], [0.0, -1.0, 0.0], [-3.0, 1.0, -3.0]]
    g = kgrasp(P, N, [0.0, 1.0, 1.0, 1.0])
    try:
        v, cert, _ = spatial_many.decide(g)
    except ExactnessLimit:
        return
    assert closure.verify(g, certificate=cert)
    assert cert["verdict"] == v.name


@pytest.mark.parametrize("scale", [("points", 520), ("points", 600), ("normals", 600), ("normals", -600)])
def test_exactly_marginal_equilibria_at_huge_and_tiny_scales(scale):
    # the face search's null-space basis grows like |c|^2: past 2^512 it is not a float
    from closure.testing.generators import case

    P, N, M = case("marginal-plus-3d-k4", 7, 1)
    v0, _ = run(P, N, M)
    what, e = scale
    P2, N2 = (P * 2.0 ** e, N) if what == "points" else (P, N * 2.0 ** e)
    v, _ = run(P2, N2, M)
    assert v is v0 is EQ


@pytest.mark.parametrize("e", [600, -600])
@pytest.mark.parametrize("case", range(len(NEAR_MARGINAL)))
def test_near_marginal_grasps_with_normals_scaled_by_powers_of_two(case, e):
    # |n|^2 = 2^1200 (or 2^-1200) is no float: the central path's weights come from bit lengths
    P, N, M, expected = NEAR_MARGINAL[case]
    v, _ = run(P, np.array(N) * 2.0 ** e, M)
    assert v is expected


# ---- a bound on the subsets ---------------------------------------------------------------------

#: a collinear marginal triple (collinear-3d, seed 3, case 22: an irrational equilibrium force)
#: plus 13 fingers with normals -g_l of the triple's weak wrench: EQUILIBRIUM, and every other
#: triple was screened before the collinear one (560 decide3 calls, 12-16 s) without the bound
SIXTEEN = {
    "P": [
        [-0.25, 4.5, 9.75],
        [11.75, -1.5, -8.25],
        [9.75, -0.5, -5.25],
        [-6.0, 8.0, -5.0],
        [3.0, 4.0, -5.0],
        [-4.0, -1.0, -4.0],
        [8.0, -5.0, 7.0],
        [5.0, 6.0, -7.0],
        [-2.0, 2.0, 0.0],
        [3.0, 3.0, 3.0],
        [-7.0, 8.0, 1.0],
        [7.0, -4.0, -2.0],
        [6.0, -5.0, -7.0],
        [-2.0, 3.0, -6.0],
        [6.0, -3.0, -5.0],
        [1.0, 7.0, 7.0],
    ],
    "N": [
        [2.0, 3.0, -3.0],
        [2.0, 1.0, 0.0],
        [-3.0, 1.0, -1.0],
        [-0.591796875, -1.095703125, -0.029296875],
        [-0.310546875, -0.462890625, -0.052734375],
        [0.064453125, -0.908203125, 0.345703125],
        [0.603515625, 0.451171875, 0.251953125],
        [-0.498046875, -0.416015625, -0.193359375],
        [-0.052734375, -0.580078125, 0.158203125],
        [-0.052734375, -0.087890625, -0.005859375],
        [-0.451171875, -0.884765625, -0.005859375],
        [0.322265625, -0.041015625, 0.228515625],
        [0.275390625, -0.345703125, 0.298828125],
        [-0.263671875, -0.861328125, 0.111328125],
        [0.181640625, -0.251953125, 0.205078125],
        [-0.240234375, -0.041015625, -0.146484375],
    ],
    "M": [1.0, 1.0, 1.0, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5],
}


def test_sixteen_contacts_screen_a_bounded_number_of_subsets():
    g = kgrasp(SIXTEEN["P"], SIXTEEN["N"], SIXTEEN["M"])
    v, cert, d = spatial_many.decide(g)
    assert v is EQ and certified(g, cert)
    assert d["subsets"] <= 2 * spatial_many.SUBSETS
