"""`closure bench --audit`: the audit's end-to-end rate beside check_batch's, in one run
(docs/design.md, section "Auditing").

N rows of the ``3d-random`` workload (`closure.studies.bench.workload`, in blocks of `block` rows,
seed + block number) are timed in memory with check_batch, block by block, and written block by
block into an .npz (stored members: never N rows in memory at once). Then ``audit_file`` runs on
that file without certificates (read, check, write every output):

* warm: in this process, after a small audit has paid the one-time costs (loading the compiled
  kernels, importing matplotlib), with ``figure=False`` (--no-figure: the rows' pipeline) and
  with the figure (confusion.png by matplotlib: a fixed cost of a few tenths of a second);
* cold: in a fresh interpreter, with figure=False, which also reports its peak resident memory (VmHWM, or
  ``ru_maxrss`` where there is no /proc: Linux carries ru_maxrss over from the forking parent)
  before the audit began (the interpreter, numpy and numba imported) and at its end.

The requirement it measures: the audit's rate is at least half of check_batch's.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np

__all__ = ["audit_bench", "write_npz", "audit_table"]


def _blocks(n, block, seed):
    from closure.studies.bench import workload

    for k, s in enumerate(range(0, n, block)):
        yield workload("3d-random", min(block, n - s), seed + k)


def write_npz(path, n, *, block=1_000_000, seed=0):
    """An .npz of n rows of 3d-random (stored members points, normals, mu), written block by block."""
    import zipfile

    from numpy.lib import format as npf

    with zipfile.ZipFile(path, "w", zipfile.ZIP_STORED, allowZip64=True) as zf:
        for j, (name, tail) in enumerate((("points", (3, 3)), ("normals", (3, 3)), ("mu", (3,)))):
            with zf.open(name + ".npy", "w", force_zip64=True) as fh:
                npf.write_array_header_1_0(fh, {"descr": npf.dtype_to_descr(np.dtype(np.float64)),
                                                "fortran_order": False, "shape": (n, *tail)})
                for arrays in _blocks(n, block, seed):
                    fh.write(np.ascontiguousarray(arrays[j], dtype=np.float64).tobytes())
    return path


# Peak memory: Linux keeps ru_maxrss across exec, so a child forked from a large parent reports
# the parent's peak; VmHWM (/proc/self/status, reset by exec) is the child's own, ru_maxrss where
# there is no /proc.
_CHILD = r"""
import json, resource, sys, time
def peak_kib():
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1])
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
from closure.audit.run import _verdict_lines, audit_file
from closure.batch.driver import check_batch
import numpy as np
t = time.perf_counter()
check_batch(np.ones((4, 3, 3)), np.ones((4, 3, 3)), 0.5)  # load the compiled kernels
_verdict_lines(0, np.zeros(4, np.int8), np.zeros(4, bool), None)
kernels = time.perf_counter() - t
before = peak_kib()
t = time.perf_counter()
audit_file(sys.argv[1], sys.argv[2], progress=False, chunk=int(sys.argv[3]), figure=sys.argv[4] == "1")
dt = time.perf_counter() - t
print(json.dumps({"seconds": dt, "maxrss_kib": peak_kib(), "before_kib": before, "kernels_seconds": kernels}))
"""


def audit_bench(n=1_000_000, *, block=1_000_000, seed=0, chunk=65536, folder=None, cold=True, repeat=3) -> dict:
    """Rates (rows per second) of check_batch in memory and of audit_file on the same rows in an
    .npz, warm and (if `cold`) cold, their ratios, and the cold audit's memory. check_batch and the
    warm audit run `repeat` times, alternately, and the fastest run of each counts (the machine's
    other load only ever slows a run down)."""
    from closure.audit.run import audit_file
    from closure.batch.driver import check_batch

    own = folder is None
    tmp = tempfile.mkdtemp(prefix="closure-audit-bench-") if own else folder
    os.makedirs(tmp, exist_ok=True)
    try:
        src = os.path.join(tmp, "grasps.npz")
        check_batch(*[a[:4] for a in next(_blocks(4, 4, seed))])  # the kernels loaded first

        def time_check_batch():  # on the rows in memory, block by block
            total = 0.0
            for P, Nn, M in _blocks(n, block, seed):
                t = time.perf_counter()
                check_batch(P, Nn, M, on_invalid="code", return_filter=True)
                total += time.perf_counter() - t
            return total

        t = time.perf_counter()
        write_npz(src, n, block=block, seed=seed)
        t_write = time.perf_counter() - t
        size = os.path.getsize(src)
        res = {"n": n, "chunk": chunk, "input_bytes": size, "write_npz_seconds": t_write}
        if cold:
            env = dict(os.environ)
            root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
            env["PYTHONPATH"] = root + os.pathsep + env.get("PYTHONPATH", "")
            out = subprocess.run([sys.executable, "-c", _CHILD, src, os.path.join(tmp, "cold"), str(chunk), "0"],
                                 capture_output=True, text=True, env=env, check=True)
            c = json.loads(out.stdout.strip().splitlines()[-1])
            res["cold"] = {"seconds": c["seconds"], "rows_per_second": n / c["seconds"],
                           "kernel_load_seconds": c["kernels_seconds"],
                           "peak_rss_bytes": c["maxrss_kib"] * 1024, "rss_before_bytes": c["before_kib"] * 1024,
                           "peak_above_start_bytes": (c["maxrss_kib"] - c["before_kib"]) * 1024}
        small = os.path.join(tmp, "small.npz")
        write_npz(small, 64, seed=seed)
        audit_file(small, os.path.join(tmp, "small"), progress=False)  # the one-time costs
        checks, audits, figured = [], [], []
        for k in range(repeat):
            checks.append(time_check_batch())
            for runs, fig in ((audits, False), (figured, True)):
                t = time.perf_counter()
                audit_file(src, os.path.join(tmp, f"warm{k}"), progress=False, chunk=chunk, figure=fig)
                runs.append(time.perf_counter() - t)
                shutil.rmtree(os.path.join(tmp, f"warm{k}"), ignore_errors=True)
        t_check, dt, df = min(checks), min(audits), min(figured)
        res["check_batch"] = {"seconds": t_check, "rows_per_second": n / t_check, "runs_seconds": checks}
        # without the figure: the rows' pipeline (read, check, write every other output)
        res["warm"] = {"seconds": dt, "rows_per_second": n / dt, "ratio": t_check / dt, "runs_seconds": audits}
        # every output, confusion.png (matplotlib) included: a fixed cost on top
        res["warm_with_figure"] = {"seconds": df, "rows_per_second": n / df, "ratio": t_check / df,
                                   "runs_seconds": figured}
        if "cold" in res:
            res["cold"]["ratio"] = t_check / res["cold"]["seconds"]
        return res
    finally:
        if own:
            shutil.rmtree(tmp, ignore_errors=True)


def audit_table(res) -> str:
    mib = 1 << 20
    out = [f"audit of n = {res['n']} 3d-random rows (.npz of {res['input_bytes'] / mib:.0f} MiB, chunk "
           f"{res['chunk']}), without certificates:",
           "| | seconds | rows/s | rate / check_batch's |", "|---|---:|---:|---:|",
           f"| check_batch (in memory) | {res['check_batch']['seconds']:.3f} | "
           f"{res['check_batch']['rows_per_second']:.3g} | 1 |"]
    what = {"warm": "audit_file, warm, --no-figure", "warm_with_figure": "audit_file, warm, with confusion.png",
            "cold": "audit_file, cold (a fresh process), --no-figure"}
    for k in ("warm", "warm_with_figure", "cold"):
        if k in res:
            r = res[k]
            out.append(f"| {what[k]} | {r['seconds']:.3f} | {r['rows_per_second']:.3g} | {r['ratio']:.3g} |")
    if "cold" in res:
        c = res["cold"]
        out.append(f"\ncold audit (a fresh process; loading the compiled kernels took {c['kernel_load_seconds']:.2f} s "
                   f"before it): peak resident memory {c['peak_rss_bytes'] / mib:.0f} MiB, of which "
                   f"{c['rss_before_bytes'] / mib:.0f} MiB before the audit began (interpreter, numpy, numba, "
                   f"kernels): {c['peak_above_start_bytes'] / mib:.0f} MiB above that, for an input of "
                   f"{res['input_bytes'] / mib:.0f} MiB")
    return "\n".join(out)
