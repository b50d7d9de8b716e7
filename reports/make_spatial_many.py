"""Rates and ExactnessLimit shares of closure.core.spatial_many (3-D, k >= 4) per family.

    python reports/make_spatial_many.py [N] [--no-verify]     (N grasps per family, default 200)

Prints one row per family: verdict counts, ExactnessLimit count, the paths that produced the
certificates, and the rate in grasps per CPU second (time.process_time: the machine is shared,
so wall time is inflated by other work). Every certificate is re-checked with closure.verify
(--no-verify: not, for the rate of the decision alone). Docs: docs/design.md, section "3-D grasps with four
or more contacts".
"""

from __future__ import annotations

import math
import re
import sys
import time
from collections import Counter

import numpy as np

from closure.contact import Grasp
from closure.core.spatial_many import decide
from closure.errors import ExactnessLimit
from closure.testing.generators import case


def _grasp(P, N, M):
    P, N = np.asarray(P, dtype=float), np.asarray(N, dtype=float)
    M = np.broadcast_to(np.asarray(M, dtype=float), (len(P),)).copy()
    return Grasp(P, N, M)


def random_k(k):
    def make(rng, i):
        P = rng.standard_normal((k, 3))
        return P, -P + 0.9 * rng.standard_normal((k, 3)), rng.uniform(0.1, 1.0, k)
    return make


def sphere_k(k):
    def make(rng, i):
        P = rng.standard_normal((k, 3))
        P = P / np.sqrt((P * P).sum(axis=1))[:, None]
        return P, -P, rng.uniform(0.1, 1.0, k)
    return make


def plus_finger(family):
    def make(rng, i):
        P, N, M = case(family, 7, i)
        p = rng.integers(-16, 17, 3) / 4.0
        n = rng.integers(-3, 4, 3)
        if not n.any():
            n[0] = 1
        return np.vstack([P, p]), np.vstack([N, n]), np.r_[M, rng.choice([0.25, 0.5, 1.0])]
    return make


def marginal_plus_finger(rng, i):
    P, N, M = case("marginal-3d", 7, i)
    p = rng.integers(-16, 17, 3) / 4.0
    n = rng.integers(-3, 4, 3)
    if not n.any():
        n[0] = 1
    return np.vstack([P, p]), np.vstack([N, n]), np.r_[M, rng.choice([0.25, 0.5, 1.0])]


def frictionless_4(rng, i):
    P = rng.standard_normal((4, 3))
    return P, -P + 0.5 * rng.standard_normal((4, 3)), 0.0


def coplanar_k(k):
    def make(rng, i):
        P = np.c_[rng.integers(-16, 17, (k, 2)) / 4.0, np.zeros(k)]
        N = rng.integers(-3, 4, (k, 3)).astype(float)
        N[~N.any(axis=1), 2] = 1.0
        return P, N, rng.choice([0.0, 0.25, 0.5, 1.0], k)
    return make


def parallel_k(k):
    def make(rng, i):
        n = rng.integers(-3, 4, 3).astype(float)
        if not n.any():
            n[2] = 1.0
        P = rng.integers(-16, 17, (k, 3)) / 4.0
        N = np.array([rng.choice([1.0, -1.0]) * rng.integers(1, 4) * n for _ in range(k)])
        return P, N, rng.choice([0.0, 0.25, 0.5, 1.0])
    return make


FAMILIES = {
    "random-k4": random_k(4), "random-k5": random_k(5), "random-k6": random_k(6),
    "sphere-k4": sphere_k(4), "sphere-k5": sphere_k(5), "sphere-k6": sphere_k(6),
    "marginal3+finger": marginal_plus_finger,
    "near-marginal3+finger": plus_finger("near-marginal-3d"),
    "tangent-plane3+finger": plus_finger("tangent-plane-3d"),
    "coincident3+finger": plus_finger("coincident-3d"),
    "frictionless-k4": frictionless_4,
    "coplanar-k4": coplanar_k(4), "coplanar-k5": coplanar_k(5),
    "parallel-k4": parallel_k(4), "parallel-k5": parallel_k(5),
}


def main(n=200, seed=0, verify=True):
    import closure

    verify = closure.verify if verify else None
    print(f"{'family':18} {'N':>4} {'FC':>4} {'EQ':>4} {'NO':>4} {'limit':>5} {'grasps/s':>9}  paths")
    for name, make in FAMILIES.items():
        rng = np.random.default_rng([seed, sum(map(ord, name))])
        grasps = [_grasp(*make(rng, i)) for i in range(n)]
        verdicts, paths = Counter(), Counter()
        bad = 0
        t0 = time.process_time()
        for g in grasps:
            try:
                v, cert, d = decide(g)
            except ExactnessLimit:
                verdicts["limit"] += 1
                continue
            verdicts[v.name] += 1
            paths[re.sub(r"\[[^]]*\]", "", d["path"])] += 1
            if verify is not None and not verify(g, certificate=cert):
                bad += 1
        cpu = time.process_time() - t0
        rate = n / cpu if cpu > 0 else math.inf
        print(f"{name:18} {n:4d} {verdicts['FORCE_CLOSURE']:4d} {verdicts['EQUILIBRIUM']:4d} "
              f"{verdicts['NO_EQUILIBRIUM']:4d} {verdicts['limit']:5d} {rate:9.1f}  "
              + ", ".join(f"{p} {c}" for p, c in paths.most_common())
              + (f"  UNVERIFIED {bad}" if bad else ""))
        sys.stdout.flush()


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if a != "--no-verify"]
    main(int(args[0]) if args else 200, verify="--no-verify" not in sys.argv)
