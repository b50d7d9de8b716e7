"""Oracles: one interface, honest UNKNOWNs, agreement with the certified verdict
wherever their declared approximation allows a conclusion."""

import numpy as np
import pytest
from cases_known import CASES
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from strategies import grasps

import closure
import oracles
from closure import Verdict

FC, EQ, NO, UNK = Verdict.FORCE_CLOSURE, Verdict.EQUILIBRIUM, Verdict.NO_EQUILIBRIUM, Verdict.UNKNOWN
#: the oracles and the definition-level peers; the code-faithful conventions (which may stop where
#: their tools stop: ToolError) are tested in tests/test_peers_conventions.py
NAMES = [n for n in oracles.available() if n not in oracles.registry.OPT_IN]
IDS = [c[0] for c in CASES]


def implied(name, verdict, dim):
    """What an oracle's verdict proves about the true one: the set of true verdicts allowed."""
    if verdict == UNK:
        return {FC, EQ, NO}
    m = oracles.describe(name)
    if m.approximation == "binary":
        return {FC, EQ, NO}  # peers are conventions, not proofs (see test_peer_findings)
    if m.approximation == "exact" or not m.applies(dim):  # exact cones
        return {verdict}
    if m.approximation == "inner":  # inscribed pyramids: their forces are true forces
        return {FC} if verdict == FC else ({FC, EQ} if verdict == EQ else {FC, EQ, NO})
    if m.approximation == "outer":  # circumscribed: what it rules out is ruled out
        return {NO} if verdict == NO else ({EQ, NO} if verdict == EQ else {FC, EQ, NO})
    raise AssertionError(name)


def test_descriptions_are_the_declared_approximations():
    # what the harness classifies by: inscribed and circumscribed pyramids only in 3-D, exact cones
    # for the SOCP paths, the peers binary conventions on 3-D pyramids
    every = oracles.available()
    got = {n: (oracles.describe(n).approximation, oracles.describe(n).dims) for n in every}
    assert got == {"socp": ("exact", ()), "socp-cvxpy": ("exact", ()), "hull-inner": ("inner", (3,)),
                   "hull-outer": ("outer", (3,)), "lp": ("inner", (3,)), "graspit": ("binary", (3,)),
                   "dexnet": ("binary", (3,)), **dict.fromkeys(oracles.registry.OPT_IN, ("binary", (3,)))}
    assert oracles.BINARY == ("graspit", "dexnet") + oracles.registry.OPT_IN
    for n in every:
        assert oracles.describe(n).name == n
        assert set(oracles.describe(n).tolerances) <= set(oracles.TOLERANCES)
    assert {t for n in every for t in oracles.describe(n).tolerances} == set(oracles.TOLERANCES)


def test_available_and_get():
    assert {"hull-inner", "hull-outer", "socp", "socp-cvxpy", "lp", "graspit", "dexnet"} <= set(NAMES)
    with pytest.raises(closure.InvalidArgument, match="oracle is 'qp'"):
        oracles.get("qp")


@pytest.mark.parametrize("name,points,normals,mu,expected,paper,reason", CASES, ids=IDS)
def test_known_answers_within_declared_approximation(name, points, normals, mu, expected, paper, reason):
    dim = len(points[0])
    for oracle in NAMES:
        r = oracles.get(oracle)(points, normals, mu)
        assert isinstance(r, closure.Result) and r.method.startswith(oracle.split("-")[0])
        assert expected in implied(oracle, r.verdict, dim), (oracle, r.verdict, r.details, reason)
        assert (r.verdict == UNK) == (r.reason is not None)
        assert r.settings
        if r.certified:
            assert closure.verify(points, normals, mu, r.certificate)


BY_NAME = {c[0]: c for c in CASES}


def run(oracle, case):
    _, p, n, mu, *_ = BY_NAME[case]
    return oracles.get(oracle)(p, n, mu)


def test_socp_is_unknown_on_exact_two_finger_equilibria():
    for case in ("cube-frictionless", "edge-on-both-cone-boundaries", "tangent-plane"):
        r = run("socp", case)
        assert r.verdict == UNK and abs(r.details["margin"]) <= r.settings["band"]


def test_socp_paths_agree_and_certify():
    for name, p, n, mu, _expected, *_ in CASES:
        a, b = oracles.socp.check(p, n, mu), oracles.socp.check(p, n, mu, path="cvxpy")
        assert a.verdict == b.verdict or UNK in (a.verdict, b.verdict), name
    assert run("socp", "cube-two-opposite-one-side").certified
    assert run("socp", "plane-misses-cone").certified


def test_hull_reports_epsilon_and_never_joggles():
    r = run("hull-inner", "disc-120-mu-quarter")
    assert r.verdict == FC and r.details["epsilon_l1"] > 0
    assert "QJ" not in r.settings["qhull_options"]
    with pytest.raises(closure.InvalidArgument, match="QJ"):
        oracles.hull.check([[0, 0], [1, 0], [0, 1]], [[1, 0], [0, 1], [1, 1]], 0.5, qhull_options="QJ")


def test_flat_wrench_sets_are_decided_in_their_span():
    r = run("hull-inner", "coincident-3d-tripod")  # one point: rank 3 of 6, origin inside
    assert r.verdict == UNK and r.details["rank"] == 3 and "flat" in r.reason
    r = run("hull-inner", "collinear-3d-all-up")  # flat, and the origin outside: decided
    assert r.verdict == NO
    r = run("hull-inner", "all-push-up")  # wrenches on an affine plane off the origin
    assert r.verdict == NO and r.details["affine_rank"] < r.details["rank"]


def test_peer_findings():
    """Where the conventions differ from certified truth (reports/oracles.md)."""
    # Dex-Net's threshold calls a grasp whose wrench hull merely touches the origin force closure
    assert run("dexnet", "cube-frictionless").verdict == FC  # truth: EQUILIBRIUM
    # GraspIt!'s "offset 0 counts" calls a tangent-plane grasp force closure
    assert run("graspit", "tangent-plane").verdict == FC  # truth: EQUILIBRIUM
    # ... and swallows the qhull error of a flat wrench set as "not force closure"
    r = run("graspit", "coincident-3d-tripod")
    assert r.verdict == NO and "qhull_error" in r.details


@pytest.mark.parametrize("oracle", NAMES)
def test_bad_input_is_invalid_grasp(oracle):
    f = oracles.get(oracle)
    with pytest.raises(closure.InvalidGrasp, match="normals\\[1\\]"):
        f([[0, 0], [1, 0], [0, 1]], [[1, 0], [0, 0], [0, 1]], 0.5)
    with pytest.raises(closure.InvalidGrasp, match="mu"):
        f([[0, 0], [1, 0], [0, 1]], [[1, 0], [0, 1], [0, 1]], float("nan"))


@pytest.mark.parametrize("call,needle", [
    (lambda: oracles.hull.check(*BY_NAME["disc-120-mu-quarter"][1:4], edges=2), "edges"),
    (lambda: oracles.hull.check(*BY_NAME["disc-120-mu-quarter"][1:4], approximation="middle"), "approximation"),
    (lambda: oracles.socp.check(*BY_NAME["disc-120-mu-quarter"][1:4], band=-1.0), "band"),
    (lambda: oracles.socp.check(*BY_NAME["disc-120-mu-quarter"][1:4], path="scs"), "path"),
    (lambda: oracles.lp.check(*BY_NAME["disc-120-mu-quarter"][1:4], edges=True), "edges"),
])
def test_bad_settings_are_named(call, needle):
    with pytest.raises(closure.InvalidArgument, match=needle):
        call()


DEGENERATE = st.one_of(grasps(), grasps(collinear=True))


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(DEGENERATE, st.sampled_from([1.0, 1e150, 1e-150]))
def test_nothing_crashes_and_conclusions_hold(g, scale):
    p, n, mu = g
    p = p * scale
    try:
        truth = closure.check(p, n, mu).verdict
    except closure.ExactnessLimit:
        truth = None
    for oracle in NAMES:
        r = oracles.get(oracle)(p, n, mu)
        assert r.verdict in (FC, EQ, NO, UNK)
        assert (r.verdict == UNK) == (r.reason is not None)
        if truth is not None:
            assert truth in implied(oracle, r.verdict, p.shape[1]), (oracle, r.verdict, r.details)


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1), st.sampled_from([2, 3]))
def test_random_grasps_agree_with_closure(seed, d):
    rng = np.random.default_rng(seed)
    p, n = rng.standard_normal((3, d)), rng.standard_normal((3, d))
    mu = float(rng.uniform(0.1, 1.0))
    truth = closure.check(p, n, mu).verdict
    for oracle in NAMES:
        r = oracles.get(oracle)(p, n, mu)
        assert truth in implied(oracle, r.verdict, d), (oracle, r.verdict, r.details)


def test_cvxpy_model_is_dpp_and_reused():
    from oracles import socp

    _, p, n, mu, *_ = BY_NAME["cube-two-opposite-one-side"]
    socp.check(p, n, mu, path="cvxpy")
    model = socp._CVXPY_CACHE[(3, (False, False, False))]
    assert model[0].is_dcp(dpp=True)
    socp.check(p, n, 0.3, path="cvxpy")
    assert socp._CVXPY_CACHE[(3, (False, False, False))] is model  # re-solved, not rebuilt
