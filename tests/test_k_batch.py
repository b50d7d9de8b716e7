"""check_batch on (N, k, d) grasps, k != 3: codes equal to closure.check's row for row."""

from __future__ import annotations

import numpy as np
import pytest

import closure


def _planar_rows(rng, n, k):
    """Random, collinear, coincident, parallel and exactly aimed (marginal) planar rows."""
    P = rng.integers(-6, 7, size=(n, k, 2)) / 2
    N = rng.integers(-3, 4, size=(n, k, 2)).astype(float)
    N[~N.any(axis=2)] = [1.0, 0.0]
    M = rng.choice([0.0, 0.25, 0.5, 1.0], size=(n, k))
    q = n // 6
    P[:q, :, 1] = 2 * P[:q, :, 0] - 1  # collinear
    P[q:2 * q, 1:] = P[q:2 * q, :1]  # coincident
    N[2 * q:3 * q] = N[2 * q:3 * q, :1] * rng.choice([1.0, -1.0], size=(q, k, 1))  # parallel
    # aimed: contact 0's edge (mu = 1/2) exactly along the segment to contact 1
    d = P[3 * q:4 * q, 1] - P[3 * q:4 * q, 0]
    N[3 * q:4 * q, 0] = d - np.stack([-d[:, 1], d[:, 0]], axis=1) / 2
    M[3 * q:4 * q, 0] = 0.5
    N[~N.any(axis=2)] = [1.0, 0.0]
    P[4 * q:5 * q] += rng.standard_normal((q, k, 2)) * 1e-3  # full mantissas
    return P, N, M


@pytest.mark.parametrize("k", [2, 4, 5, 6, 9])
def test_planar_batch_equals_check(k):
    rng = np.random.default_rng(k)
    P, N, M = _planar_rows(rng, 600 if k < 9 else 120, k)
    codes, decided = closure.check_batch(P, N, M, return_filter=True)
    ref = [int(closure.check(P[i], N[i], M[i]).verdict) for i in range(len(P))]
    assert codes.tolist() == ref
    assert decided.mean() > 0.5  # the kernel decides most rows


def test_batch_k_shapes_and_invalid_rows():
    P = np.array([[[1.0, 0.0], [-1.0, 0.0]]] * 3)
    N = np.array([[[-1.0, 0.0], [1.0, 0.0]]] * 3)
    assert closure.check_batch(P, N, 0.5).tolist() == [int(closure.Verdict.FORCE_CLOSURE)] * 3
    assert closure.check_batch(P, N, [0.5, 0.0, 0.5]).tolist() == [2, 1, 2]
    assert closure.check_batch(P, N, np.full((3, 2), 0.5)).tolist() == [2] * 3
    with pytest.raises(closure.InvalidGrasp, match=r"mu has shape \(3, 3\).*\(N, 2\)"):
        closure.check_batch(P, N, np.full((3, 3), 0.5))
    with pytest.raises(closure.InvalidGrasp, match=r"\(N, k, 2\).*2 <= k <= 16"):
        closure.check_batch(np.zeros((3, 17, 2)), np.ones((3, 17, 2)), 0.5)
    bad = N.copy()
    bad[1, 0] = 0.0
    assert closure.check_batch(P, bad, 0.5, on_invalid="code").tolist() == [2, closure.INVALID, 2]
    with pytest.raises(closure.InvalidGrasp, match="row 1"):
        closure.check_batch(P, bad, 0.5)


def test_batch_two_contacts_3d_equals_check():
    rng = np.random.default_rng(5)
    P = rng.integers(-2, 3, size=(200, 2, 3)).astype(float)
    N = rng.integers(-2, 3, size=(200, 2, 3)).astype(float)
    N[~N.any(axis=2)] = [0.0, 0.0, 1.0]
    N[::4, 0] = P[::4, 1] - P[::4, 0]
    N[::4, 1] = P[::4, 0] - P[::4, 1]
    N[~N.any(axis=2)] = [0.0, 0.0, 1.0]
    P[::7, 1] = P[::7, 0] + 1.0
    M = rng.choice([0.0, 0.5, 1.0], size=200)
    codes = closure.check_batch(P, N, M)
    assert codes.tolist() == [int(closure.check(P[i], N[i], M[i]).verdict) for i in range(200)]
    assert int(closure.Verdict.FORCE_CLOSURE) not in codes.tolist()


def test_batch_3d_pairs_with_full_mantissas_and_marginal_rows_equal_check():
    rng = np.random.default_rng(8)
    P, N = rng.normal(size=(300, 2, 3)), rng.normal(size=(300, 2, 3))
    N[::2, 0] = P[::2, 1] - P[::2, 0] + rng.normal(size=(150, 3)) * 0.3
    N[::2, 1] = P[::2, 0] - P[::2, 1] + rng.normal(size=(150, 3)) * 0.3
    M = rng.uniform(0.0, 1.0, size=(300, 2))
    # exactly marginal: d = (1, 0, 1) on the edge of a 45-degree cone about the z axis
    P[::5] = [[0.0, 0.0, 0.0], [1.0, 0.0, 1.0]]
    N[::5] = [[0.0, 0.0, 1.0], [-1.0, 0.0, -1.0]]
    M[::5] = [1.0, 0.5]
    codes, decided = closure.check_batch(P, N, M, return_filter=True)
    assert codes.tolist() == [int(closure.check(P[i], N[i], M[i]).verdict) for i in range(300)]
    assert codes[0] == int(closure.Verdict.EQUILIBRIUM) and decided.mean() > 0.9
