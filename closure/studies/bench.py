"""`closure bench`: every method on the same workloads, in one process and one run.

Workloads (seeded):

* ``3d-random``: points and normals standard normal, mu = 0.5;
* ``2d-random``: the same in the plane;
* ``cube``: the paper's cube (side 3, friction half-angle 10 degrees,
  mu = tan(radians(10))), contacts uniform on its surface, inward normals
  (the paper timed 10,000 triples; `closure paper` reproduces that);
* ``near-degenerate``: exactly marginal 3-D squeezes (planar cone edges
  exactly along the segment between two contacts) with every coordinate
  moved by 0 to 3 ulps, so the float filter is unsure: the kernel's double-double stage takes
  them, and what it leaves goes exact (1,000 rows: see `FIXED_ROWS`).

Methods: ``check_batch`` (the certified batch kernel), ``plain-float`` (the
same algorithm in floats with no error bounds: fast, and sometimes wrong),
scalar ``closure.check``, the paper's literal method, and the oracles.
Slow methods run on a sample (``--sample``). Rates are grasps per second;
ratios are to check_batch in the same run.
"""

from __future__ import annotations

import math
import os
import platform
import time

import numpy as np

from closure.api import check
from closure.batch.driver import KERNEL_STAGES, check_batch, plain_float
from closure.core.context import STATS
from closure.verdict import Verdict

__all__ = ["workload", "run", "table"]

MU10 = math.tan(math.radians(10))


def _cube(rng, n, side=3.0):
    h = side / 2
    face = rng.integers(0, 6, size=(n, 3))
    uv = rng.uniform(-h, h, size=(n, 3, 2))
    axis, sign = face // 2, np.where(face % 2 == 0, 1.0, -1.0)
    P = np.empty((n, 3, 3))
    Nn = np.zeros((n, 3, 3))
    for a in range(3):
        m = axis == a
        others = [t for t in range(3) if t != a]
        P[..., a] = np.where(m, sign * h, P[..., a])
        for q, t in enumerate(others):
            P[..., t] = np.where(m, uv[..., q], P[..., t])
        Nn[..., a] = np.where(m, -sign, Nn[..., a])
    return P, Nn, np.full((n, 3), MU10)


def _near_degenerate(rng, n):
    k = rng.integers(1, 9, size=n).astype(float)
    third = rng.integers(-16, 17, size=(n, 2)) / 4.0
    third[:, 1] = np.where(third[:, 1] == 0, 0.25, third[:, 1])
    z1, z2 = rng.choice([-1.0, 1.0], size=(2, n))
    P = np.zeros((n, 3, 3))
    P[:, 1, 0] = k
    P[:, 2, :2] = third
    Nn = np.zeros((n, 3, 3))
    Nn[:, 0] = np.c_[k, -0.75 * k, z1 * k]  # planar edge exactly along +x (cos theta = 4/5)
    Nn[:, 1] = np.c_[-k, 0.75 * k, z2 * k]
    Nn[:, 2, :2] = rng.integers(-4, 5, size=(n, 2))
    Nn[:, 2, 0] = np.where(np.all(Nn[:, 2, :2] == 0, axis=1), 1.0, Nn[:, 2, 0])
    M = np.c_[np.full(n, 1.25), np.full(n, 1.25), rng.choice([0.25, 0.5, 1.0], size=n)]
    # move every coordinate by 0..3 ulps
    for A in (P, Nn):
        steps = rng.integers(-3, 4, size=A.shape)
        towards = np.where(steps < 0, -np.inf, np.inf)
        for s in range(1, 4):
            A[:] = np.where(np.abs(steps) >= s, np.nextafter(A, towards), A)
    return P, Nn, M


def workload(name, n, seed):
    rng = np.random.default_rng(seed)
    if name == "3d-random":
        return rng.standard_normal((n, 3, 3)), rng.standard_normal((n, 3, 3)), np.full((n, 3), 0.5)
    if name == "2d-random":
        return rng.standard_normal((n, 3, 2)), rng.standard_normal((n, 3, 2)), np.full((n, 3), 0.5)
    if name == "cube":
        return _cube(rng, n)
    if name == "near-degenerate":
        return _near_degenerate(rng, n)
    from closure.errors import InvalidArgument

    raise InvalidArgument(f"workload is {name!r}: choose one of {', '.join(WORKLOADS)}")


WORKLOADS = ("3d-random", "2d-random", "cube", "near-degenerate")


def _timed(fn):
    t = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - t


#: rows of the workloads that the float filter leaves (the double-double stage and the exact path)
FIXED_ROWS = {"near-degenerate": 1000}
#: check_batch is timed again (median of up to three runs) while its runs took less than this (s)
REPEAT_BELOW = 3.0


def _stage_counts(before, after) -> dict:
    """Sign tests of the rows the kernel left to `decide` (check_batch's first run), by the stage
    that decided them: the scalar float filter, the double-double stage, exact arithmetic."""
    d = {k: after[k] - before[k] for k in ("sign_tests", "exact_fallbacks", "expansion_decided", "exact_decided")}
    return {"sign_tests": d["sign_tests"], "filter": d["sign_tests"] - d["exact_fallbacks"],
            "expansion": d["expansion_decided"], "exact": d["exact_decided"]}


def _kernel_rows(before, after, rows) -> dict:
    """Rows of one check_batch call by the stage that decided them: the compiled kernel's float bounds,
    its double-double stage (`closure.batch.driver.KERNEL_STAGES`, 3-D), the exact path (`decide`)."""
    d = {k: after[k] - before[k] for k in ("float", "double_double")}
    return {**d, "exact": rows - d["float"] - d["double_double"]}


def run(n=1_000_000, sample=200, seed=0, workloads=WORKLOADS, oracles_too=True, first_compile=True):
    """The bench's numbers as a dict (`table` prints them); first_compile: also time the first call
    from an empty numba cache in fresh processes (`closure.studies.first_compile`, about a minute)."""
    import oracles as O
    from closure.testing.harness import relation

    check_batch(*[a[:4] for a in workload("3d-random", 4, 0)])  # compile / load the kernel
    check_batch(*[a[:4] for a in workload("2d-random", 4, 0)])
    if "near-degenerate" in workloads:  # the rows the 3-D kernel's double-double stages take
        from closure.batch.driver import prepare_stages

        prepare_stages()  # compiled (or loaded) before the timing, not once the exact path has paid
    res = {"n": n, "sample": sample, "seed": seed,
           "machine": {"cpus": os.cpu_count(), "platform": platform.platform(), "python": platform.python_version(),
                       "processor": platform.processor() or platform.machine()},
           "workloads": {}}
    if first_compile:  # first, in fresh processes, before this one's work warms anything
        from closure.studies import first_compile as F

        res["first_compile"] = F.run()
    for wl in workloads:
        rows_n = min(n, FIXED_ROWS.get(wl, n))
        P, N, M = workload(wl, rows_n, seed)
        dim = P.shape[2]
        before, kbefore = STATS.to_dict(), dict(KERNEL_STAGES)
        (codes, decided), dt = _timed(lambda P=P, N=N, M=M: check_batch(P, N, M, return_filter=True))
        stages = _stage_counts(before, STATS.to_dict())
        krows = _kernel_rows(kbefore, KERNEL_STAGES, rows_n) if dim == 3 else None
        times = [dt]
        while sum(times) < REPEAT_BELOW and len(times) < 3:  # fast runs: the median of three, less noise
            times.append(_timed(lambda P=P, N=N, M=M: check_batch(P, N, M))[1])
        base = rows_n / float(np.median(times))
        rows = {"check_batch": {"grasps_per_second": base, "ratio": 1.0, "sample": rows_n, "wrong": 0,
                                "runs_grasps_per_second": [rows_n / t for t in times]}}
        plain, dtp = _timed(lambda P=P, N=N, M=M: plain_float(P, N, M))
        rows["plain-float"] = {"grasps_per_second": rows_n / dtp, "ratio": (rows_n / dtp) / base, "sample": rows_n,
                               "unknown": int(np.sum(plain == -1)),
                               "wrong": int(np.sum((plain != codes) & (plain != -1)))}
        k = min(sample, rows_n)
        from closure.batch.single import prepare

        prepare(P.shape[2])  # closure.check's kernels compiled before it is timed, not after it repays them
        methods = {"closure.check": lambda p, q, m: check(p, q, m),
                   "paper": lambda p, q, m: check(p, q, m, method="paper")}
        if oracles_too:
            methods.update({"hull-inner": O.get("hull-inner"), "socp-cvxpy": O.get("socp-cvxpy"),
                            "socp-direct": O.get("socp"), "lp": O.get("lp")})
        for name, f in methods.items():
            f(P[0], N[0], M[0])
            verdicts, dts = _timed(lambda f=f, P=P, N=N, M=M, k=k: [f(P[i], N[i], M[i]).verdict for i in range(k)])
            rel = {"agree": 0, "unknown": 0, "expected": 0, "wrong": 0}
            oname = {"socp-direct": "socp"}.get(name, name)
            for v, t in zip(verdicts, codes[:k]):
                if name == "paper":
                    rel["agree" if v == t else "wrong"] += 1
                else:
                    r = relation(oname, v.name, Verdict(int(t)).name, dim)
                    rel["wrong" if r == "real" else r] += 1
            rows[name] = {"grasps_per_second": k / dts, "ratio": (k / dts) / base, "sample": k, **rel}
        res["workloads"][wl] = {"filter_decided": float(decided.mean()), "scalar_signs": stages, "kernel_rows": krows,
                                "verdicts": {Verdict(v).name: int(c) for v, c in
                                             zip(*np.unique(codes, return_counts=True))},
                                "methods": rows}
    return res


def table(res) -> str:
    out = []
    if "first_compile" in res:
        from closure.studies.first_compile import table as compile_table

        out += ["First call from an empty numba cache (fresh processes; CPU seconds of the process):", "",
                compile_table(res["first_compile"]), ""]
    out += [f"n = {res['n']} per workload (slow methods: {res['sample']}), seed = {res['seed']}, "
           f"{res['machine']['cpus']} CPUs, {res['machine']['platform']}"]
    for wl, w in res["workloads"].items():
        out.append(f"\n{wl}: float filter decided {100 * w['filter_decided']:.2f}% of rows; verdicts "
                   + ", ".join(f"{k} {v}" for k, v in w["verdicts"].items()))
        kr = w.get("kernel_rows")
        if kr:
            out.append(f"rows decided by the kernel's float bounds {kr['float']}, by its double-double stage "
                       f"{kr['double_double']}, by the exact path {kr['exact']}")
        st = w.get("scalar_signs")
        if st and st["sign_tests"]:
            out.append(f"the other rows' sign tests: {st['sign_tests']}, decided by the scalar filter "
                       f"{st['filter']}, by double-double {st['expansion']}, exact {st['exact']}")
        out.append("")
        out.append("| method | grasps/s | x check_batch | rows | agree | unknown | expected | wrong |")
        out.append("|---|---:|---:|---:|---:|---:|---:|---:|")
        for name, r in w["methods"].items():
            agree = r.get("agree", r["sample"] - r["wrong"])
            out.append(f"| {name} | {r['grasps_per_second']:.3g} | {r['ratio']:.3g} | {r['sample']} | {agree} | "
                       f"{r.get('unknown', 0)} | {r.get('expected', 0)} | {r['wrong']} |")
    return "\n".join(out)
