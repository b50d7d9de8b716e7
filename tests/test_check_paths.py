"""closure.check's two paths (docs/design.md, section 4, "The float path"): the compiled kernel
with the float certificate ("batch") and decide() ("exact") give the same verdicts, and every
certificate verifies."""

import numpy as np
import pytest
from cases_known import CASES
from hypothesis import HealthCheck, given, settings
from strategies import grasps

import closure
from closure.api import _exact, check_once
from closure.batch import float_certificate as fc
from closure.studies.bench import workload
from closure.testing.generators import FAMILIES, case

pytestmark = pytest.mark.numba
SETTINGS = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
KEYS = {"contacts", "cones", "filter", "certificate_path", "path"}


@pytest.fixture(autouse=True, scope="module")
def _compiled():
    # check compiles its kernels only once the exact path has repaid them (closure.batch.single);
    # these tests are about the fast path, so it is made ready at once
    from closure.batch.single import prepare

    prepare()


def exact(p, n, mu):
    return _exact(closure.Grasp(p, n, mu), fast=False)  # three contacts: the paths under test


def same(p, n, mu):
    r = closure.check(p, n, mu)
    e = exact(p, n, mu)
    assert r.verdict == e.verdict and r.certified
    assert closure.verify(p, n, mu, r.certificate)
    assert e.details["path"] == "exact"
    if r.details["path"] == "batch":  # what decide would report for these keys
        assert set(r.details) == KEYS
        assert [r.details[k] for k in ("contacts", "cones", "certificate_path")] == \
               [e.details[k] for k in ("contacts", "cones", "certificate_path")]
        assert r.details["filter"] == {"sign_tests": 0, "exact_fallbacks": 0, "fallback_rate": 0.0,
                                       "expansion_decided": 0, "exact_decided": 0}
        assert set(r.details["filter"]) == set(e.details["filter"])  # the same keys on both paths
    else:
        assert r.details == e.details
    return r


@SETTINGS
@given(grasps())
def test_both_paths_agree(g):
    same(*g)


@pytest.mark.parametrize("family", [f for f in FAMILIES if FAMILIES[f].contacts == 3])
def test_both_paths_agree_on_every_family(family):
    for i in range(12):
        same(*case(family, 3, i))


def test_known_cases_on_both_paths():
    for name, p, n, mu, expected, _, _ in CASES:
        assert same(p, n, mu).verdict == expected, name


def test_random_grasps_take_the_fast_path():
    for wl in ("3d-random", "2d-random", "cube"):
        P, N, M = workload(wl, 200, 5)
        paths = [same(P[k], N[k], M[k]).details["path"] for k in range(200)]
        assert paths.count("batch") >= 198, wl


def test_the_batch_path_and_the_fast_path_share_one_specialisation():
    # check's one row and check_batch's chunks reach the same compiled kernels with the same types
    from closure.batch import numba_kernel as nb

    for wl, fn, cert in (("3d-random", nb.kernel_3d, nb.certify_3d), ("2d-random", nb.kernel_2d, nb.certify_2d)):
        P, N, M = workload(wl, 50, 1)
        closure.check_batch(P, N, M)
        for k in range(5):
            assert closure.check(P[k], N[k], M[k]).details["path"] == "batch"
        closure.check_batch(P.astype(np.float32), N, 0.5)
        fc.certificates(P, N, M, closure.check_batch(P, N, M))
        assert len(fn.signatures) == 1 and len(cert.signatures) == 1


def test_input_forms_and_a_grasp_take_the_same_path():
    P, N, M = workload("3d-random", 3, 0)
    p, n = P[0], N[0]
    r = closure.check(p, n, 0.5)
    for args in ((p.tolist(), n.tolist(), [0.5] * 3), (np.asfortranarray(p), n.T.copy().T, np.float32(0.5)),
                 (closure.Grasp(p, n, 0.5),)):
        s = closure.check(*args)
        assert s.verdict == r.verdict and s.certificate == r.certificate and s.details == r.details


def test_check_once_takes_the_exact_path_in_a_fresh_process():
    import subprocess
    import sys

    code = ("from closure.api import check_once; import sys; "
            "r = check_once([[0, 0], [4, 0], [2, 2]], [[1, 0], [-1, 0], [0, -1]], 0.5); "
            "print(r.details['path'], 'numba' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["exact", "False"]
    # once the kernel is loaded in a process, check_once uses it too
    closure.check([[0, 0], [4, 0], [2, 2]], [[1, 0], [-1, 0], [0, -1]], 0.5)
    assert check_once([[0, 0], [4, 0], [2, 2]], [[1, 0], [-1, 0], [0, -1]], 0.5).details["path"] == "batch"


def test_filter_stats_count_only_the_exact_path():
    before = closure.filter_stats.decided + closure.filter_stats.exact
    P, N, M = workload("3d-random", 5, 0)
    for k in range(5):
        assert closure.check(P[k], N[k], M[k]).details["path"] == "batch"
    assert closure.filter_stats.decided + closure.filter_stats.exact == before
    r = exact(P[0], N[0], M[0])
    assert closure.filter_stats.decided + closure.filter_stats.exact == before + r.details["filter"]["sign_tests"]


def test_a_cold_cache_defers_the_compile_until_the_exact_path_has_repaid_it(monkeypatch):
    # while the kernels would compile, check decides on the exact path and charges its CPU time;
    # once the charge passes COMPILE_COST the fast path runs (here the kernels are already compiled,
    # so "would compile" is simulated, and the cost is set to a few grasps' worth)
    from closure.batch import single

    monkeypatch.setattr(single, "_READY", set())
    monkeypatch.setattr(single, "_SPENT", {2: 0.0, 3: 0.0})
    monkeypatch.setattr(single, "_would_compile", lambda d, fn, args: True)
    monkeypatch.setattr(single, "COMPILE_COST", 0.05)
    P, N, M = workload("3d-random", 400, 11)
    paths = [closure.check(P[i], N[i], M[i]).details["path"] for i in range(len(P))]
    first = paths.index("batch")
    assert first > 0 and set(paths[:first]) == {"exact"}  # deferred first, every one exact
    assert single._SPENT[3] >= 0.05 and single._SPENT[2] == 0.0  # charged to its own dimension
    assert 3 in single._READY and paths[first:].count("batch") >= 0.9 * (len(P) - first)


def test_prepare_makes_the_fast_path_ready_at_once(monkeypatch):
    from closure.batch import single

    monkeypatch.setattr(single, "_READY", set())
    monkeypatch.setattr(single, "_would_compile", lambda d, fn, args: True)
    single.prepare(2)
    assert single._READY == {2}
    # both compiled routines are loaded (or compiled) now, the certificate routine too: a prepare that
    # ran one grasp the kernel leaves undecided would never reach it
    from closure.batch import float_certificate as fc

    assert single._kernels()[0].signatures and fc._certify(2).signatures
    P, N, M = workload("2d-random", 50, 3)
    assert [closure.check(P[i], N[i], M[i]).details["path"] for i in range(50)].count("batch") >= 45


def test_numba_with_its_jit_disabled_is_numba_absent():
    # NUMBA_DISABLE_JIT=1 (numba's debugging switch) turns njit into the plain function: there is no
    # compiled kernel, so check runs the exact path and check_batch the numpy kernel, same verdicts
    import os
    import subprocess
    import sys

    code = ("import closure, numpy as np; from closure.studies.bench import workload; "
            "P, N, M = workload('3d-random', 30, 2); c = closure.check_batch(P, N, M); "
            "r = [closure.check(P[i], N[i], M[i]) for i in range(30)]; "
            "assert all(x.details['path'] == 'exact' for x in r); "
            "print(''.join(str(int(x.verdict)) for x in r), ''.join(map(str, c.tolist())))")
    env = {**os.environ, "NUMBA_DISABLE_JIT": "1"}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-2000:]
    P, N, M = workload("3d-random", 30, 2)
    want = "".join(str(int(v)) for v in closure.check_batch(P, N, M))
    assert out.stdout.split() == [want, want]
