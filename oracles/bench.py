"""Oracle benchmark: grasps per second for each oracle and each SOCP path, side by side.

    python -m oracles.bench [--n 200] [--seed 0] [--json FILE]

Workloads: 3-D and 2-D random grasps (points and normals standard normal,
mu = 0.5). Every method runs on the same sample in one process; the table
gives grasps per second, the ratio to the direct Clarabel SOCP path, and
how each answer relates to the certified verdict of closure.check:
agree, UNKNOWN, expected (allowed by the oracle's declared approximation)
or wrong.
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
import time

import numpy as np

import oracles
from closure.api import check
from closure.verdict import Verdict

#: closure.check, then every oracle of the registry, the cvxpy path also with a model compiled per grasp
#: (the opt-in peer conventions are timed in reports/peers.md)
METHODS = ["closure.check"] + [m for name in oracles.available() if name not in oracles.registry.OPT_IN
                               for m in ((name, "socp-cvxpy-fresh") if name == "socp-cvxpy" else (name,))]


def _call(name):
    if name == "closure.check":
        return check
    if name == "socp-cvxpy-fresh":
        return lambda p, n, mu: oracles.socp.check(p, n, mu, path="cvxpy-fresh")
    return oracles.get(name)


def _relation(name, verdict, truth, dim):
    """agree, unknown, expected (allowed by the oracle's declared approximation) or wrong; a
    binary convention is compared on "force closure or not" only (never expected here)."""
    if name == "closure.check" or verdict == truth:
        return "agree"
    if verdict == Verdict.UNKNOWN:
        return "unknown"
    m = oracles.describe("socp-cvxpy" if name == "socp-cvxpy-fresh" else name)
    if m.approximation == "binary":
        return "agree" if (verdict == Verdict.FORCE_CLOSURE) == (truth == Verdict.FORCE_CLOSURE) else "wrong"
    if m.approximation == "inner" and m.applies(dim) and verdict != Verdict.FORCE_CLOSURE and truth >= verdict:
        return "expected"
    if m.approximation == "outer" and m.applies(dim) and verdict != Verdict.NO_EQUILIBRIUM and truth <= verdict:
        return "expected"
    return "wrong"


def run(n=200, seed=0):
    rng = np.random.default_rng(seed)
    machine = {"python": platform.python_version(), "cpu_count": __import__("os").cpu_count(),
               "platform": platform.platform()}
    out = {"n": n, "seed": seed, "machine": machine, "workloads": {}}
    for dim in (3, 2):
        P = rng.standard_normal((n, 3, dim))
        N = rng.standard_normal((n, 3, dim))
        truth = [check(P[k], N[k], 0.5).verdict for k in range(n)]
        rows = {}
        for name in METHODS:
            f = _call(name)
            f(P[0], N[0], 0.5)  # warm-up (imports, the cvxpy compile for the cached path)
            rel = {"agree": 0, "unknown": 0, "expected": 0, "wrong": 0}
            t0 = time.perf_counter()
            verdicts = [f(P[k], N[k], 0.5).verdict for k in range(n)]
            dt = time.perf_counter() - t0
            for v, tv in zip(verdicts, truth):
                rel[_relation(name, v, tv, dim)] += 1
            rows[name] = {"grasps_per_second": n / dt, **rel}
        base = rows["socp"]["grasps_per_second"]
        for r in rows.values():
            r["ratio_to_socp_direct"] = r["grasps_per_second"] / base
        out["workloads"][f"{dim}d-random"] = rows
    return out


def table(res) -> str:
    lines = []
    for wl, rows in res["workloads"].items():
        lines.append(f"\n{wl} (n = {res['n']}, seed = {res['seed']}, mu = 0.5)\n")
        lines.append("| method | grasps/s | x socp direct | agree | unknown | expected | wrong |")
        lines.append("|---|---:|---:|---:|---:|---:|---:|")
        for name, r in rows.items():
            lines.append(f"| {name} | {r['grasps_per_second']:.0f} | {r['ratio_to_socp_direct']:.2f} | {r['agree']} | "
                         f"{r['unknown']} | {r['expected']} | {r['wrong']} |")
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m oracles.bench", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=200, help="grasps per workload (default 200)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", metavar="FILE", help="also write the numbers as JSON")
    a = ap.parse_args(argv)
    if a.n < 1:
        ap.error("--n must be >= 1")
    res = run(a.n, a.seed)
    print(table(res))
    if a.json:
        with open(a.json, "w", encoding="utf-8") as fh:
            json.dump(res, fh, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
