"""The compiled kernel of planar k-contact batches (closure/batch/numba_many.py): its codes equal the
numpy kernel's (closure/batch/many.py `planar_kernel`) and `planar_many.verdict_only`, row for row."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import closure
from closure.contact import as_grasp
from closure.core.planar_many import verdict_only
from closure.testing.generators import FAMILIES, cases, family_names

ROOT = Path(__file__).resolve().parent.parent
pytestmark = pytest.mark.numba


def _exact(P, N, M):
    M = np.broadcast_to(np.asarray(M, dtype=np.float64), P.shape[:2])
    return [int(verdict_only(as_grasp(np.asarray(P[i], dtype=np.float64), np.asarray(N[i], dtype=np.float64),
                                      M[i]))) for i in range(len(P))]


def _both(P, N, M):
    """(compiled codes, compiled decided, numpy codes, numpy decided)."""
    c1, d1 = closure.check_batch(P, N, M, return_filter=True, kernel="numba")
    c2, d2 = closure.check_batch(P, N, M, return_filter=True, kernel="numpy")
    return c1, d1, c2, d2


def _agree(P, N, M):
    c1, d1, c2, d2 = _both(P, N, M)
    ref = _exact(P, N, M)
    assert c1.tolist() == ref
    assert c2.tolist() == ref
    return d1, d2


PLANAR = [n for k in (2, 4, 5, 6) for n in family_names(contacts=k) if FAMILIES[n].dim == 2]


@pytest.mark.parametrize("family", PLANAR)
def test_every_planar_family_equals_the_numpy_kernel_and_the_exact_path(family):
    P, N, M = cases(family, 0, 0, 150)
    d1, d2 = _agree(P, N, M)
    assert (d1 >= d2).all()  # the rows the compiled kernel leaves go through the numpy kernel first
    if family.startswith("random"):
        assert d1.all() and d2.all()


@pytest.mark.parametrize("k", [2, 4, 5, 6, 8, 16])
def test_random_rows_equal_the_exact_path(k):
    rng = np.random.default_rng(k)
    n = 300 if k <= 8 else 60
    P, N = rng.standard_normal((n, k, 2)), rng.standard_normal((n, k, 2))
    M = rng.choice([0.0, 0.1, 0.5, 1.0, 3.0], size=(n, k))
    d1, _ = _agree(P, N, M)
    assert d1.mean() > 0.97


def _marginal_rows(k, n=120):
    return cases(f"marginal-2d-k{k}", 1, 0, n) if k != 3 else None


@pytest.mark.parametrize("k", [2, 4, 6])
def test_one_ulp_changes_of_marginal_rows(k):
    P, N, M = _marginal_rows(k)
    rng = np.random.default_rng(40 + k)
    rows = []
    for i in range(len(P)):
        for what in range(3):
            p, nn, m = P[i].copy(), N[i].copy(), M[i].copy()
            j, t = rng.integers(k), rng.integers(2)
            direction = rng.choice([-np.inf, np.inf])
            if what == 0:
                p[j, t] = np.nextafter(p[j, t], direction)
            elif what == 1:
                nn[j, t] = np.nextafter(nn[j, t], direction)
            else:
                m[j] = np.nextafter(m[j], np.inf)
            rows.append((p, nn, m))
    P1, N1, M1 = (np.array(x) for x in zip(*rows))
    _agree(P1, N1, M1)


@pytest.mark.parametrize("scale", [2.0 ** 500, 2.0 ** -500, 2.0 ** -1040])
def test_far_scales_and_subnormals(scale):
    rng = np.random.default_rng(7)
    P = rng.integers(-8, 9, size=(150, 4, 2)) / 4
    N = rng.integers(-4, 5, size=(150, 4, 2)).astype(float)
    N[~N.any(axis=2)] = 1.0
    M = rng.choice([0.0, 0.5, 1.0], size=(150, 4))
    base = _exact(P, N, M)
    for Ps, Ns in ((P * scale, N), (P, N * scale), (P * scale, N * scale)):
        c1, d1, c2, _ = _both(Ps, Ns, M)
        assert c1.tolist() == base and c2.tolist() == base
    c0, d0, _, _ = _both(P, N, M)
    if scale != 2.0 ** -1040:  # exact powers of two, rescaled away: the same rows decided
        assert d1.sum() == d0.sum()


def test_subnormal_and_huge_entries_within_a_row():
    rng = np.random.default_rng(9)
    P, N = rng.standard_normal((200, 5, 2)), rng.standard_normal((200, 5, 2))
    P[::3, 0] *= 5e-324
    N[1::3, 1, 0] = 5e-324
    P[2::3, 2] *= 1e300
    _agree(P, N, 0.5)


@pytest.mark.parametrize("mu", [0.0, 5e-324, 1e-300, 1e300, 1e155])
def test_extreme_friction(mu):
    rng = np.random.default_rng(11)
    # 40 rows: both edges of a contact round to one float here, so every row goes exact (tens of ms)
    P, N = rng.standard_normal((40, 4, 2)), rng.standard_normal((40, 4, 2))
    M = np.full((40, 4), mu)
    M[::2, 0] = 0.5
    _agree(P, N, M)


def test_frictionless_rows_are_decided_by_the_kernels():
    # the dedup rule: a frictionless contact's ray is one wrench (compiled) or two equal edges of
    # which the second's candidates are dropped and its sign column is the first's (numpy). Without
    # it the candidate of the two equal edges is an exact zero, unsure everywhere, and its repeated
    # column a zero no bound sees: none of these rows would be decided by a kernel
    rng = np.random.default_rng(3)
    P, N = rng.standard_normal((400, 5, 2)), rng.standard_normal((400, 5, 2))
    M = np.zeros((400, 5))
    M[200:, :2] = 0.5  # some with friction at two contacts
    d1, d2 = _agree(P, N, M)
    codes = closure.check_batch(P, N, M)
    assert {0, 2} <= set(codes[:200].tolist())  # both verdicts among the frictionless rows
    assert d1.all() and d2.all()
    # the compiled kernel on its own (check_batch passes the rows it leaves to the numpy kernel)
    from closure.batch.numba_many import kernel_planar

    n = len(P)
    own, ok, bad = np.empty(n, dtype=np.int8), np.empty(n, dtype=bool), np.empty(n, dtype=bool)
    kernel_planar(P, N, M, own, ok, bad)
    assert ok.all() and not bad.any() and own.tolist() == codes.tolist()


def test_dtypes_and_memory_layouts():
    rng = np.random.default_rng(5)
    P = (rng.integers(-16, 17, size=(300, 4, 2)) / 8).astype(np.float32)
    N = rng.integers(-4, 5, size=(300, 4, 2)).astype(np.float32)
    N[~N.any(axis=2)] = 1.0
    M = np.full((300, 4), 0.25, dtype=np.float32)
    ref = _exact(P, N, M)
    Pr, Nr = P.astype(np.float64), N.astype(np.float64)
    Pr.flags.writeable = Nr.flags.writeable = False
    Pf, Nf = np.asfortranarray(P.astype(np.float64)), np.asfortranarray(N.astype(np.float64))
    for args in ((P, N, M), (Pr, Nr, 0.25), (Pf, Nf, M.astype(np.float64)), (P[::-1][::-1], N, M)):
        c1, _, c2, _ = _both(*args)
        assert c1.tolist() == ref and c2.tolist() == ref


def test_filter_share_and_invalid_rows():
    rng = np.random.default_rng(2)
    P, N = rng.standard_normal((1000, 6, 2)), rng.standard_normal((1000, 6, 2))
    M = rng.choice([0.1, 0.5, 1.0], size=(1000, 1)) * np.ones(6)
    N[5, 2] = 0.0
    M[7, 1] = np.nan
    P[9, 0, 0] = np.inf
    for kernel in ("numba", "numpy"):
        codes, decided = closure.check_batch(P, N, M, return_filter=True, kernel=kernel, on_invalid="code")
        assert codes[[5, 7, 9]].tolist() == [closure.INVALID] * 3 and not decided[[5, 7, 9]].any()
        assert decided.mean() > 0.99
        with pytest.raises(closure.InvalidGrasp, match="row 5"):
            closure.check_batch(P, N, M, kernel=kernel)


def test_threads_and_chunks_give_the_same_codes():
    rng = np.random.default_rng(4)
    P, N = rng.standard_normal((20000, 4, 2)), rng.standard_normal((20000, 4, 2))
    M = rng.choice([0.0, 0.1, 0.5], size=(20000, 4))
    whole = closure.check_batch(P, N, M, kernel="numba")
    assert np.array_equal(whole, closure.check_batch(P, N, M, kernel="numba", chunk=3001))
    assert np.array_equal(whole, closure.check_batch(P, N, M, kernel="numpy"))


def test_without_the_jit_the_numpy_kernel_serves():
    code = ("import numpy as np, closure\nrng = np.random.default_rng(1)\n"
            "P, N = rng.standard_normal((50, 4, 2)), rng.standard_normal((50, 4, 2))\n"
            "print(closure.check_batch(P, N, 0.3).tolist())\n"
            "try:\n    closure.check_batch(P, N, 0.3, kernel='numba')\nexcept closure.InvalidArgument:\n"
            "    print('refused')\n")
    run = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=600,
                         env={**os.environ, "NUMBA_DISABLE_JIT": "1"})
    assert run.returncode == 0, run.stderr
    lines = run.stdout.split("\n")
    rng = np.random.default_rng(1)
    P, N = rng.standard_normal((50, 4, 2)), rng.standard_normal((50, 4, 2))
    assert lines[0] == str(closure.check_batch(P, N, 0.3, kernel="numba").tolist()) and lines[1] == "refused"


def test_a_cache_compiled_with_other_error_bounds_is_recompiled(tmp_path):
    # as for numba_kernel (tests/test_crash_batch.py): numba keys this module's cache by its own
    # source, so kernels compiled before an edit of closure.exact.roundoff must not keep the old values
    from closure.batch import driver

    probe = ("from closure.batch import driver, numba_many as nm\ndriver._refresh_stale_cache(nm)\n"
             "print(tuple(nm.compiled_constants()) == tuple(nm.CONSTANTS))")
    edited = ("import closure.exact.roundoff as r\nr.U2 = 2 * r.U2\n"
              "from closure.batch import numba_many as nm\nprint(nm.compiled_constants()[-1] == r.U2)")

    def run(code):
        return subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=600,
                              env={**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)})

    first = run(edited)
    assert first.stdout.strip() == "True", first.stderr
    later = run(probe)
    assert later.returncode == 0 and later.stdout.strip() == "True", later.stderr
    assert later.stderr == driver.STALE_NOTE
    again = run(probe)
    assert again.stdout.strip() == "True" and again.stderr == "", again.stderr


# ---- 3-D pairs (numba_many.kernel_pair) -----------------------------------------------------------

def _pair_exact(P, N, M):
    from closure.core.pair import decide

    M = np.broadcast_to(np.asarray(M, dtype=np.float64), P.shape[:2])
    return [int(decide(as_grasp(np.asarray(P[i], dtype=np.float64), np.asarray(N[i], dtype=np.float64), M[i]),
                       certify=False)[0]) for i in range(len(P))]


def _pair_agree(P, N, M):
    c1, d1, c2, d2 = _both(P, N, M)
    ref = _pair_exact(P, N, M)
    assert c1.tolist() == ref and c2.tolist() == ref
    assert (d1 >= d2).all()
    from closure.batch.numba_many import kernel_pair

    P, N = np.ascontiguousarray(P, dtype=np.float64), np.ascontiguousarray(N, dtype=np.float64)
    M = np.ascontiguousarray(np.broadcast_to(np.asarray(M, dtype=np.float64), P.shape[:2]))
    own, ok, bad = np.empty(len(P), dtype=np.int8), np.empty(len(P), dtype=bool), np.empty(len(P), dtype=bool)
    kernel_pair(P, N, M, own, ok, bad)
    assert own[ok].tolist() == np.array(ref)[ok].tolist()  # the compiled kernel alone, where it decided
    return ok


PAIRS3 = [n for n in family_names(contacts=2) if FAMILIES[n].dim == 3]


@pytest.mark.parametrize("family", PAIRS3)
def test_every_3d_pair_family(family):
    ok = _pair_agree(*cases(family, 0, 0, 200))
    if family.startswith("random"):
        assert ok.all()


def test_3d_pairs_hostile():
    rng = np.random.default_rng(21)
    P, N, M = cases("antipodal-3d-k2", 2, 0, 50)
    P2, N2, M2 = cases("marginal-3d-k2", 2, 0, 50)
    P, N, M = np.concatenate([P, P2]), np.concatenate([N, N2]), np.concatenate([M, M2])
    rows = [(P, N, M)]
    for what in range(3):  # 1-ulp changes of exactly marginal and antipodal rows
        p, n, m = P.copy(), N.copy(), M.copy()
        j, t = rng.integers(2, size=len(P)), rng.integers(3, size=len(P))
        idx = np.arange(len(P))
        if what == 0:
            p[idx, j, t] = np.nextafter(p[idx, j, t], rng.choice([-np.inf, np.inf], size=len(P)))
        elif what == 1:
            n[idx, j, t] = np.nextafter(n[idx, j, t], rng.choice([-np.inf, np.inf], size=len(P)))
        else:
            m[idx, j] = np.nextafter(m[idx, j], np.inf)
        rows.append((p, n, m))
    R, S = rng.standard_normal((50, 2, 3)), rng.standard_normal((50, 2, 3))
    for s in (2.0 ** 500, 2.0 ** -500, 2.0 ** -1040):
        rows += [(R * s, S, 0.5), (R, S * s, 0.5)]
    for mu in (0.0, 5e-324, 1e300):
        rows.append((R, S, mu))
    C = R.copy()
    C[::2, 1] = C[::2, 0]  # coincident points: the exact path
    rows.append((C, S, 0.5))
    for args in rows:
        _pair_agree(*args)
