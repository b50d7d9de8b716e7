"""The float certificate path: what it emits verifies, what it cannot prove it declines."""

import json

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from strategies import grasps as dyadic_grasps

import closure
from closure.audit import audit_file
from closure.batch import float_certificate as fc
from closure.studies.bench import workload
from closure.testing import strategies as S
from closure.testing.generators import FAMILIES, cases


def _batch(P, N, M):
    codes = closure.check_batch(P, N, M)
    return codes, fc.certificates(P, N, M, codes)


def _all_verify(P, N, M, codes, certs):
    for k, c in enumerate(certs):
        if c is not None:
            assert c["verdict"] == closure.Verdict(int(codes[k])).name
            assert closure.verify(P[k], N[k], M[k], c), (k, c)


@pytest.mark.parametrize("name", ["3d-random", "2d-random", "cube"])
def test_workloads_certificates_verify(name):
    P, N, M = workload(name, 400, 3)
    codes, certs = _batch(P, N, M)
    _all_verify(P, N, M, codes, certs)
    made = sum(c is not None for c in certs)
    assert made >= 0.97 * len(P), made  # the path is there to take nearly every random row


@pytest.mark.parametrize("family", sorted(f for f in FAMILIES if FAMILIES[f].contacts == 3))
def test_families_emit_only_verified_certificates(family):
    P, N, M = cases(family, 11, 0, 40)
    codes = closure.check_batch(P, N, M, on_invalid="code")
    ok = codes >= 0
    P, N, M, codes = P[ok], N[ok], M[ok], codes[ok]
    certs = fc.certificates(P, N, M, codes)
    _all_verify(P, N, M, codes, certs)


def _one(g):
    p, n, mu = (np.asarray(a, dtype=np.float64) for a in g)
    mu = np.broadcast_to(mu, (3,))
    try:
        r = closure.check(p, n, mu)
    except closure.InvalidGrasp:
        return
    c = fc.certificate_of(closure.Grasp(p, n, mu), r.verdict)
    if c is not None:
        assert c["verdict"] == r.verdict.name
        assert closure.verify(p, n, mu, c)
    assert closure.verify(p, n, mu, r.certificate)


@settings(max_examples=150, deadline=None, suppress_health_check=list(HealthCheck))
@given(S.grasps())
def test_hypothesis_families(g):
    _one(g)


@settings(max_examples=150, deadline=None, suppress_health_check=list(HealthCheck))
@given(dyadic_grasps())
def test_hypothesis_dyadic(g):
    _one(g)


@pytest.mark.parametrize("k", [-60, 60, -600, 600])
def test_scaled_grasps(k):
    P, N, M = workload("3d-random", 100, 5)
    P = np.ldexp(P, k)
    N = np.ldexp(N, -k)
    codes, certs = _batch(P, N, M)
    _all_verify(P, N, M, codes, certs)
    if abs(k) <= 60:
        assert sum(c is not None for c in certs) >= 90


def test_declines_what_it_cannot_prove():
    # collinear and coincident contacts, frictionless force closure: left to the scalar path
    p = np.array([[[0.0, 0, 0], [1, 0, 0], [2, 0, 0]]])
    n = np.array([[[0.0, 1, 0], [0, -1, 0], [0, 1, 1]]])
    for verdict in (2, 1):
        assert fc.certificates(p, n, np.full((1, 3), 0.5), np.array([verdict])) == [None]
    p2 = np.array([[[0.0, 0], [1, 0], [0, 1]]])
    n2 = np.array([[[1.0, 1], [-1, 0], [0, -1]]])
    assert fc.certificates(p2, n2, np.zeros((1, 3)), np.array([2])) == [None]
    # a wrench on the dual cone's boundary (exactly) is not strict: never emitted
    P = np.array([[[0.0, 0, 0], [1, 0, 0], [0, 1, 0]]])
    N = np.array([[[0.0, 0, 1]] * 3])
    M = np.ones((1, 3))
    assert not fc.wrench_proved(P, N, M, np.array([[-1.0, 0, -1]]), np.zeros((1, 3)))[0]
    assert fc.wrench_proved(P, N, M, np.array([[0.0, 0, -1]]), np.zeros((1, 3)))[0]
    # one ulp inside the boundary: true, but beyond what the bound separates, so it is declined, not guessed
    inside = np.array([[-np.nextafter(1.0, 0.0), 0, -1]])
    assert not fc.wrench_proved(P, N, M, inside, np.zeros((1, 3)))[0]
    # the wrong sign convention (g_i instead of -g_i in the dual) is rejected
    assert not fc.wrench_proved(P, N, M, np.array([[0.0, 0, 1]]), np.zeros((1, 3)))[0]
    # the zero wrench proves nothing
    assert not fc.wrench_proved(P, N, M, np.zeros((1, 3)), np.zeros((1, 3)))[0]


def test_perturbed_candidates_are_rejected():
    """Move accepted candidates until the acceptance test says no: it must agree with verify."""
    P, N, M = workload("3d-random", 200, 8)
    codes, certs = _batch(P, N, M)
    rng = np.random.default_rng(0)
    rejected = 0
    for k in np.flatnonzero(codes == 0)[:60]:
        c = certs[k]
        if c is None:
            continue
        wf = np.array([float(__import__("fractions").Fraction(x)) for x in c["wrench"]["force"]])
        wt = np.array([float(__import__("fractions").Fraction(x)) for x in c["wrench"]["torque"]])
        for _ in range(5):
            wf2 = wf + rng.standard_normal(3) * np.abs(wf).max()
            wt2 = wt + rng.standard_normal(3) * (np.abs(wt).max() + 0.5)
            ok = fc.wrench_proved(P[k:k + 1], N[k:k + 1], M[k:k + 1], wf2[None], wt2[None])[0]
            forged = {**c, "wrench": {"force": fc._strs(wf2.tolist()), "torque": fc._strs(wt2.tolist())}}
            if ok:
                assert closure.verify(P[k], N[k], M[k], forged)
            else:
                rejected += 1
    assert rejected > 0


def test_forces_acceptance_rejects_forces_outside():
    P, N, M = workload("3d-random", 300, 2)
    codes, certs = _batch(P, N, M)
    for k in np.flatnonzero(codes == 2)[:10]:
        c = certs[k]
        assert c is not None and closure.verify(P[k], N[k], M[k], c)
        from fractions import Fraction
        x = np.zeros((1, 3))
        assert not fc.forces_proved(N[k:k + 1], M[k:k + 1], fc._squeeze_forces_F(P[k:k + 1], x))[0]
        bad = {**c, "internal_force": [[str(-Fraction(v)) for v in f] for f in c["internal_force"]]}
        assert not closure.verify(P[k], N[k], M[k], bad)


@pytest.mark.parametrize("name", ["3d-random", "2d-random", "cube"])
def test_single_row_path(name):
    """certificate_of (plain Python floats for NO_EQUILIBRIUM) proves what the batch proves."""
    P, N, M = workload(name, 150, 4)
    codes, certs = _batch(P, N, M)
    for k in range(150):
        one = fc.certificate_of(closure.Grasp(P[k], N[k], M[k]), closure.Verdict(int(codes[k])))
        assert (one is None) == (certs[k] is None) or certs[k] is not None
        if one is not None:
            assert one["verdict"] == closure.Verdict(int(codes[k])).name
            assert closure.verify(P[k], N[k], M[k], one)


@pytest.mark.parametrize("family", sorted(f for f in FAMILIES if FAMILIES[f].contacts == 3))
def test_families_single_row_path(family):
    P, N, M = cases(family, 12, 0, 25)
    for k in range(len(P)):
        try:
            r = closure.check(P[k], N[k], M[k])
        except closure.InvalidGrasp:
            continue
        assert closure.verify(P[k], N[k], M[k], r.certificate)
        c = fc._one_wrench(P[k].tolist(), N[k].tolist(), np.broadcast_to(M[k], (3,)).tolist())
        if c is not None:
            assert r.verdict == closure.Verdict.NO_EQUILIBRIUM  # only ever proved for such rows
            assert closure.verify(P[k], N[k], M[k], c)


def test_single_row_proof_rejects_the_boundary():
    P = [[0.0, 0, 0], [1, 0, 0], [0, 1, 0]]
    N = [[0.0, 0, 1]] * 3
    assert not fc._one_proved(P, N, [1.0] * 3, [-1.0, 0, -1], [0.0] * 3, 3)
    assert not fc._one_proved(P, N, [1.0] * 3, [-np.nextafter(1.0, 0.0), 0, -1], [0.0] * 3, 3)
    assert fc._one_proved(P, N, [1.0] * 3, [0.0, 0, -1], [0.0] * 3, 3)
    assert not fc._one_proved(P, N, [1.0] * 3, [0.0, 0, 0], [0.0] * 3, 3)


def test_canonical_strings():
    from fractions import Fraction

    from closure.core.certificate import rational_str

    xs = [0.0, -0.0, 1.0, -2.5, 1e-300, 5e-324, 1.7976931348623157e308, 3.0, -0.1]
    assert fc._strs(xs) == [rational_str(Fraction(x)) for x in xs]
    for v, k in [(0, 5), (12, 2), (-12, 3), (7, 0), (1 << 2100, 10), (3, 3000)]:
        assert fc._dyadic_str(v, k) == rational_str(Fraction(v, 1 << k))


def test_check_says_which_path_built_the_certificate():
    P, N, M = workload("3d-random", 20, 1)
    for k in range(20):
        r = closure.check(P[k], N[k], M[k])
        assert r.details["certificate_path"] == "float"
        assert closure.verify(P[k], N[k], M[k], r.certificate)
    r = closure.check([[0, 0, 0], [1, 0, 0], [2, 0, 0]], [[0, 1, 0], [0, -1, 0], [0, 0, 1]], 0.5)
    assert r.details["certificate_path"] == "exact"


def test_audit_counts_the_paths(tmp_path):
    P, N, M = workload("3d-random", 300, 6)
    P[3, 2] = P[3, 0]  # a coincident pair: still valid
    P[5, 1] = [np.nan, 0, 0]  # invalid: no certificate
    src = tmp_path / "g.npz"
    np.savez(src, points=P, normals=N, mu=M)
    s = audit_file(str(src), str(tmp_path / "out"), certificates=True, progress=False)
    assert s["certificates"]["fast"] + s["certificates"]["scalar"] == 299
    assert s["certificates"]["fast"] >= 280
    rows = [json.loads(x) for x in (tmp_path / "out" / "certificates.jsonl").read_text().splitlines()]
    for o in rows:
        k = o["row"]
        if o["certificate"] is not None:
            assert closure.verify(P[k], N[k], M[k], o["certificate"])
    assert rows[5]["certificate"] is None


def test_the_collector_pause_is_shared_by_threads_and_restored():
    # per-call "was it on?" bookkeeping let one thread see another's pause and leave the collector
    # off for good; the pause is now one, counted under a lock
    import gc
    import sys
    import threading

    from closure.batch import float_certificate as fc
    from closure.studies.bench import workload

    P, N, M = workload("3d-random", 4, 3)
    codes = closure.check_batch(P, N, M, kernel="numpy")
    old = sys.getswitchinterval()
    sys.setswitchinterval(1e-6)
    try:
        for _ in range(5):
            ts = [threading.Thread(target=lambda: [fc.certificates(P, N, M, codes) for _ in range(100)])
                  for _ in range(4)]
            for t in ts:
                t.start()
            for t in ts:
                t.join()
            assert gc.isenabled()
        gc.disable()  # a caller's own pause is kept
        try:
            fc.certificates(P, N, M, codes)
            assert not gc.isenabled()
        finally:
            gc.enable()
    finally:
        sys.setswitchinterval(old)


def test_one_mu_per_grasp_is_per_grasp_even_for_three_grasps():
    # (N,) is one coefficient per grasp, as check_batch reads it; with N == 3 it was spread over the
    # contacts instead
    from closure.batch import float_certificate as fc
    from closure.studies.bench import workload

    P, N, _ = workload("3d-random", 3, 11)
    mu = np.array([0.3, 0.9, 2.0])
    codes = closure.check_batch(P, N, mu)
    for k, c in enumerate(fc.certificates(P, N, mu, codes)):
        if c is not None:
            assert closure.verify(P[k], N[k], mu[k], c)
    with pytest.raises(closure.InvalidArgument, match="mu has shape"):
        fc.certificates(P, N, np.ones(5), codes)
