"""Collinear 3-D grasps: the complete plane sweep, its certificates, and the checker of
forces over a real algebraic number (closure.core.collinear_exact, closure.checker.algebraic)."""

import copy
import json
import warnings
from fractions import Fraction
from unittest import mock

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import closure
from closure import Verdict
from closure.checker import algebraic as alg
from closure.checker.algebraic import check_algebraic_force
from closure.core.collinear_exact import sweep

# Issue 11, item 7: both raised ExactnessLimit. Exactly marginal equilibria: the only
# internal forces lie in one plane through the contacts' line (SOCP margin ~1e-9, i.e. 0).
# The first plane's direction b1 + t* b2 has t* a root of an irreducible quadratic (an
# algebraic certificate); the second's is rational but no pyramid or rounded SOCP hits it.
ALGEBRAIC = ([[-4.5, -6.75, -2], [-0.5, -2.75, -2], [-1.5, -3.75, -2]],
             [[-1, -2, 0], [3, 2, 2], [1, -3, -1]], .5)
RATIONAL = ([[-3, 0, -2], [-0.5, -5, -4.5], [-3.5, 1, -1.5]], [[0, -3, -2], [3, 0, 0], [-2, 2, -1]], 1.0)
# Issue 11, item 6: linprog ValueError (the facet normals of a pyramid of half-angle 1e-170
# underflowed to 0/0); mu = 1e300 overflowed the same way. Nearly rays, which no internal force
# fits (moments about z: f = a(1,1,0), a(-1,1,0), 2a(0,-1,0) give a - 4a != 0).
LINE = ([[0, 0, 0], [1, 0, 0], [2, 0, 0]], [[1, 1, 0], [-1, 1, 0], [0, -1, 0]])
# The committed full campaign's one "no truth" case (collinear-3d, seed 0, index 73): a marginal
# equilibrium in a rational plane through the line that no rounded search reaches.
CAMPAIGN = ([[0.25, 1.5, 6.25], [-3.75, -2.5, 2.25], [-7.75, -6.5, -1.75]],
            [[3.0, 3.0, 3.0], [0.0, 0.0, -3.0], [-2.0, 1.0, -2.0]], 1.0)


def _exact(p, n, m):
    m = m if isinstance(m, list) else [m] * 3
    return ([[Fraction(float(x)) for x in r] for r in p], [[Fraction(float(x)) for x in r] for r in n],
            [Fraction(float(x)) for x in m])


def _certified(p, n, m):
    r = closure.check(p, n, m)
    assert r.certified
    assert closure.verify(p, n, m, r.certificate)
    assert closure.verify(p, n, m, json.loads(json.dumps(r.certificate)))
    return r


def test_issue_reproducer_algebraic_direction():
    r = _certified(*ALGEBRAIC)
    assert r.verdict == Verdict.EQUILIBRIUM
    assert r.details["evidence"] == "plane sweep, algebraic direction"
    spec = r.certificate["algebraic_force"]
    assert len(spec["root"]["polynomial"]) == 3  # t* is quadratic irrational
    assert "internal_force" not in r.certificate


@pytest.mark.parametrize("grasp", [RATIONAL, CAMPAIGN], ids=["issue", "campaign"])
def test_issue_reproducer_rational_direction(grasp):
    r = _certified(*grasp)
    assert r.verdict == Verdict.EQUILIBRIUM
    assert r.details["evidence"].startswith("plane sweep")


# Near-marginal: the issue's grasps with mu moved by 2^-k. Shrinking the cones ends the
# marginal equilibrium (NO_EQUILIBRIUM), but the separating wrenches form a sliver ~2^-k wide,
# which a float SOCP point cannot be rounded into; widening them makes a non-marginal
# equilibrium (or, at 2^-53, one the sweep finds). All raised ExactnessLimit before.
NEAR = [(ALGEBRAIC, 0.5, -40, Verdict.NO_EQUILIBRIUM), (ALGEBRAIC, 0.5, -53, Verdict.NO_EQUILIBRIUM),
        (RATIONAL, 1.0, -50, Verdict.NO_EQUILIBRIUM), (ALGEBRAIC, 0.5, 53, Verdict.EQUILIBRIUM),
        (RATIONAL, 1.0, 50, Verdict.EQUILIBRIUM)]


# Two fingers at one point and mu = 4/3 rounded to a float: their dual cones would touch, and
# overlap in a lens ~1e-8 wide instead; the analytic centre must shrink eta adaptively there
# (found by a degenerate-case generator; ExactnessLimit before).
PAIR_LENS = [([[-2.5, 1.0, -1.0], [-2.5, 1.0, -1.0], [-1.5, 1.0, -1.0]],
              [[2, 0, 2], [0, 1, 1], [-6, 0, -8]], [4 / 3] * 3),
             ([[-1.0, 1.5, 0.5], [-0.5, 1.5, 0.5], [-1.0, 1.5, 0.5]],
              [[-1, 0, 1], [6, 0, 8], [-2, 2, 0]], [0.0, 4 / 3, 2.0])]


@pytest.mark.parametrize("points,normals,mu", PAIR_LENS)
def test_near_marginal_pair_lens(points, normals, mu):
    r = _certified(points, normals, mu)
    assert r.verdict == Verdict.NO_EQUILIBRIUM


@pytest.mark.parametrize("grasp,mu,k,expected", NEAR,
                         ids=[f"{m}{'+' if k > 0 else '-'}2^-{abs(k)}" for _, m, k, _ in NEAR])
def test_near_marginal(grasp, mu, k, expected):
    m = mu * (1 + (1 if k > 0 else -1) * 2.0 ** -abs(k))
    r = _certified(grasp[0], grasp[1], m)
    assert r.verdict == expected


@pytest.mark.parametrize("mu,expected", [(1e-170, Verdict.NO_EQUILIBRIUM), (1e300, Verdict.EQUILIBRIUM),
                                         (5e-324, Verdict.NO_EQUILIBRIUM), (1.7e308, Verdict.EQUILIBRIUM),
                                         (0.0, Verdict.NO_EQUILIBRIUM)])
def test_extreme_mu_does_not_crash(mu, expected):
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)  # no 0/0 behind the answer
        r = _certified(*LINE, mu)
    assert r.verdict == expected
    codes = closure.check_batch(np.array([LINE[0]], float), np.array([LINE[1]], float), np.full((1, 3), mu))
    assert int(codes[0]) == int(expected)


def test_extreme_mu_per_contact():
    # One contact nearly a ray, one nearly a half-space (ValueError on main). A separating
    # wrench must keep -g_1 exactly on n_1 (the dual of K_1 is 1e-300 wide): the wrench
    # searches impose that exactly rather than round into it.
    r = _certified(*LINE, [1e-170, 1e300, 0.5])
    assert r.verdict == Verdict.NO_EQUILIBRIUM


# All three contacts at one point; each raised ExactnessLimit on main.
COINCIDENT = [
    # three cones tangent to the plane z = 0 from above, tangent rays (3,4), (-1,0), (0,-1)
    # in the plane positively dependent: a marginal equilibrium with rational forces
    ("marginal, rational", [[1, 2, 3]] * 3, [[3, 4, 5], [-1, 0, 1], [0, -1, 1]], 1.0,
     Verdict.EQUILIBRIUM, "dual boundary rays, rational"),
    # the duals' common ray h is irrational: forces over t* = rho (degree 2)
    ("marginal, algebraic", [[-0.5, -1.0, 1.0]] * 3, [[3, -3, -3], [1, 0, 1], [-1, -1, 0]], 0.5,
     Verdict.EQUILIBRIUM, "dual boundary rays, algebraic"),
    # mu = 4/3 rounded to a float: the duals of contacts 0 and 2 overlap in a lens ~1e-9
    # wide (exactly 4/3 they would touch), too thin for a rounded SOCP point
    ("near-marginal sliver", [[0, 0, 0]] * 3, [[0, 0, -5], [-3, 5, -1], [-2, 4, 0]], [4 / 3, 0.25, 0.75],
     Verdict.NO_EQUILIBRIUM, "dual boundary rays, separating wrench"),
    # a frictionless contact: rounded LP points left the ray (float equality rows); the
    # searches now use a kernel basis with that force exactly along n_2
    ("frictionless contact", [[1.0, -1.75, -0.25]] * 3, [[1, 2, 2], [0, 3, -1], [-3, -1, 1]], [2.0, 1.0, 0.0],
     Verdict.EQUILIBRIUM, None),
]


@pytest.mark.parametrize("name,points,normals,mu,expected,evidence", COINCIDENT, ids=[c[0] for c in COINCIDENT])
def test_coincident_known(name, points, normals, mu, expected, evidence):
    r = _certified(points, normals, mu)
    assert r.verdict == expected
    if evidence is not None:
        assert r.details["evidence"] == evidence


# ---- property: small dyadic collinear grasps ---------------------------------------------

@st.composite
def collinear_grasps(draw):
    q = st.integers(-16, 16).map(lambda k: k / 4)
    c0 = [draw(q) for _ in range(3)]
    d = draw(st.lists(st.integers(-3, 3), min_size=3, max_size=3).filter(any))
    ts = draw(st.lists(st.integers(-8, 8).map(lambda k: k / 4), min_size=3, max_size=3))
    points = [[a + t * b for a, b in zip(c0, d)] for t in ts]
    nv = st.lists(st.integers(-3, 3), min_size=3, max_size=3).filter(any).map(lambda v: [float(x) for x in v])
    normals = [draw(nv) for _ in range(3)]
    mus = st.sampled_from([0.0, 0.25, 0.5, 1.0, 2.0])
    mu = draw(st.one_of(mus, st.lists(mus, min_size=3, max_size=3)))
    return points, normals, mu


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(collinear_grasps())
def test_collinear_grasps_certified_and_sweep_agrees(g):
    points, normals, mu = g
    r = _certified(points, normals, mu)
    assert r.verdict in (Verdict.EQUILIBRIUM, Verdict.NO_EQUILIBRIUM)  # never force closure
    c, n, m = _exact(points, normals, mu)
    if c[0] == c[1] == c[2]:
        return
    # the sweep alone (W != 0) plus the forces along the line decide the same way
    got = sweep(c, n, m)
    assert got is not None
    j = 1 if c[1] != c[0] else 2
    d = [a - b for a, b in zip(c[j], c[0])]
    from closure.core.cone import in_cone
    along = any(in_cone(d, n[i], m[i]) and in_cone([-x for x in d], n[k], m[k])
                for i in range(3) for k in range(3) if i != k)
    assert (along or got[0] != "none") == (r.verdict == Verdict.EQUILIBRIUM)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(collinear_grasps())
def test_collinear_grasps_agree_with_socp_where_confident(g):
    import oracles.socp

    points, normals, mu = g
    r = closure.check(points, normals, mu)
    o = oracles.socp.check(points, normals, mu)
    if o.verdict != Verdict.UNKNOWN:
        assert o.verdict == r.verdict


# ---- forged algebraic certificates --------------------------------------------------------

@pytest.fixture(scope="module")
def algebraic():
    r = closure.check(*ALGEBRAIC)
    return r.certificate


def _forge(cert, fn):
    c = copy.deepcopy(cert)
    fn(c["algebraic_force"])
    return c


def _algebraic_work(fn):
    """(fn(), bisections, terms): the algebraic checker's work, counted.

    Its work is evaluating polynomials at rationals whose size grows by one bit per
    bisection: terms counts the coefficients of every evaluation. Over MAX_TERMS it fails
    at once, before evaluating (so a checker that lets a huge polynomial through fails
    here rather than running for hours)."""
    roots, terms = [], [0]
    init, evaluate = alg._Root.__init__, alg._eval

    def counting_init(self, *args):
        init(self, *args)
        roots.append((self, self.budget))

    def counting_eval(p, x):
        terms[0] += len(p)
        assert terms[0] <= MAX_TERMS, f"over {MAX_TERMS} polynomial terms evaluated"
        return evaluate(p, x)

    with mock.patch.object(alg._Root, "__init__", counting_init), mock.patch.object(alg, "_eval", counting_eval):
        out = fn()
    return out, sum(start - r.budget for r, start in roots), terms[0]


#: the work a hostile certificate may cost (issue 11, item 3), counted rather than timed: the
#: checker's bisection cap (64 per certificate) and the polynomial terms evaluated with it (a
#: few evaluations per bisection and per sign, of degree <= 8; the most measured here is
#: 807 terms, a reducible P that takes every bisection)
MAX_BISECTIONS = 64
MAX_TERMS = 2_000


def _rejected(cert):
    ok, bisections, terms = _algebraic_work(lambda: closure.verify(*ALGEBRAIC, cert))
    assert bisections <= MAX_BISECTIONS and terms <= MAX_TERMS, (bisections, terms)
    return not ok


def test_algebraic_certificate_is_checked_exactly(algebraic):
    assert closure.verify(*ALGEBRAIC, algebraic)
    c, n, m = _exact(*ALGEBRAIC)
    assert check_algebraic_force(c, n, m, algebraic["algebraic_force"])


def test_forged_wrong_interval(algebraic):
    def shift(s):
        lo, hi = (Fraction(x) for x in s["root"]["interval"])
        s["root"]["interval"] = [str(hi + 1), str(hi + 2)]
    assert _rejected(_forge(algebraic, shift))


def test_forged_interval_with_both_roots(algebraic):
    def wide(s):
        s["root"]["interval"] = ["-1000", "1000"]  # 29 t^2 - 40 t - 12 has two real roots
    assert _rejected(_forge(algebraic, wide))


def test_forged_other_root(algebraic):
    # the other root of the same polynomial: a different plane, whose forces are not internal
    def other(s):
        P = [int(x) for x in s["root"]["polynomial"]]
        lo = Fraction(s["root"]["interval"][0])
        r2 = Fraction(-P[1], P[2]) - lo  # sum of the roots is -P1/P2
        s["root"]["interval"] = [str(r2 - Fraction(1, 10 ** 6)), str(r2 + Fraction(1, 10 ** 6))]
    assert _rejected(_forge(algebraic, other))


def test_forged_signs(algebraic):
    def negate(s):
        s["force"] = [[[[str(-Fraction(v)) for v in p] for p in x] for x in f] for f in s["force"]]
    assert _rejected(_forge(algebraic, negate))  # -f is internal but outside the cones

    def tweak(s):
        p = s["force"][0][0][0]
        p[0] = str(Fraction(p[0]) + Fraction(1, 10 ** 9))
    assert _rejected(_forge(algebraic, tweak))  # no longer internal


def test_forged_zero_force(algebraic):
    def zero(s):
        s["force"] = [[[[] for _ in x] for x in f] for f in s["force"]]
    assert _rejected(_forge(algebraic, zero))


def test_forged_polynomial(algebraic):
    def reducible(s):
        # P (t - 7): still one root in the interval, but the force equations are no longer
        # zero modulo P': the checker cannot prove them and must reject (bounded bisection)
        P = [Fraction(x) for x in s["root"]["polynomial"]]
        Q = [-7 * P[0]] + [P[k - 1] - 7 * P[k] for k in range(1, len(P))] + [P[-1]]
        s["root"]["polynomial"] = [str(int(x)) for x in Q]
    assert _rejected(_forge(algebraic, reducible))


@pytest.mark.parametrize("poly", [["1"] * 100000, ["1"] * 66, ["0", "1"] + ["0"] * 5000,
                                  ["1e100000000", "1"], ["1" * 100000, "1"], [1, 2], "12", [], ["0", "0"]])
def test_forged_huge_or_malformed_polynomial(algebraic, poly):
    def put(s):
        s["root"]["polynomial"] = poly
    assert _rejected(_forge(algebraic, put))


@pytest.mark.parametrize("radicand", [["-1"], ["0"], [], ["1", "-1"]])
def test_forged_radicand_not_positive(algebraic, radicand):
    # issue 11, item 1 in this format: sqrt(0) (or of a negative) would let a force's
    # radical terms "cancel" anything; a radicand must be proved > 0 at t*
    def put(s):
        s["radicands"] = [radicand]
        # every number gets a sqrt(D) part that, with sqrt(D) = 0, would change nothing
        s["force"] = [[[p, ["1"]] for (p,) in f] for f in s["force"]]
    assert _rejected(_forge(algebraic, put))


@pytest.mark.parametrize("field,value", [("radicands", [["1"]] * 4), ("interval", ["1", "0"]),
                                         ("interval", ["0x10", "1"]), ("force", [[["1"]] * 3] * 3),
                                         ("extra", 1)])
def test_forged_fields(algebraic, field, value):
    def put(s):
        if field == "interval":
            s["root"]["interval"] = value
        else:
            s[field] = value
    assert _rejected(_forge(algebraic, put))


def test_algebraic_force_only_with_equilibrium(algebraic):
    for verdict in ("NO_EQUILIBRIUM", "FORCE_CLOSURE"):
        c = copy.deepcopy(algebraic)
        c["verdict"] = verdict
        assert not closure.verify(*ALGEBRAIC, c)
    c = copy.deepcopy(algebraic)
    c["internal_force"] = [["0"] * 3] * 3
    assert not closure.verify(*ALGEBRAIC, c)


def test_algebraic_certificate_is_for_its_grasp(algebraic):
    p, n, m = ALGEBRAIC
    assert not closure.verify(p, n, 0.25, algebraic)  # narrower cones: the force leaves them
    q = [list(x) for x in p]
    q[2] = [x + 1 for x in q[2]]
    assert not closure.verify(q, n, m, algebraic)  # not collinear: the moments no longer vanish


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(row=st.integers(0, 2), col=st.integers(0, 2), k=st.integers(0, 1),
       delta=st.fractions(min_value=-4, max_value=4, max_denominator=1000).filter(lambda x: x != 0))
def test_any_changed_force_coefficient_is_rejected(algebraic, row, col, k, delta):
    # one coefficient of one force moved: the forces stop being internal (or leave a cone)
    def move(s):
        p = s["force"][row][col][0]
        while len(p) <= k:
            p.append("0")
        p[k] = str(Fraction(p[k]) + delta)
    assert _rejected(_forge(algebraic, move))


@pytest.mark.parametrize("degree", [3, 5, 8])
def test_forged_reducible_polynomial_is_rejected_quickly(algebraic, degree):
    # P times (t - 7...7) up to the degree cap keeps one root in the interval, so every
    # sign the forces need must be settled by bisection, none by P | q: the bisection
    # budget (MAX_BISECTIONS) bounds the work (it took 1,500 bisections before the cap).
    def grow(s):
        P = [Fraction(x) for x in s["root"]["polynomial"]]
        b = Fraction(int("7" * 40))
        while len(P) - 1 < degree:
            P = [-b * P[0]] + [P[k - 1] - b * P[k] for k in range(1, len(P))] + [P[-1]]
        s["root"]["polynomial"] = [str(int(x)) for x in P]
    forged = _forge(algebraic, grow)
    ok, bisections, terms = _algebraic_work(lambda: closure.verify(*ALGEBRAIC, forged))
    assert not ok
    assert bisections <= MAX_BISECTIONS and terms <= MAX_TERMS, (bisections, terms)


def test_near_coincident_contacts_with_extreme_mu_per_contact():
    # three contacts on one line, two within 1e-10 of each other, mu from 1e219 to 1e-299:
    # the pyramid LPs got inf coefficients (linprog ValueError) before they were written
    # with the half-angle
    p = [[-1.0000000000392162, 1.0, -3.25], [-1.0000000000882203, 1.0, -3.25], [-1.0, 1.0, -3.25]]
    n = [[-2.0, 1.0, -3.0], [-1.0, 3.0, -1.0], [0.0, 2.0, -2.0]]
    mu = [5.648027918102318e+219, 2.4733040147591894e+173, 2.389154863777065e-299]
    r = _certified(p, n, mu)
    assert r.verdict == Verdict.NO_EQUILIBRIUM
