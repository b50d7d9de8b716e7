"""Hostile 3-D pairs through the exact path (closure/core/pair.py): coincident contacts whose
normals are nearly antiparallel or whose cones nearly touch, extreme mu, power-of-two scales
(uniform and mixed within a row), subnormal coordinates, points 1e300 and 1e-300 apart.

Every row: `closure.check` answers with exact evidence (never ExactnessLimit or an internal
error), `closure.verify` accepts it, and `check_batch(on_invalid="code")` gives the same
verdicts, without a warning. ``python tests/test_pair_hostile.py SEED ROWS`` runs a larger sweep.
"""

from __future__ import annotations

import math
import sys
import time
import warnings

import numpy as np
import pytest

import closure
from closure.verdict import Verdict

EQ, NO = Verdict.EQUILIBRIUM, Verdict.NO_EQUILIBRIUM

#: mu per contact: frictionless, the least subnormal, below an ulp of 1, huge, ordinary
MUS = (0.0, 5e-324, 1e-17, 1e300, 2.0 ** -600, 1e16, 0.5, 1.0, 0.25)
#: angles (rad) off antiparallel
EPS = (1e-4, 1e-8, 1.8e-8, 1e-12, 1e-16, 1e-20, 1e-50, 1e-100, 1e-200, 1e-300, 5e-324, 0.0)
#: power-of-two scales of points and normals
SCALES = (0, 0, 500, -500, 1000, -1000, -1040, -1070, 900)


# -- known answers: each reproducer with its reason -------------------------------------------

KNOWN = [
    # coincident frictionless contacts 1e-8 rad off antiparallel: two rays not exactly opposite,
    # so the cones meet only at 0 (NO); the separating force is nearly perpendicular to both
    # normals (a float direction between them does not resolve the 1e-8 sliver)
    ("antiparallel_1e-8", [[0, 0, 0], [0, 0, 0]], [[1, 0, -1e-8], [-1, 0, 0]], [0.0, 0.0], NO),
    ("antiparallel_subnormal", [[0, 0, 0], [0, 0, 0]], [[1, 0, -5e-324], [-1, 0, 0]], [0.0, 0.0], NO),
    ("antiparallel_1e-300_far", [[1e300, 0, 0], [1e300, 0, 0]], [[1, 1e-300, 0], [-1, 0, 0]], [0.0, 0.0], NO),
    # exactly antiparallel and frictionless: the rays are opposite, an equilibrium
    ("antiparallel_exact", [[0, 0, 0], [0, 0, 0]], [[1, 0, 0], [-1, 0, 0]], [0.0, 0.0], EQ),
    # 1e-8 off antiparallel with mu 1e-17 at one contact: its cone (half-angle 1e-17) misses the ray
    ("antiparallel_thin_cone", [[0, 0, 0], [0, 0, 0]], [[1, 0, -1e-8], [-1, 0, 0]], [1e-17, 0.0], NO),
    # ... and with mu 1e-7 it holds the other ray: an equilibrium along n_1
    ("antiparallel_in_cone", [[0, 0, 0], [0, 0, 0]], [[1, 0, -1e-8], [-1, 0, 0]], [1e-7, 0.0], EQ),
    # a subnormal offset beside a point at 8e270: d lies just inside K_0 and -d just outside K_1
    # (by about 2^-1970 rad), so h_1 . d > 0 is needed in a window about 2^-4840 wide
    ("mixed_scale_far", [[0.0, -1e-323, 0.0], [8.452712498170644e270, 0.0, 0.0]],
     [[1.0, 0.5, 0.0], [-1.0, 0.0, 0.5]], [0.5, 0.5], NO),
    ("mixed_scale_2^1000", [[0.0, -5e-324, 0.0], [1.0715086071862673e301, 0.0, 0.0]],
     [[1.0, 0.5, 0.0], [-1.0, 0.0, 0.5]], [0.5, 0.5], NO),
    ("mixed_scale_mu_1", [[0.0, 0.0, 0.0], [8.452712498170644e270, 0.0, -5e-324]],
     [[1.0, 1.0, 0.0], [-1.0, 0.0, 1.0]], [1.0, 1.0], NO),
    ("mixed_scale_near", [[0.0, -1e-323, 0.0], [1.0, 0.0, 0.0]], [[1.0, 0.5, 0.0], [-1.0, 0.0, 0.5]], [0.5, 0.5], NO),
    # points 1e300 and 1e-300: d along the x axis, both normals along it: a squeeze
    ("far_apart_squeeze", [[1e-300, 0, 0], [1e300, 0, 0]], [[1, 0, 0], [-1, 0, 0]], [0.0, 0.0], EQ),
]


def _check_row(P, N, M):
    r = closure.check(P, N, M)
    assert r.certified and closure.verify(P, N, M, r.certificate), (P, N, M)
    return r.verdict


@pytest.mark.parametrize("name,P,N,M,verdict", KNOWN, ids=[k[0] for k in KNOWN])
def test_known_hostile_pairs(name, P, N, M, verdict):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert _check_row(P, N, M) == verdict
        codes = closure.check_batch(np.array([P], float), np.array([N], float), np.array([M]), on_invalid="code")
    assert int(codes[0]) == int(verdict)


def test_check_batch_decides_coincident_rows_without_the_search():
    # certify=False: the verdict of coincident contacts comes from the cones' angle alone
    from closure.contact import as_grasp
    from closure.core import pair

    g = as_grasp(*KNOWN[0][1:4])
    v, cert, _ = pair.decide(g, certify=False)
    assert v == NO and cert is None


# -- the hostile families ----------------------------------------------------------------------

def _unit(rng):
    if rng.integers(3) == 0:  # an axis, so that tiny offsets stay representable
        v = np.zeros(3)
        v[rng.integers(3)] = rng.choice([1.0, -1.0])
        return v
    v = rng.normal(size=3)
    return v / math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])


def _across(rng, n):
    """A unit vector across n (an axis across an axis where possible)."""
    if np.count_nonzero(n) == 1:
        v = np.zeros(3)
        v[(int(np.flatnonzero(n)[0]) + 1 + int(rng.integers(2))) % 3] = rng.choice([1.0, -1.0])
        return v
    v = np.cross(n, rng.normal(size=3))
    return v / math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])


def _ulps(rng, A, steps=2):
    A = A.copy()
    for _ in range(int(rng.integers(1, 3))):
        idx = tuple(int(rng.integers(s)) for s in A.shape)
        for _ in range(int(rng.integers(1, steps + 1))):
            A[idx] = np.nextafter(A[idx], rng.choice([np.inf, -np.inf]))
    return A


def _mu(rng):
    return np.array([rng.choice(MUS) for _ in range(2)]) if rng.integers(2) else np.full(2, rng.choice(MUS))


def _point(rng):
    kind = rng.integers(5)
    if kind == 0:
        return np.zeros(3)
    if kind == 1:
        return np.ldexp(rng.normal(size=3), int(rng.choice(SCALES)))
    if kind == 2:
        return rng.integers(-5, 6, size=3) * 2.0 ** -1074
    if kind == 3:
        return rng.choice([1e300, -1e300, 1e-300, 0.0, 1.0], size=3)
    return rng.integers(-3, 4, size=3).astype(float)


def _antiparallel(rng):
    """Coincident contacts, n_1 = -(n_0 turned by eps): nearly opposite rays or cones."""
    c = _point(rng)
    n0, p = _unit(rng), None
    p = _across(rng, n0)
    eps = float(rng.choice(EPS))
    n1 = -(math.cos(eps) * n0 + math.sin(eps) * p)
    N = np.array([n0, n1])
    if rng.integers(3) == 0:
        N = _ulps(rng, N)
    return np.array([c, c]), N, _mu(rng)


def _touching(rng):
    """Coincident contacts whose cones nearly touch: -n_1 at alpha_0 + alpha_1 from n_0."""
    c = _point(rng)
    M = np.array([rng.choice((0.5, 1.0, 0.25, 2.0, 1e-17, 1e16, 5e-324, 0.0, 3.0)) for _ in range(2)])
    n0 = _unit(rng)
    p = _across(rng, n0)
    ang = math.atan(M[0]) + math.atan(M[1]) + float(rng.choice([0.0, 0.0, 1e-16, -1e-16, 1e-9, -1e-9]))
    n1 = -(math.cos(ang) * n0 + math.sin(ang) * p)
    N = np.array([n0, n1])
    if rng.integers(2):
        N = _ulps(rng, N)
    return np.array([c, c]), N, M


def _mixed(rng):
    """Distinct points of mixed scales: a subnormal offset beside a far point, d near a cone's edge."""
    mu = float(rng.choice((0.5, 0.25, 1.0, 2.0, 0.1)))
    far = float(np.ldexp(rng.uniform(0.5, 1.0), int(rng.choice([0, 300, 600, 900, 1000, 1023, -500]))))
    tiny = float(rng.integers(-5, 6)) * 2.0 ** -1074 if rng.integers(3) else float(rng.choice([1e-300, -1e-300]))
    P = np.array([[0.0, tiny, 0.0], [far, 0.0, 0.0]])
    N = np.array([[1.0, mu, 0.0], [-1.0, 0.0, mu]])
    if rng.integers(2):
        N[1] = [-1.0, float(rng.choice([mu, -mu])), 0.0]
    if rng.integers(2):
        P, N = P[::-1].copy(), N[::-1].copy()
    perm = rng.permutation(3)
    P, N = P[:, perm], N[:, perm] * rng.choice([1.0, -1.0])
    if rng.integers(3) == 0:
        N = np.ldexp(N, int(rng.choice(SCALES)))
    return P, N, np.full(2, mu) if rng.integers(2) else np.array([mu, rng.choice(MUS)])


def _far_apart(rng):
    """One point at about 1e300, the other at about 1e-300 (or 2^+-1000); normals along the segment
    (antipodal, +-ulps) or random."""
    big, small = float(rng.choice([1e300, 2.0 ** 1000, 8.98e307])), float(rng.choice([1e-300, 2.0 ** -1000, 5e-324]))
    P = np.array([_unit(rng) * small, _unit(rng) * big])
    if rng.integers(2):
        P = P[::-1].copy()
    d = P[1] - P[0]
    s = float(rng.choice([1.0, -1.0]))
    N = np.array([s * d, -s * d]) if rng.integers(2) else np.array([_unit(rng), _unit(rng)])
    if rng.integers(2):
        N = _ulps(rng, N)
    return P, N, _mu(rng)


def _pool(rng):
    """Every coordinate from a pool of hostile values."""
    vals = np.array([0.0, 5e-324, -5e-324, 1e-300, -1e300, 1e300, 2.0 ** 1000, 2.0 ** -1000, 1.0, -1.0, 0.5, 3.0])
    P = rng.choice(vals, size=(2, 3))
    if rng.integers(3) == 0:
        P[1] = P[0]
    N = rng.choice(vals, size=(2, 3))
    N[~N.any(axis=1), 0] = 1.0
    return P, N, _mu(rng)


FAMILIES = {"antiparallel": _antiparallel, "touching": _touching, "mixed": _mixed,
            "far_apart": _far_apart, "pool": _pool}


def hostile_pairs(seed: int, n: int):
    """n rows (P (2, 3), N (2, 3), M (2,)) drawn from the families in turn, all valid input."""
    rng = np.random.default_rng(seed)
    names = list(FAMILIES)
    out = []
    while len(out) < n:
        name = names[len(out) % len(names)]
        P, N, M = FAMILIES[name](rng)
        if np.isfinite(P).all() and np.isfinite(N).all() and N.any(axis=1).all():
            out.append((name, P, N, M))
    return out


def sweep(rows):
    """(counts per family and verdict, number of failures); prints each failure."""
    counts, bad = {}, 0
    verdicts = []
    for name, P, N, M in rows:
        try:
            v = _check_row(P, N, M)
        except Exception as e:  # noqa: BLE001 - a sweep reports every kind of failure
            print("FAIL check", name, type(e).__name__, str(e)[:80], repr((P.tolist(), N.tolist(), M.tolist())))
            bad += 1
            v = None
        verdicts.append(v)
        key = (name, v.name if v is not None else "error")
        counts[key] = counts.get(key, 0) + 1
    P = np.stack([r[1] for r in rows])
    N = np.stack([r[2] for r in rows])
    M = np.stack([r[3] for r in rows])
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        codes = closure.check_batch(P, N, M, on_invalid="code")
    for w in caught:
        print("FAIL warning", w.category.__name__, w.message)
        bad += 1
    for i, v in enumerate(verdicts):
        if v is not None and int(codes[i]) != int(v):
            print("FAIL batch", rows[i][0], int(codes[i]), int(v), repr(tuple(x.tolist() for x in rows[i][1:])))
            bad += 1
    return counts, bad


@pytest.mark.parametrize("seed", [0, 1])
def test_seeded_hostile_pairs_are_certified_and_batch_agrees(seed):
    counts, bad = sweep(hostile_pairs(seed, 150))
    assert bad == 0
    assert {k[0] for k in counts} == set(FAMILIES)


if __name__ == "__main__":
    seed, n = int(sys.argv[1]), int(sys.argv[2])
    t = time.time()
    counts, bad = sweep(hostile_pairs(seed, n))
    for k in sorted(counts):
        print(k, counts[k])
    print(f"seed {seed}: rows {n} failures {bad} in {time.time() - t:.1f} s")
