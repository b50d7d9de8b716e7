"""check_batch equals closure.check row for row, on every kind of input."""

import numpy as np
import pytest
from cases_known import CASES
from conftest import KERNELS
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from strategies import grasps

import closure
from closure.batch.driver import INVALID


def reference(P, N, M):
    out = []
    for k in range(len(P)):
        try:
            out.append(int(closure.check(P[k], N[k], M[k]).verdict))
        except closure.ExactnessLimit:
            out.append(None)
    return out


def assert_equal_rows(P, N, M, **kw):
    codes, decided = closure.check_batch(P, N, M, return_filter=True, **kw)
    ref = reference(P, N, np.broadcast_to(np.asarray(M, dtype=float), (len(P), 3)))  # M scalar or (N, 3)
    for k, r in enumerate(ref):
        if r is not None:
            assert codes[k] == r, (k, P[k], N[k], codes[k], r)
    return codes, decided


@pytest.mark.parametrize("d", [2, 3])
def test_random_rows_equal_and_mostly_filtered(d):
    rng = np.random.default_rng(11 + d)
    P, N = rng.standard_normal((400, 3, d)), rng.standard_normal((400, 3, d))
    mu = rng.uniform(0, 1.2, (400, 3))
    codes, decided = assert_equal_rows(P, N, mu)
    assert decided.mean() > 0.9
    assert set(np.unique(codes)) <= {0, 1, 2}


def test_known_cases_equal():
    for d in (2, 3):
        cs = [c for c in CASES if len(c[1][0]) == d]
        P = np.array([c[1] for c in cs], dtype=float)
        N = np.array([c[2] for c in cs], dtype=float)
        M = np.array([np.broadcast_to(np.asarray(c[3], dtype=float), 3) for c in cs])
        codes = closure.check_batch(P, N, M)
        assert list(codes) == [int(c[4]) for c in cs]


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(grasps(d=2), min_size=1, max_size=8), st.lists(grasps(d=3), min_size=1, max_size=8))
def test_degenerate_families_equal(g2, g3):
    for gs in (g2, g3):
        P = np.array([g[0] for g in gs])
        N = np.array([g[1] for g in gs])
        M = np.array([np.broadcast_to(np.asarray(g[2], dtype=float), 3) for g in gs])
        assert_equal_rows(P, N, M)


def test_chunk_boundaries_empty_and_single():
    rng = np.random.default_rng(5)
    P, N = rng.standard_normal((37, 3, 3)), rng.standard_normal((37, 3, 3))
    full = closure.check_batch(P, N, 0.5)
    for chunk in (1, 2, 7, 36, 37, 1000):
        assert np.array_equal(closure.check_batch(P, N, 0.5, chunk=chunk), full)
    assert closure.check_batch(np.zeros((0, 3, 3)), np.zeros((0, 3, 3)), 0.5).shape == (0,)
    one = closure.check_batch(P[:1], N[:1], 0.5)
    assert one.dtype == np.int8 and one[0] == closure.check(P[0], N[0], 0.5).verdict


def test_mu_forms():
    rng = np.random.default_rng(6)
    P, N = rng.standard_normal((20, 3, 2)), rng.standard_normal((20, 3, 2))
    a = closure.check_batch(P, N, 0.5)
    assert np.array_equal(a, closure.check_batch(P, N, np.full(20, 0.5)))
    assert np.array_equal(a, closure.check_batch(P, N, np.full((20, 3), 0.5)))


def test_bad_input():
    P = np.zeros((4, 3, 3))
    N = np.ones((4, 3, 3))
    N[2, 1] = 0.0
    with pytest.raises(closure.InvalidGrasp, match=r"row 2: normals\[1\]"):
        closure.check_batch(P + np.arange(3)[None, :, None] * [1, 0, 0], N, 0.5)
    codes = closure.check_batch(P + np.arange(3)[None, :, None] * [1, 0, 0], N, 0.5, on_invalid="code")
    assert codes[2] == INVALID and (codes[[0, 1, 3]] != INVALID).all()
    with pytest.raises(closure.InvalidGrasp, match="ragged"):
        closure.check_batch([[[0, 0], [1, 0], [0, 1]], [[0, 0, 0], [1, 0, 0], [0, 1, 0]]],
                            [[[1, 0], [0, 1], [1, 1]], [[1, 0, 0], [0, 1, 0], [1, 1, 0]]], 0.5)
    with pytest.raises(closure.InvalidGrasp, match=r"\(N, k, 2\).*2 <= k <= 16"):
        closure.check_batch(np.zeros((4, 1, 3)), np.ones((4, 1, 3)), 0.5)
    with pytest.raises(closure.InvalidGrasp, match="mu has shape"):
        closure.check_batch(np.zeros((4, 3, 3)), np.ones((4, 3, 3)), np.ones(5))
    mu = np.full(4, 0.5)
    mu[3] = np.nan
    with pytest.raises(closure.InvalidGrasp, match="row 3"):
        closure.check_batch(P + np.arange(3)[None, :, None] * [1, 0, 0], np.ones((4, 3, 3)), mu)
    with pytest.raises(closure.InvalidArgument, match="on_invalid"):
        closure.check_batch(P, np.ones((4, 3, 3)), 0.5, on_invalid="skip")


@pytest.mark.numba
@pytest.mark.parametrize("d", [2, 3])
def test_numba_and_numpy_kernels_agree(d):
    rng = np.random.default_rng(21 + d)
    P, N = rng.standard_normal((3000, 3, d)), rng.standard_normal((3000, 3, d))
    mu = rng.choice([0.0, 0.25, 0.5, 1.0], size=(3000, 3))
    a, da = closure.check_batch(P, N, mu, kernel="numba", return_filter=True)
    b, db = closure.check_batch(P, N, mu, kernel="numpy", return_filter=True)
    assert np.array_equal(a, b)
    assert da.mean() > 0.3 and db.mean() > 0.3  # frictionless 2-D rows go to the exact path
    # near-degenerate rows: the numpy filter hands them to the exact path; the compiled kernel's
    # double-double stage decides most 3-D ones (collinear contacts); verdicts still equal
    Q = np.round(P * 4) / 4
    Q[:, 2] = (Q[:, 0] + Q[:, 1]) / 2  # collinear contacts
    from closure.batch.driver import prepare_stages

    prepare_stages()  # else the stages wait until the exact path has paid for their compile
    a, da = closure.check_batch(Q[:200], N[:200], 0.5, kernel="numba", return_filter=True)
    b, db = closure.check_batch(Q[:200], N[:200], 0.5, kernel="numpy", return_filter=True)
    assert np.array_equal(a, b) and not db.any()
    assert da.mean() > (0.5 if d == 3 else -1)


def test_unknown_kernel():
    with pytest.raises(closure.InvalidArgument, match="kernel is 'gpu'"):
        closure.check_batch(np.zeros((1, 3, 2)), np.ones((1, 3, 2)), 0.5, kernel="gpu")


def _ulp_moved(rng, A, k=3):
    steps = rng.integers(-k, k + 1, size=A.shape)
    out = A.copy()
    for s in range(1, k + 1):
        out = np.where(np.abs(steps) >= s, np.nextafter(out, np.where(steps < 0, -np.inf, np.inf)), out)
    return out


def test_near_degenerate_2d_rows_equal():
    # small-integer grasps are often exactly marginal (cone edges concurrent, a row exactly zero
    # on a candidate); moved by a few ulps they sit next to the relative error bounds of the kernel
    rng = np.random.default_rng(8)
    P = rng.integers(-3, 4, size=(300, 3, 2)).astype(float)
    N = rng.integers(-2, 3, size=(300, 3, 2)).astype(float)
    N[np.all(N == 0, axis=2)] = [1.0, 0.0]
    M = rng.choice([0.5, 1.0, 2.0], size=(300, 3))
    exact, _ = assert_equal_rows(P, N, M)
    moved, decided = assert_equal_rows(_ulp_moved(rng, P), _ulp_moved(rng, N), M)
    assert 0 < decided.mean() < 1  # both the float path and the exact path decide rows here


@pytest.mark.parametrize("scale", [2.0 ** -400, 1e-150, 1e150, 2.0 ** 400])
def test_scaled_rows_equal(scale):
    # the kernel's relative bounds hold only inside [2^-300, 2^300]: outside, rows go to the exact path
    rng = np.random.default_rng(9)
    for d in (2, 3):
        P, N = rng.standard_normal((40, 3, d)) * scale, rng.standard_normal((40, 3, d))
        assert_equal_rows(P, N, 0.5)


def test_huge_and_tiny_rows_decided_by_the_filter():
    # exact power-of-two rescaling brings them back inside the kernel's bounds
    rng = np.random.default_rng(10)
    for d in (2, 3):
        P, N = rng.standard_normal((200, 3, d)), rng.standard_normal((200, 3, d))
        base = closure.check_batch(P, N, 0.5)
        for s in (1e150, 1e-150, 2.0 ** 600):
            for kernel in KERNELS:
                codes, decided = closure.check_batch(P * s, N / s, 0.5, return_filter=True, kernel=kernel)
                assert decided.mean() > 0.9
                # scaling by a non-power of two rounds the inputs, so compare with the scalar check
                for k in range(0, 200, 40):
                    assert codes[k] == closure.check(P[k] * s, N[k] / s, 0.5).verdict
        codes = closure.check_batch(P * 2.0 ** 600, N * 2.0 ** -600, 0.5)
        assert np.array_equal(codes, base)  # exact scaling: the same verdicts


def _exact_planar_rows(c, n, mu):
    """The planar point-test rows of `_rows_2d`, in Fractions: row 2i + h of contact i is the
    edge normal mu n - (+-1) perp(n), perp(x, y) = (-y, x), dotted with the other contacts'
    offsets, at the columns COORD[i] (column 2 - i stays zero)."""
    from fractions import Fraction as Fr

    from closure.batch.numba_kernel import COORD

    c = [[Fr(x) for x in r] for r in c]
    n = [[Fr(x) for x in r] for r in n]
    H = [[Fr(0)] * 3 for _ in range(6)]
    for i in range(3):
        others = [t for t in range(3) if t != i]
        for h, sg in enumerate((1, -1)):
            ex, ey = Fr(mu[i]) * n[i][0] + sg * n[i][1], Fr(mu[i]) * n[i][1] - sg * n[i][0]
            for q, other in enumerate(others):
                H[2 * i + h][COORD[i, q]] = ex * (c[other][0] - c[i][0]) + ey * (c[other][1] - c[i][1])
    return H


@pytest.mark.numba
def test_planar_rows_own_minor_has_the_orientation_sign():
    # the lane point test takes sign(m_i) from the orientation o: m_i = 2 mu_i |n_i|^2 o exactly
    from fractions import Fraction as Fr

    from closure.batch.numba_kernel import _rows_2d

    rng = np.random.default_rng(12)
    H, He = np.zeros((6, 3)), np.zeros((6, 3))
    for _ in range(50):
        c, n, mu = rng.standard_normal((3, 2)), rng.standard_normal((3, 2)), rng.uniform(0.1, 2, 3)
        X = _exact_planar_rows(c, n, mu)
        assert _rows_2d(c, n, mu, H, He)
        assert np.allclose(H, np.array(X, dtype=float), rtol=1e-12, atol=0)  # the kernel's rows are these
        e = [[Fr(x) for x in r] for r in c]
        o = (e[1][0] - e[0][0]) * (e[2][1] - e[0][1]) - (e[1][1] - e[0][1]) * (e[2][0] - e[0][0])
        for i in range(3):
            z = 2 - i
            t1, t2 = (z + 1) % 3, (z + 2) % 3
            m = X[2 * i][t1] * X[2 * i + 1][t2] - X[2 * i][t2] * X[2 * i + 1][t1]
            assert m == 2 * Fr(mu[i]) * (Fr(n[i, 0]) ** 2 + Fr(n[i, 1]) ** 2) * o


@pytest.mark.numba
def test_cross_candidate_table_is_exact():
    # X = H[a] x H[b] and the siblings' values, as the table writes them, on integer rows
    # with the structural zeros (row r is zero at column 2 - r // 2)
    from closure.batch.numba_kernel import CROSS

    rng = np.random.default_rng(13)
    for _ in range(20):
        H = rng.integers(-9, 10, size=(6, 3)).astype(object)
        for r in range(6):
            H[r, 2 - r // 2] = 0
        for a, b, k, zi, zj, sxi, axi, bxi, sxj, axj, bxj, sa, sb, _ in CROSS:
            X = np.cross(H[a], H[b])
            assert X[zi] == sxi * H[a, axi] * H[b, bxi] and X[zj] == sxj * H[a, axj] * H[b, bxj]
            own_i, own_j = a // 2, b // 2
            m_i = np.cross(H[2 * own_i], H[2 * own_i + 1])[zi]
            m_j = np.cross(H[2 * own_j], H[2 * own_j + 1])[zj]
            assert np.dot(H[a ^ 1], X) == sa * H[b, zi] * m_i
            assert np.dot(H[b ^ 1], X) == sb * H[a, zj] * m_j
            assert k not in (own_i, own_j) and X[2 - k] == np.cross(H[a], H[b])[2 - k]


def test_mixed_rows_across_lanes_and_blocks():
    # every kind of row the lane path hands to the scalar path, scattered over lane and block
    # boundaries (LANES 128, BLOCK 2048), with on_invalid="code"
    rng = np.random.default_rng(14)
    n = 2 * 2048 + 77
    P, N = rng.standard_normal((n, 3, 2)), rng.standard_normal((n, 3, 2))
    M = rng.uniform(0.2, 1.0, (n, 3))
    kinds = rng.integers(0, 6, n)
    P[kinds == 1, 2] = (P[kinds == 1, 0] + P[kinds == 1, 1]) / 2  # collinear (often exactly)
    M[kinds == 2, 1] = 0.0  # frictionless contact
    P[kinds == 3] *= 1e200  # huge: rescaled
    N[kinds == 4, 0] = 0.0  # zero normal: invalid
    M[kinds == 5, 2] = np.nan  # invalid
    codes, decided = closure.check_batch(P, N, M, on_invalid="code", return_filter=True)
    assert (codes[kinds >= 4] == INVALID).all() and (codes[kinds < 4] != INVALID).all()
    assert decided[kinds == 0].all() and decided[kinds == 3].mean() > 0.9
    for k in np.flatnonzero(kinds < 4)[::7]:
        assert codes[k] == closure.check(P[k], N[k], M[k]).verdict, k
