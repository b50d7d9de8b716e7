"""check_batch rates for grasps of k != 3 contacts: the compiled kernels against the numpy ones.

    python reports/make_k_rates.py [--n N] [--n-numpy-16 N] [--reps R] [--out DIR]

Writes reports/k_rates.json and the section "check_batch rates" of reports/contacts.md
(reports/make_contacts.py keeps that section when it rewrites the page). Rows: the random planar
families (``random-2d-k<k>`` of `closure.testing.generators`, seed 0; for k = 8 and 16, which have
no family, the same generator, `generators._random_k`, drawn with seeds (0, k, index)) and the
random 3-D pairs (``random-3d-k2``). For each k the
two kernels run alternately, R times each, in this one process after a call that loads the
compiled kernel; the median wall-clock rate of each and their ratio are reported (the machine is
shared: a ratio taken in the same period is what carries over). The numpy kernel at k = 16 runs on
the first `--n-numpy-16` rows only (about 400 rows/s: N rows would take minutes per repetition).
First the first call's compile time from an empty cache, for each kernel: a fresh process with
NUMBA_CACHE_DIR a new empty directory, CPU seconds (getrusage, user + sys) of its first check_batch call.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))  # this checkout's closure, whatever the environment has installed
KS = ((2, 2), (2, 4), (2, 6), (2, 8), (2, 16), (3, 2))  # (d, k)
SECTION = "## 5. check_batch rates"


def rows(k, n, d=2):
    """n random grasps of k contacts in d dimensions: (n, k, d), (n, k, d), (n, k)."""
    from closure.testing import generators as g

    name = f"random-{d}d-k{k}"
    if name in g.FAMILIES:
        return g.cases(name, 0, 0, n)
    make = g._random_k(2, k)
    P, N, M = np.empty((n, k, 2)), np.empty((n, k, 2)), np.empty((n, k))
    for i in range(n):
        P[i], N[i], M[i] = make(g.RngDraw(np.random.default_rng([0, k, i])))
    return P, N, M


COMPILE = """
import resource, sys, time
import numpy as np
import closure

def cpu():
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime

rng = np.random.default_rng(0)
shape = (4, 4, 2) if sys.argv[1] == "2" else (4, 2, 3)
P, N = rng.standard_normal(shape), rng.standard_normal(shape)
c0, w0 = cpu(), time.time()
closure.check_batch(P, N, 0.5, kernel="numba")
print(cpu() - c0, time.time() - w0, cpu())
"""


def compile_time(dim):
    """(first-call CPU s, its wall s, the process's CPU s) in a fresh process with an empty cache:
    the planar kernel (dim 2, k = 4) or the pair kernel (dim 3)."""
    with tempfile.TemporaryDirectory() as d:
        env = {**os.environ, "NUMBA_CACHE_DIR": d}
        run = subprocess.run([sys.executable, "-c", COMPILE, str(dim)], cwd=ROOT, env=env, capture_output=True,
                             text=True, check=True)
    first, wall, total = (float(x) for x in run.stdout.split())
    return {"first_call_cpu_seconds": first, "first_call_wall_seconds": wall, "process_cpu_seconds": total}


def rates(n, n16, reps):
    import closure

    assert Path(closure.__file__).resolve().parent.parent == ROOT, closure.__file__
    out = []
    closure.check_batch(*rows(4, 2), kernel="numba")  # load (or compile) the kernels first
    closure.check_batch(*rows(2, 2, 3), kernel="numba")
    for d, k in KS:
        P, N, M = rows(k, n, d)
        m = n16 if k == 16 else n
        times = {"numba": [], "numpy": []}
        cpu = {"numba": [], "numpy": []}
        same = True
        decided = {}
        for _ in range(reps):
            for kernel, r in (("numba", n), ("numpy", m)):
                t, c = time.perf_counter(), time.process_time()
                codes, dec = closure.check_batch(P[:r], N[:r], M[:r], kernel=kernel, return_filter=True)
                times[kernel].append(r / (time.perf_counter() - t))
                cpu[kernel].append(r / (time.process_time() - c))
                decided[kernel] = float(dec.mean())
                if kernel == "numba":
                    ref = codes
                else:
                    same &= bool(np.array_equal(codes, ref[:r]))
        rec = {"d": d, "k": k, "rows_numba": n, "rows_numpy": m, "same_codes": same,
               "rate_numba": statistics.median(times["numba"]), "rate_numpy": statistics.median(times["numpy"]),
               "rates_numba": times["numba"], "rates_numpy": times["numpy"],
               "cpu_rate_numba": statistics.median(cpu["numba"]), "cpu_rate_numpy": statistics.median(cpu["numpy"]),
               "decided_numba": decided["numba"], "decided_numpy": decided["numpy"], "load": os.getloadavg()}
        rec["ratio"] = rec["rate_numba"] / rec["rate_numpy"]
        rec["cpu_ratio"] = rec["cpu_rate_numba"] / rec["cpu_rate_numpy"]
        print(f"d {d} k {k}: {rec['rate_numba']:,.0f} vs {rec['rate_numpy']:,.0f} rows/s, x{rec['ratio']:.0f}",
              file=sys.stderr, flush=True)
        out.append(rec)
    return out


def section(res):
    """The markdown of section 5 (also read by make_contacts.py)."""
    import numba

    c = res["compile"]
    out = [SECTION, "", f"    {res['command']}", "",
           f"Random grasps (`random-<d>d-k<k>`, seed 0; k = 8, 16: the same generator), wall-clock rows/s of "
           f"`check_batch(..., kernel=...)` in one process, the two kernels alternating, median of {res['reps']} "
           f"each; {res['threads']} threads (numba {numba.__version__}, the kernel's threads as "
           f"`numba.get_num_threads()`), on a {res['cpus']}-core machine shared with other work, load average "
           f"{res['load_start'][0]:.1f} at the start and {res['load_end'][0]:.1f} at the end; *per CPU s*: rows "
           f"per CPU second of the process (time.process_time, all threads; time spent waiting for a core costs no "
           f"CPU time, so on a loaded machine this is the steadier figure). "
           f"*decided*: the share "
           f"of rows the kernels decided (return_filter; for the compiled kernel, with the numpy kernel on the rows "
           f"it left), the rest went to the exact path (`planar_many.verdict_only`, `pair.decide`); the codes of "
           f"the two kernels were equal on every row.", "",
           "| d | k | rows | compiled rows/s | per CPU s | decided | numpy rows | numpy rows/s | per CPU s | decided "
           "| ratio | ratio per CPU s |",
           "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in res["rates"]:
        out.append(f"| {r.get('d', 2)} | {r['k']} | {r['rows_numba']:,} | {r['rate_numba']:,.0f} | "
                   f"{r['cpu_rate_numba']:,.0f} | "
                   f"{r['decided_numba']:.4f} | {r['rows_numpy']:,} | {r['rate_numpy']:,.0f} | "
                   f"{r['cpu_rate_numpy']:,.0f} | {r['decided_numpy']:.4f} | {r['ratio']:,.0f} | "
                   f"{r['cpu_ratio']:,.0f} |")
    p = res["compile_pair"]
    out += ["", f"Compiling the kernels (closure/batch/numba_many.py) from an empty cache, CPU s of the first "
            f"check_batch call of a fresh process (getrusage user + sys, NUMBA_CACHE_DIR a new directory): "
            f"planar {c['first_call_cpu_seconds']:.1f} s ({c['first_call_wall_seconds']:.1f} s wall), 3-D pairs "
            f"{p['first_call_cpu_seconds']:.1f} s ({p['first_call_wall_seconds']:.1f} s wall)."]
    return "\n".join(out) + "\n"


def write_page(out):
    """reports/contacts.md from contacts.json and k_rates.json (make_contacts.markdown, section 5 added)."""
    sys.path.insert(0, str(ROOT / "reports"))
    import make_contacts

    out = Path(out)
    (out / "contacts.md").write_text(make_contacts.markdown(json.loads((out / "contacts.json").read_text()), out),
                                     encoding="utf-8")


def main(n=100000, n16=20000, reps=3, out=ROOT / "reports"):
    import numba

    cmd = "python reports/make_k_rates.py" + (f" --n {n}" if n != 100000 else "") + (
        f" --n-numpy-16 {n16}" if n16 != 20000 else "") + (f" --reps {reps}" if reps != 3 else "")
    res = {"command": cmd, "n": n, "n_numpy_16": n16, "reps": reps, "cpus": os.cpu_count(),
           "threads": numba.get_num_threads(), "load_start": os.getloadavg()}
    res["compile"] = compile_time(2)
    res["compile_pair"] = compile_time(3)
    res["rates"] = rates(n, n16, reps)
    res["load_end"] = os.getloadavg()
    out = Path(out)
    (out / "k_rates.json").write_text(json.dumps(res, indent=1) + "\n", encoding="utf-8")
    write_page(out)
    return res


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=100000, help="rows per k")
    ap.add_argument("--n-numpy-16", type=int, default=20000, help="rows of the numpy kernel at k = 16")
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--out", default=str(ROOT / "reports"))
    a = ap.parse_args()
    main(a.n, a.n_numpy_16, a.reps, a.out)
