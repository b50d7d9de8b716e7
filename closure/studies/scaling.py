"""`closure bench --scaling`: cost as the work grows.

Four measurements, seeded, in one run (`run`; `table` prints them):

* ``sizes``: check_batch on N random grasps (3-D and planar, as the bench's
  ``3d-random`` and ``2d-random``), N = 1e3, 1e4, ... up to ``top``. Rows are
  made and checked ``chunk`` rows at a time (chunk i drawn from the seed
  ``[seed, d, i]``), so memory stays bounded whatever N is; only check_batch
  is timed. Memory is the peak resident set above the process's resident set
  just before that N (Linux: the peak is reset through /proc/self/clear_refs).
* ``threads``: check_batch on ``thread_rows`` random grasps with 1, 2, ...
  threads. check_batch has no threads argument, so each count runs in a fresh
  process with NUMBA_NUM_THREADS set (a ``threads=`` keyword, where check_batch
  has one, is called in this process instead).
* ``mix``: a degenerate mix, ``count`` cases of each of `MIX_FAMILIES` from
  `closure.testing.generators` (``cases(family, seed, 0, count)``), checked in
  one call: its rate, the share of rows the kernel's filter decides and, for
  the other rows, the share of their sign tests each stage decides (the scalar
  float filter, double-double, exact arithmetic: `closure.studies.bench`'s
  stage counts). Per family as well.
* ``campaigns``: `closure.testing.fuzz.campaign` cases a second against
  ``jobs`` with the process pool and on a local dask.distributed cluster of as
  many single-threaded worker processes (skipped when distributed is missing).
  The time is the campaign's own wall time for its shards (the pool's worker
  start-up included; the summary, and the dask cluster's start-up and warm-up,
  not).

Rates are wall-clock and move with the machine's load, which is recorded
(load average at the start and the end).
"""

from __future__ import annotations

import gc
import inspect
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from closure.batch.driver import KERNEL_STAGES, check_batch
from closure.core.context import STATS
from closure.studies.bench import _kernel_rows, _stage_counts
from closure.verdict import Verdict

__all__ = ["MIX_FAMILIES", "sizes", "chunks", "mix", "run", "table"]

#: the degenerate mix: generator families (all 3-D, so that one check_batch call takes them all)
MIX_FAMILIES = ("marginal-3d", "near-marginal-3d", "tangent-plane-3d", "collinear-3d", "coincident-3d",
                "huge-3d", "tiny-3d", "parallel-3d")
#: the mix is timed this many times (the median is reported)
MIX_REPEATS = 5
#: campaigns: certified methods only, so that no disagreement is shrunk inside the timing
CAMPAIGN_METHODS = ("check", "batch-numpy")
CAMPAIGN_FAMILIES = ("random-3d", "random-2d", "marginal-3d", "near-marginal-3d")


def sizes(top=10**7, bottom=10**3):
    """The powers of ten from `bottom` to `top` (both included when powers of ten)."""
    out, n = [], int(bottom)
    while n <= top:
        out.append(n)
        n *= 10
    return out


def chunks(dim, n, seed=0, chunk=1 << 19):
    """Yield (P, N, M) blocks of random grasps, n rows in all: chunk i from the seed [seed, dim, i];
    points and normals standard normal, mu = 0.5 (the bench's random workloads)."""
    for i, s in enumerate(range(0, n, chunk)):
        rng = np.random.default_rng([int(seed), int(dim), i])
        c = min(chunk, n - s)
        yield rng.standard_normal((c, 3, dim)), rng.standard_normal((c, 3, dim)), np.full((c, 3), 0.5)


# ---- memory ---------------------------------------------------------------------------

def _status_kib(field):
    try:
        with open("/proc/self/status", encoding="ascii") as fh:
            for line in fh:
                if line.startswith(field + ":"):
                    return int(line.split()[1])
    except OSError:
        pass
    return None


def _reset_peak() -> bool:
    """Reset the kernel's peak-RSS mark (VmHWM) of this process; False where that is not possible."""
    try:
        with open("/proc/self/clear_refs", "w", encoding="ascii") as fh:
            fh.write("5")
        return True
    except OSError:
        return False


def _peak_kib():
    hwm = _status_kib("VmHWM")
    if hwm is not None:
        return hwm
    import resource

    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss  # KiB on Linux


# ---- the measurements -------------------------------------------------------------------

def _verdict_counts(codes_counts):
    return {Verdict(int(v)).name: int(c) for v, c in sorted(codes_counts.items())}


def size_run(dim, n, seed=0, chunk=1 << 19):
    """check_batch on n random rows in chunks: rate (check_batch time only), verdict counts, memory."""
    gc.collect()
    base = _status_kib("VmRSS")
    reset = _reset_peak()
    counts: dict = {}
    busy = 0.0
    for P, N, M in chunks(dim, n, seed, chunk):
        t = time.perf_counter()
        codes = check_batch(P, N, M)
        busy += time.perf_counter() - t
        for v, c in zip(*np.unique(codes, return_counts=True)):
            counts[int(v)] = counts.get(int(v), 0) + int(c)
        del P, N, M, codes
    peak = _peak_kib()
    mem = {"base_mib": base / 1024 if base else None, "peak_mib": peak / 1024,
           "above_mib": (peak - base) / 1024 if (base and reset) else None, "peak_reset": reset}
    return {"n": n, "seconds": busy, "grasps_per_second": n / busy if busy > 0 else None,
            "verdicts": _verdict_counts(counts), "memory": mem}


def _threads_child():
    """In a fresh process (NUMBA_NUM_THREADS set by the parent): argv dim n seed repeats -> JSON rates."""
    dim, n, seed, repeats = (int(x) for x in sys.argv[1:5])
    P, N, M = next(chunks(dim, n, seed, chunk=n))
    check_batch(P[:4], N[:4], M[:4])  # load the compiled kernel
    runs = []
    for _ in range(repeats):
        t = time.perf_counter()
        check_batch(P, N, M)
        runs.append(n / (time.perf_counter() - t))
    try:
        import numba

        used = numba.get_num_threads()
    except ImportError:  # pragma: no cover
        used = None
    print(json.dumps({"runs": runs, "numba_threads": used, "small_call_ms": _small_call_ms(P, N, M)}))


def _small_call_ms(P, N, M, rows=1000, **kw):
    """The median time of five check_batch calls on `rows` rows (ms): a call's fixed cost."""
    times = []
    for _ in range(5):
        t = time.perf_counter()
        check_batch(P[:rows], N[:rows], M[:rows], **kw)
        times.append(1000 * (time.perf_counter() - t))
    return float(np.median(times))


def thread_run(dim, threads, n=10**6, seed=0, repeats=3):
    """Rate of check_batch on n random rows with `threads` threads (the median of `repeats` runs)."""
    if "threads" in inspect.signature(check_batch).parameters:  # a public knob, where there is one
        P, N, M = next(chunks(dim, n, seed, chunk=n))
        runs = []
        for _ in range(repeats):
            t = time.perf_counter()
            check_batch(P, N, M, threads=threads)
            runs.append(n / (time.perf_counter() - t))
        knob, used, small = "check_batch(threads=)", threads, _small_call_ms(P, N, M, threads=threads)
    else:
        root = str(Path(__file__).resolve().parents[2])  # this closure, not another one on the path
        env = {**os.environ, "NUMBA_NUM_THREADS": str(threads),
               "PYTHONPATH": os.pathsep.join([root, os.environ.get("PYTHONPATH", "")]).rstrip(os.pathsep)}
        code = "from closure.studies.scaling import _threads_child; _threads_child()"
        out = subprocess.run([sys.executable, "-c", code, str(dim), str(n), str(seed), str(repeats)],
                             env=env, cwd=root, capture_output=True, text=True, check=True)
        got = json.loads(out.stdout.strip().splitlines()[-1])
        runs, used, small = got["runs"], got["numba_threads"], got["small_call_ms"]
        knob = "NUMBA_NUM_THREADS (fresh process)"
    return {"threads": threads, "numba_threads": used, "knob": knob, "n": n, "small_call_ms": small,
            "grasps_per_second": float(np.median(runs)), "runs_grasps_per_second": runs}


def mix(count=200, seed=0, families=MIX_FAMILIES):
    """The degenerate mix: (P, N, M, labels), `count` cases of each family in order, seeded."""
    from closure.testing.generators import FAMILIES, cases

    parts = [cases(f, seed, 0, count) for f in families]
    for f in families:
        if FAMILIES[f].dim != 3:
            from closure.errors import InvalidArgument

            raise InvalidArgument(f"family {f!r} is planar: the mix is one 3-D batch")
    P, N, M = (np.concatenate([p[i] for p in parts]) for i in range(3))
    return P, N, M, np.repeat(np.array(families), count)


def _staged(P, N, M):
    """check_batch once with the stage counts; returns (codes, decided, seconds, stages, shares): stages
    also holds "kernel_rows", the rows each stage decided (`bench._kernel_rows`)."""
    before, kbefore = STATS.to_dict(), dict(KERNEL_STAGES)
    t = time.perf_counter()
    codes, decided = check_batch(P, N, M, return_filter=True)
    dt = time.perf_counter() - t
    st = _stage_counts(before, STATS.to_dict())
    st["kernel_rows"] = _kernel_rows(kbefore, KERNEL_STAGES, len(codes))
    tests = st["sign_tests"]
    shares = {k: (st[k] / tests if tests else 0.0) for k in ("filter", "expansion", "exact")}
    return codes, decided, dt, st, shares


def _rows_sentence(kr) -> str:
    if not kr:
        return ""
    return (f" Rows by stage: the kernel's float bounds {kr['float']}, its double-double stage "
            f"{kr['double_double']}, the exact path {kr['exact']}.")


def mix_run(count=100, seed=0, families=MIX_FAMILIES):
    P, N, M, labels = mix(count, seed, families)
    from closure.batch.driver import prepare_stages

    prepare_stages()  # every kernel stage compiled (or loaded) first, not when the exact path has paid
    codes, decided, dt, st, shares = _staged(P, N, M)
    runs = [dt] + [_staged(P, N, M)[2] for _ in range(MIX_REPEATS - 1)]
    dt = float(np.median(runs))  # a run of 0.04 s is at the mercy of the machine
    fams = {}
    for f in families:
        m = labels == f
        c, d, t, s, sh = _staged(P[m], N[m], M[m])
        fams[f] = {"count": int(m.sum()), "grasps_per_second": int(m.sum()) / t, "kernel_share": float(d.mean()),
                   "scalar_signs": s, "sign_shares": sh,
                   "verdicts": _verdict_counts(dict(zip(*np.unique(c, return_counts=True))))}
    rows = len(codes)
    return {"families": list(families), "count_each": count, "seed": seed, "rows": rows, "seconds": dt,
            "runs_seconds": runs,
            "grasps_per_second": rows / dt, "kernel_share": float(decided.mean()),
            "row_shares": {"kernel": float(decided.mean()), "scalar": 1.0 - float(decided.mean())},
            "scalar_signs": st, "sign_shares": shares,
            "verdicts": _verdict_counts(dict(zip(*np.unique(codes, return_counts=True)))), "per_family": fams}


def _warm_worker():
    import closure.testing.harness  # noqa: F401

    for d in (3, 2):
        check_batch(*next(chunks(d, 4)))


def campaign_run(n=400, jobs=(1, 2), seed=0, families=CAMPAIGN_FAMILIES, methods=CAMPAIGN_METHODS,
                 dask=True, shard_size=25):
    """Campaign cases a second against jobs: the process pool and (where installed) a local dask cluster."""
    from closure.testing.fuzz import campaign

    def one(label, j, **kw):
        with tempfile.TemporaryDirectory(prefix="closure-scaling-") as tmp:
            s = campaign(os.path.join(tmp, "c"), n=n, seed=seed, families=list(families), methods=list(methods),
                         shard_size=shard_size, progress=False, **kw)
        wall = s["speed"]["wall_seconds"]
        return {"executor": label, "jobs": j, "cases": s["cases"], "seconds": wall,
                "cases_per_second": s["cases"] / wall if wall else None, "verdicts": s["verdicts"]["check"]}

    out = {"n": n, "seed": seed, "families": list(families), "methods": list(methods), "shard_size": shard_size,
           "runs": []}
    for j in jobs:
        out["runs"].append(one("process pool", j, jobs=j))
    if dask:
        try:
            from distributed import Client, LocalCluster
        except ImportError:
            out["dask"] = "distributed is not installed (pip install 'closure[dask]')"
            return out
        for j in jobs:
            t = time.perf_counter()
            with LocalCluster(n_workers=j, threads_per_worker=1, processes=True, dashboard_address=None) as cl, \
                    Client(cl) as client:
                client.run(_warm_worker)  # imports and kernels loaded before the timing, as a started cluster's
                start = time.perf_counter() - t
                r = one("dask LocalCluster", j, jobs=1, scheduler=client)
            r["cluster_start_seconds"] = start
            out["runs"].append(r)
    return out


def machine() -> dict:
    model = None
    try:
        with open("/proc/cpuinfo", encoding="ascii", errors="replace") as fh:
            for line in fh:
                if line.startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return {"cpu": model or platform.processor() or platform.machine(), "cores": os.cpu_count(),
            "platform": platform.platform(), "python": platform.python_version()}


def _load():
    try:
        return list(os.getloadavg())
    except OSError:  # pragma: no cover
        return None


def run(top=10**7, bottom=10**3, seed=0, chunk=1 << 19, dims=(3, 2), threads=(1, 2), thread_rows=10**6,
        mix_count=100, campaign_n=400, jobs=(1, 2), dask=True):
    """Every scaling measurement; a JSON-ready dict. campaign_n=0 skips the campaigns."""
    res = {"seed": seed, "chunk": chunk, "machine": {**machine(), "load_start": _load()}}
    for d in dims:
        check_batch(*next(chunks(d, 4, seed)))  # compile / load the kernel before any timing
    res["sizes"] = {f"{d}d": [size_run(d, n, seed, chunk) for n in sizes(top, bottom)] for d in dims}
    res["threads"] = {f"{d}d": [thread_run(d, t, thread_rows, seed) for t in threads] for d in dims}
    res["mix"] = mix_run(mix_count, seed)
    if campaign_n:
        res["campaigns"] = campaign_run(campaign_n, jobs, seed, dask=dask)
    res["machine"]["load_end"] = _load()
    return res


def _fmt(x, f=".3g"):
    return "-" if x is None else format(x, f)


def table(res) -> str:
    m = res["machine"]
    ld = lambda x: "?" if x is None else ", ".join(f"{v:.2f}" for v in x)  # noqa: E731
    out = [f"{m['cpu']}, {m['cores']} cores, {m['platform']}, Python {m['python']}; load average (1, 5, 15 min) "
           f"{ld(m['load_start'])} at the start, {ld(m.get('load_end'))} at the end; seed {res['seed']}, "
           f"chunks of {res['chunk']} rows"]
    out += ["", "### Grasps a second against N (check_batch, random grasps, chunked)", "",
            "| d | N | grasps/s | seconds | peak RSS above start (MiB) | FORCE_CLOSURE | EQUILIBRIUM "
            "| NO_EQUILIBRIUM |",
            "|---|---:|---:|---:|---:|---:|---:|---:|"]
    for d, rows in res["sizes"].items():
        for r in rows:
            v = r["verdicts"]
            out.append(f"| {d} | {r['n']:.0e} | {_fmt(r['grasps_per_second'])} | {r['seconds']:.3g} | "
                       f"{_fmt(r['memory']['above_mib'], '.1f')} | {v.get('FORCE_CLOSURE', 0)} | "
                       f"{v.get('EQUILIBRIUM', 0)} | {v.get('NO_EQUILIBRIUM', 0)} |")
    if res.get("threads"):
        out += ["", "### Grasps a second against threads", "",
                "| d | threads | rows | grasps/s (median) | runs | a 1e3-row call (ms) | knob |",
                "|---|---:|---:|---:|---|---:|---|"]
        for d, rows in res["threads"].items():
            for r in rows:
                out.append(f"| {d} | {r['threads']} | {r['n']} | {_fmt(r['grasps_per_second'])} | "
                           + ", ".join(f"{x:.3g}" for x in r["runs_grasps_per_second"])
                           + f" | {_fmt(r.get('small_call_ms'))} | {r['knob']} |")
    x = res["mix"]
    sh, st = x["sign_shares"], x["scalar_signs"]
    out += ["", f"### Degenerate mix ({x['count_each']} cases of each family, seed {x['seed']}, one 3-D batch)", "",
            f"{x['rows']} rows at {_fmt(x['grasps_per_second'])} grasps/s (the median of "
            f"{len(x.get('runs_seconds', [x['seconds']]))} runs: "
            + ", ".join(f"{x['rows'] / t:.3g}" for t in x.get("runs_seconds", [x["seconds"]]))
            + "); the kernel's filter decides "
            f"{100 * x['kernel_share']:.1f}% of the rows. The other rows' {st['sign_tests']} sign tests: scalar "
            f"float filter {100 * sh['filter']:.1f}%, double-double {100 * sh['expansion']:.1f}%, exact "
            f"{100 * sh['exact']:.1f}%. Verdicts " + ", ".join(f"{k} {v}" for k, v in x["verdicts"].items()) + "."
            + _rows_sentence(st.get("kernel_rows")),
            "", "| family | rows | grasps/s | kernel | kernel float | kernel double-double | scalar filter | "
            "double-double | exact | sign tests |",
            "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for f, r in x["per_family"].items():
        s = r["sign_shares"]
        kr = r["scalar_signs"].get("kernel_rows") or {"float": "", "double_double": ""}
        out.append(f"| {f} | {r['count']} | {_fmt(r['grasps_per_second'])} | {100 * r['kernel_share']:.1f}% | "
                   f"{kr['float']} | {kr['double_double']} | "
                   f"{100 * s['filter']:.1f}% | {100 * s['expansion']:.1f}% | {100 * s['exact']:.1f}% | "
                   f"{r['scalar_signs']['sign_tests']} |")
    c = res.get("campaigns")
    if c:
        out += ["", f"### Campaign cases a second against jobs ({c['n']} cases of {', '.join(c['families'])}; "
                f"methods {', '.join(c['methods'])}; shards of {c['shard_size']})", "",
                "jobs 1 on the process pool runs the shards in this process; jobs 2 spawns its workers inside "
                "the timing (each imports closure and loads the kernels); dask workers are started and loaded "
                "before it.", "",
                "| executor | jobs | cases | seconds | cases/s |", "|---|---:|---:|---:|---:|"]
        for r in c["runs"]:
            start = r.get("cluster_start_seconds")
            extra = "" if start is None else f" (cluster start {start:.1f} s, not counted)"
            out.append(f"| {r['executor']}{extra} | {r['jobs']} | {r['cases']} | {r['seconds']:.3g} | "
                       f"{_fmt(r['cases_per_second'])} |")
        if c.get("dask"):
            out.append(f"\ndask: {c['dask']}")
    return "\n".join(out)
