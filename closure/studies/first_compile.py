"""The first call from an empty numba cache: what a new user or a fresh CI job meets.

`measure(d)` runs a fresh interpreter with ``NUMBA_CACHE_DIR`` pointed at a new empty folder and
times, in that process, the import of closure, the first `check_batch` of four grasps of
dimension d (which compiles the batch kernel of that dimension and writes it to the cache), a
second call (warm), and `closure.batch.single.prepare(d)` (closure.check's certificate routine,
compiled on top) and, for 3-D, `closure.batch.driver.prepare_stages()` (the kernel's
double-double stages, which a batch compiles only once the exact path has paid for them); then a
second fresh process on the same, now full, cache times the same first call (loading instead of
compiling). Compile costs are CPU seconds (user + sys of the process,
`resource.getrusage`: numba compiles in one thread, so this is the compile's own cost whatever
else the machine runs); wall seconds are given beside them. The stderr notes the process wrote
are kept, to show that it says so once.
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
import tempfile

__all__ = ["measure", "run"]

_PROBE = r"""
import json, resource, sys, time
def cpu():
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime
out = {}
t, c = time.perf_counter(), cpu()
import numpy as np
from closure.batch.driver import check_batch
from closure.studies.bench import workload
out["import"] = {"cpu": cpu() - c, "wall": time.perf_counter() - t}
d = int(sys.argv[1])
P, N, M = workload("3d-random" if d == 3 else "2d-random", 4, 0)
for name in ("first_check_batch", "second_check_batch"):
    t, c = time.perf_counter(), cpu()
    check_batch(P, N, M)
    out[name] = {"cpu": cpu() - c, "wall": time.perf_counter() - t}
if sys.argv[2] == "1":
    from closure.batch.single import prepare
    t, c = time.perf_counter(), cpu()
    prepare(d)
    out["prepare_check"] = {"cpu": cpu() - c, "wall": time.perf_counter() - t}
    if d == 3:
        from closure.batch.driver import prepare_stages
        t, c = time.perf_counter(), cpu()
        prepare_stages()
        out["prepare_stages"] = {"cpu": cpu() - c, "wall": time.perf_counter() - t}
print(json.dumps(out))
"""


def _probe(d: int, cache: str, with_check: bool) -> dict:
    env = dict(os.environ, NUMBA_CACHE_DIR=cache)
    env.pop("NUMBA_DISABLE_JIT", None)
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    env["PYTHONPATH"] = root + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    p = subprocess.run([sys.executable, "-c", _PROBE, str(d), "1" if with_check else "0"], env=env,
                       capture_output=True, text=True, timeout=1800, check=False)
    if p.returncode != 0:
        raise RuntimeError(f"the first-compile probe for d = {d} failed: {p.stderr.strip()[-2000:]}")
    res = json.loads(p.stdout.strip().splitlines()[-1])
    res["stderr_notes"] = [line for line in p.stderr.splitlines() if line.startswith("closure:")]
    return res


def measure(d: int, repeats: int = 3) -> dict:
    """{"cold": the probe on an empty cache, "warm": a fresh process on the cache the cold one wrote,
    "cold_cpu": the first check_batch's CPU seconds in `repeats` fresh processes, each on an empty
    cache of its own (the first is "cold"'s), "median_cpu": their median}. A compile's CPU time
    varies by 10-30% from run to run on a shared virtual machine: the goal is judged on the median."""
    with tempfile.TemporaryDirectory(prefix="closure-numba-cache-") as cache:
        cold = _probe(d, cache, True)
        warm = _probe(d, cache, False)
    runs = [cold["first_check_batch"]["cpu"]]
    for _ in range(repeats - 1):
        with tempfile.TemporaryDirectory(prefix="closure-numba-cache-") as cache:
            runs.append(_probe(d, cache, False)["first_check_batch"]["cpu"])
    return {"cold": cold, "warm": warm, "cold_cpu": runs, "median_cpu": statistics.median(runs)}


def run(dims=(3, 2), repeats: int = 3) -> dict:
    return {f"{d}d": measure(d, repeats) for d in dims}


def table(res) -> str:
    out = ["| d | import (s) | first check_batch, empty cache: CPU s (median; runs) | wall s | second call (s) | "
           "closure.check's routine on top: CPU s | double-double stages: CPU s | first check_batch, cache filled: "
           "wall s | notes on stderr |",
           "|---|---:|---:|---:|---:|---:|---:|---:|---|"]
    for d, r in res.items():
        c, w = r["cold"], r["warm"]
        notes = "; ".join(c["stderr_notes"]) or "none"
        runs = r.get("cold_cpu", [c["first_check_batch"]["cpu"]])
        med = r.get("median_cpu", runs[0])
        out.append(f"| {d} | {c['import']['wall']:.2f} | {med:.1f} ({', '.join(f'{x:.1f}' for x in runs)}) | "
                   f"{c['first_check_batch']['wall']:.1f} | {c['second_check_batch']['wall']:.4f} | "
                   f"{c['prepare_check']['cpu']:.1f} | "
                   + (f"{c['prepare_stages']['cpu']:.1f}" if "prepare_stages" in c else "-")
                   + f" | {w['first_check_batch']['wall']:.2f} | {notes} |")
    return "\n".join(out)
