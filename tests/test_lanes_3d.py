"""kernel_3d's lanes change nothing: codes, ok, bad and zk equal those of `_one_3d` run row by row
(the kernel's row loop as it was before the lanes), on random rows, every 3-D generator family, the
bench workloads and hostile values."""

import numpy as np
import pytest

import closure
from closure.studies.bench import workload
from closure.testing.generators import FAMILIES, cases, family_names

pytestmark = pytest.mark.numba

nb = pytest.importorskip("closure.batch.numba_kernel")
numba = pytest.importorskip("numba")


@numba.njit  # not cached: numba's cache would not see an edit of `_one_3d` (another file's function)
def _rows_one_at_a_time(P, N, M, codes, ok, bad, zk):
    """kernel_3d's row loop without the lanes: `_one_3d` per row, then the rescaled attempt."""
    H, He, sg, strict, u, ue, v, ve, nz, W, We, d, de = nb._workspace()
    cs, ns = np.empty((3, 3)), np.empty((3, 3))
    for k in range(P.shape[0]):
        bad[k] = nb._invalid(P[k], N[k], M[k])
        zk[k] = 0
        if bad[k]:
            codes[k], ok[k] = -2, False
            continue
        c, nk = P[k], N[k]
        for attempt in range(2):
            code, good, z = nb._one_3d(c, nk, M[k], H, He, sg, strict, u, ue, v, ve, nz, W, We, d, de)
            if good or attempt == 1 or not nb._rescaled_row(P[k], N[k], cs, ns):
                break
            c, nk = cs, ns
        codes[k], ok[k], zk[k] = code, good, z


def _outputs(fn, P, N, M):
    n = len(P)
    out = (np.full(n, 99, np.int8), np.zeros(n, np.bool_), np.ones(n, np.bool_), np.full(n, 99, np.int8))
    fn(P, N, M, *out)
    return out


def assert_same(P, N, M):
    """The lanes' outputs equal the row loop's, every row; returns the row loop's ok."""
    P, N, M = (np.ascontiguousarray(a, dtype=np.float64) for a in (P, N, M))
    got, want = _outputs(nb.kernel_3d, P, N, M), _outputs(_rows_one_at_a_time, P, N, M)
    for name, g, w in zip(("codes", "ok", "bad", "zk"), got, want):
        diff = np.flatnonzero(g != w)
        assert diff.size == 0, (name, diff[:5], P[diff[0]], N[diff[0]], M[diff[0]], g[diff[0]], w[diff[0]])
    return want[1]


def _mu(M, n):
    return np.broadcast_to(np.asarray(M, dtype=np.float64), (n, 3)) if np.ndim(M) < 2 else M


@pytest.mark.parametrize("n", [0, 1, 2, 127, 128, 129, 1000, 5000])
def test_random_rows(n):
    rng = np.random.default_rng(n)
    P, N = rng.standard_normal((n, 3, 3)), rng.standard_normal((n, 3, 3))
    M = rng.uniform(0.0, 1.5, (n, 3))
    assert assert_same(P, N, M).all() or n == 0


@pytest.mark.parametrize("family", [f for f in family_names((3,)) if FAMILIES[f].dim == 3])
def test_every_3d_family(family):
    P, N, M = cases(family, 5, 0, 300)
    assert_same(P, N, M)


@pytest.mark.parametrize("name", ["3d-random", "cube", "near-degenerate"])
def test_bench_workloads(name):
    P, N, M = workload(name, 100 if name == "near-degenerate" else 50_000, 3)
    ok = assert_same(P, N, _mu(M, len(P)))
    assert name == "near-degenerate" or ok.mean() > 0.999


def _hostile(rng, n):
    """Rows from the random, cube and degenerate families, then moved: one coordinate by one ulp,
    scaled by 2^+-500 or into subnormals, with mu 0, 5e-324 or 1e300, NaN, inf, a negative mu, a
    zero normal or a repeated contact; every kind next to every other across lanes."""
    parts = [workload("3d-random", n, 7), workload("cube", n, 8)]
    for fam in ("marginal-3d", "tangent-plane-3d", "parallel-3d", "coincident-3d", "collinear-3d"):
        parts.append(cases(fam, 9, 0, n // 8))
    P = np.concatenate([p[0] for p in parts])
    N = np.concatenate([p[1] for p in parts])
    M = np.concatenate([_mu(p[2], len(p[0])) for p in parts])
    order = rng.permutation(len(P))
    P, N, M = P[order].copy(), N[order].copy(), M[order].copy()
    m = len(P)
    kind = rng.integers(0, 14, m)
    idx = np.arange(m)
    for k in np.flatnonzero(kind == 1):  # one ulp, up or down
        a, b = rng.integers(0, 3, 2)
        A = P if rng.integers(0, 2) else N
        A[k, a, b] = np.nextafter(A[k, a, b], np.inf if rng.integers(0, 2) else -np.inf)
    P[kind == 2] *= 2.0 ** 500
    P[kind == 3] *= 2.0 ** -500
    N[kind == 4, rng.integers(0, 3)] *= 2.0 ** rng.choice([-500, 500])
    P[kind == 5] *= 2.0 ** -1060  # subnormal points
    N[kind == 6, 0] *= 2.0 ** -1070  # a subnormal normal
    M[kind == 7, rng.integers(0, 3)] = rng.choice([0.0, 5e-324, 1e300])
    M[kind == 8] = rng.choice([0.0, 5e-324, 1e300], size=(int((kind == 8).sum()), 3))
    sel = idx[kind == 9]
    P[sel, rng.integers(0, 3, sel.size), rng.integers(0, 3, sel.size)] = rng.choice([np.nan, np.inf, -np.inf], sel.size)
    sel = idx[kind == 10]
    N[sel, rng.integers(0, 3, sel.size), rng.integers(0, 3, sel.size)] = rng.choice([np.nan, np.inf], sel.size)
    sel = idx[kind == 11]
    M[sel, rng.integers(0, 3, sel.size)] = rng.choice([-0.5, -0.0, np.nan, np.inf], sel.size)
    N[kind == 12, 1] = 0.0  # a zero normal
    sel = idx[kind == 13]
    P[sel, 2] = P[sel, 0]  # a repeated contact
    return P, N, M, kind


def test_hostile_rows():
    rng = np.random.default_rng(20)
    P, N, M, kind = _hostile(rng, 4000)
    ok = assert_same(P, N, M)
    assert ok[kind == 0].mean() > 0.5 and not ok[(kind == 9) | (kind == 10)].any()


def test_near_zero_values_one_ulp_apart():
    # exactly marginal rows and their one-ulp neighbours: the certain/unsure boundary of every sign
    P, N, M = cases("marginal-3d", 11, 0, 200)
    rows = [(P, N, M)]
    for s in (np.inf, -np.inf):
        for A in ("P", "N"):
            Q, R = P.copy(), N.copy()
            T = Q if A == "P" else R
            T[:, 1, 0] = np.nextafter(T[:, 1, 0], s)
            rows.append((Q, R, M))
    assert_same(*(np.concatenate(x) for x in zip(*rows)))


def test_check_batch_layouts_and_dtypes(monkeypatch):
    # what the kernel sees after check_batch's conversion: float32, read-only, Fortran order, and
    # N not a multiple of LANES; decided rows and codes as the row loop gives them. The double-double
    # stage after the kernel is held back (as before its compile has paid), so that `decided` is the
    # kernel's own mask whatever ran before in this process
    from closure.batch import driver

    monkeypatch.setattr(driver, "_DD_READY", set())
    monkeypatch.setattr(driver, "_DD_SPENT", {"dd": 0.0, "collinear": 0.0})
    monkeypatch.setattr(driver, "_would_compile", lambda fn, args: True)
    rng = np.random.default_rng(21)
    P, N, M, _ = _hostile(rng, 300)
    n = 1000 + 77
    P, N, M = P[:n], N[:n], M[:n]
    good = np.isfinite(P).all(axis=(1, 2)) & np.isfinite(N).all(axis=(1, 2)) & np.isfinite(M).all(axis=1)
    good &= (M >= 0).all(axis=1) & (N != 0).any(axis=2).all(axis=1)
    P, N, M = P[good], N[good], M[good]
    ro = [a.copy() for a in (P, N, M)]
    for a in ro:
        a.setflags(write=False)
    with np.errstate(over="ignore"):  # rows scaled by 2^500 overflow to inf in float32: invalid rows
        f32 = (P.astype(np.float32), N.astype(np.float32), M.astype(np.float32))
    for args in [f32, tuple(ro), (np.asfortranarray(P), np.asfortranarray(N), M)]:
        Pf, Nf, Mf = (np.ascontiguousarray(a, dtype=np.float64) for a in args)
        codes, ok, bad, _ = _outputs(_rows_one_at_a_time, Pf, Nf, Mf)
        got, decided = closure.check_batch(*args, return_filter=True, on_invalid="code")
        assert np.array_equal(decided, ok & ~bad)
        assert np.array_equal(got[decided], codes[decided])


def test_one_row_and_empty():
    P, N, M = workload("3d-random", 3, 0)
    for k in range(3):
        assert_same(P[k:k + 1], N[k:k + 1], M[k:k + 1])
    assert_same(P[:0], N[:0], M[:0])


def test_queues_hold_a_block_more_than_they_keep():
    # kernel_3d classifies a block of LANES rows only while each queue holds fewer than LANES
    assert nb.QUEUE >= 2 * nb.LANES
