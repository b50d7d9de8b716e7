"""Write reports/exactness.{json,md}: does `closure.check` decide and certify every case?

Run from the repository root:

    python reports/make_exactness.py --n 100000 --seed 0 --jobs 2

Sources:

* ``dyadic-collinear-3d``: N random small-integer dyadic collinear 3-D grasps: a
  quarter-integer base point c0 (coordinates k/4, |k| <= 16), a nonzero integer
  direction d in [-3, 3]^3, contacts c0 + t_i d with t_i = k/4 (|k| <= 16, not all
  three equal), nonzero integer normals in [-3, 3]^3 and one mu in
  {0, 1/4, 1/2, 1, 2}; one draw in 8 puts two contacts at one point. Every
  coordinate is exact in floats, so the grasp is exactly collinear. Draw i comes
  from ``numpy.random.default_rng([seed, 0xC011, i])``: the same cases for any
  --jobs and chunking.
* ``issue-11``: the two reproducers of issue 11, item 7.
* every family of `closure.testing.generators`, --per-family cases each (indices 0..K-1
  of ``closure.testing.generators.case(family, seed, index)``).

Per source it counts verdicts, `closure.ExactnessLimit` raised, any other
exception (type and message, first reproducer), certificates for which
`closure.verify` is not True, the kind of evidence (``r.details["evidence"]``
for collinear 3-D grasps, else the contact configuration), and the time.
"""

from __future__ import annotations

import argparse
import ast
import json
import multiprocessing as mp
import os
import platform
import sys
import time
from collections import Counter
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:  # this checkout's closure, in the workers too (spawn copies sys.path)
    sys.path.insert(0, str(ROOT))
MUS = (0.0, 0.25, 0.5, 1.0, 2.0)
COLLINEAR = "dyadic-collinear-3d"
ISSUE = [
    ([[-4.5, -6.75, -2], [-0.5, -2.75, -2], [-1.5, -3.75, -2]], [[-1, -2, 0], [3, 2, 2], [1, -3, -1]], 0.5),
    ([[-3, 0, -2], [-0.5, -5, -4.5], [-3.5, 1, -1.5]], [[0, -3, -2], [3, 0, 0], [-2, 2, -1]], 1.0),
]
KEEP = 10  # reproducers kept per source and kind (the lowest indices)


def _ivec(rng, lo=-3, hi=3):
    while True:
        v = rng.integers(lo, hi + 1, size=3)
        if v.any():
            return v.astype(float)


def dyadic_collinear(seed, i):
    """Draw i: points (3, 3), normals (3, 3), mu (a float); deterministic in (seed, i)."""
    rng = np.random.default_rng([int(seed), 0xC011, int(i)])
    c0 = rng.integers(-16, 17, size=3) / 4.0
    d = _ivec(rng)
    while True:
        k = rng.integers(-16, 17, size=3)
        if rng.integers(0, 8) == 0:  # two contacts at one point
            a, b = rng.choice(3, size=2, replace=False)
            k[b] = k[a]
        if len(set(k.tolist())) > 1:  # three at one point is the coincident case, not collinear
            break
    t = k / 4.0
    P = c0 + t[:, None] * d
    N = np.stack([_ivec(rng) for _ in range(3)])
    return P, N, float(MUS[rng.integers(0, len(MUS))])


def _grasp(source, seed, i):
    if source == COLLINEAR:
        return dyadic_collinear(seed, i)
    if source == "issue-11":
        P, N, m = ISSUE[i]
        return np.array(P, float), np.array(N, float), m
    from closure.testing.generators import case

    return case(source, seed, i)


def _repro(P, N, M):
    mu = np.asarray(M, float)
    mu_s = repr(float(mu.flat[0])) if mu.ndim == 0 or np.all(mu == mu.flat[0]) else repr(mu.tolist())
    return f"closure.check({np.asarray(P).tolist()!r}, {np.asarray(N).tolist()!r}, {mu_s})"


def _evidence(details):
    if "evidence" in details:
        return details["evidence"]
    return f"{details.get('contacts', '?')} contacts, cone point test"


def _new_stats():
    return {"cases": 0, "verdicts": Counter(), "evidence": Counter(), "exactness_limit": 0,
            "exceptions": Counter(), "verify_failed": 0, "uncertified": 0, "exact_fallback_cases": 0,
            "seconds": 0.0, "max_seconds": 0.0, "slowest": None, "reproducers": {}}


def _keep(stats, kind, i, text):
    lst = stats["reproducers"].setdefault(kind, [])
    lst.append((i, text))
    lst.sort()
    del lst[KEEP:]


def run_chunk(task):
    """Check cases start..stop-1 of one source; per-source stats of the chunk."""
    source, seed, start, stop = task
    import closure

    assert Path(closure.__file__).resolve().parent.parent == ROOT, closure.__file__
    s = _new_stats()
    for i in range(start, stop):
        P, N, M = _grasp(source, seed, i)
        t0 = time.perf_counter()
        try:
            r = closure.check(P, N, M)
        except closure.ExactnessLimit:
            s["exactness_limit"] += 1
            _keep(s, "ExactnessLimit", i, _repro(P, N, M))
            r = None
        except Exception as e:  # noqa: BLE001 -- counting every failure is the point
            key = f"{type(e).__name__}: {str(e)[:200]}"
            s["exceptions"][key] += 1
            _keep(s, key, i, _repro(P, N, M))
            r = None
        if r is not None:
            s["verdicts"][r.verdict.name] += 1
            s["evidence"][_evidence(r.details)] += 1
            if (r.details.get("filter") or {}).get("exact_fallbacks"):
                s["exact_fallback_cases"] += 1
            if not r.certified:
                s["uncertified"] += 1
                _keep(s, "uncertified", i, _repro(P, N, M))
            try:
                ok = closure.verify(P, N, M, r.certificate) is True
            except Exception as e:  # noqa: BLE001
                ok = False
                _keep(s, f"verify raised {type(e).__name__}: {str(e)[:200]}", i, _repro(P, N, M))
            if not ok:
                s["verify_failed"] += 1
                _keep(s, "verify failed", i, _repro(P, N, M))
        dt = time.perf_counter() - t0  # check plus verify
        s["cases"] += 1
        s["seconds"] += dt
        if dt > s["max_seconds"]:
            s["max_seconds"], s["slowest"] = dt, (i, _repro(P, N, M))
    return source, s


def _merge(a, b):
    for k in ("cases", "exactness_limit", "verify_failed", "uncertified", "exact_fallback_cases", "seconds"):
        a[k] += b[k]
    for k in ("verdicts", "evidence", "exceptions"):
        a[k].update(b[k])
    if b["max_seconds"] > a["max_seconds"]:
        a["max_seconds"], a["slowest"] = b["max_seconds"], b["slowest"]
    for kind, lst in b["reproducers"].items():
        for i, text in lst:
            _keep(a, kind, i, text)


def tasks(n, per_family, seed, chunk):
    from closure.testing.generators import FAMILIES

    out = [("issue-11", seed, 0, len(ISSUE))]
    out += [(COLLINEAR, seed, s, min(s + chunk, n)) for s in range(0, n, chunk)]
    for f in FAMILIES:
        out += [(f, seed, s, min(s + chunk, per_family)) for s in range(0, per_family, chunk)]
    return out


def _jsonable(stats):
    out = dict(stats)
    for k in ("verdicts", "evidence", "exceptions"):
        out[k] = dict(sorted(stats[k].items(), key=lambda kv: (-kv[1], kv[0])))
    out["seconds"] = round(stats["seconds"], 3)
    out["max_seconds"] = round(stats["max_seconds"], 4)
    out["mean_ms"] = round(1000 * stats["seconds"] / max(stats["cases"], 1), 3)
    out["reproducers"] = {k: [{"index": i, "call": t} for i, t in v] for k, v in stats["reproducers"].items()}
    if "diagnosis" in stats:
        out["diagnosis"] = stats["diagnosis"]
    out["slowest"] = None if stats["slowest"] is None else {"index": stats["slowest"][0],
                                                               "call": stats["slowest"][1]}
    return out


def write_md(data, path):
    V = ("FORCE_CLOSURE", "EQUILIBRIUM", "NO_EQUILIBRIUM")
    S = data["sources"]
    lines = [
        "# Exactness: every case decided and certified?",
        "",
        f"Command: `{data['command']}`  ",
        f"Run {data['finished']} on {data['machine']}, {data['jobs']} processes, {data['wall_seconds']:.0f} s wall.",
        "",
        f"Each case goes through `closure.check`; its certificate through `closure.verify`. Sources: "
        f"`{COLLINEAR}` ({data['n']} random small-integer dyadic collinear 3-D grasps: quarter-integer base "
        "point, integer direction in [-3,3]^3, contacts at t_i = k/4 along it, nonzero integer normals in "
        "[-3,3]^3, mu in {0, 1/4, 1/2, 1, 2}, one draw in 8 with two contacts at one point; see the "
        "script's docstring), the two reproducers of issue 11 item 7 (`issue-11`), and "
        f"{data['per_family']} cases of every family of `closure.testing.generators` (seed {data['seed']}).",
        "",
        "| source | cases | FC | EQ | NO | ExactnessLimit | other exception | verify not True | "
        "exact fallback | mean ms | max s |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    tot = _new_stats()
    for name, s in S.items():
        exc = sum(s["exceptions"].values())
        lines.append(f"| {name} | {s['cases']} | " + " | ".join(str(s["verdicts"].get(v, 0)) for v in V)
                     + f" | {s['exactness_limit']} | {exc} | {s['verify_failed']} | {s['exact_fallback_cases']}"
                     f" | {s['mean_ms']:.1f} | {s['max_seconds']:.2f} |")
        tot["cases"] += s["cases"]
        tot["exactness_limit"] += s["exactness_limit"]
        tot["verify_failed"] += s["verify_failed"]
        tot["exceptions"]["all"] += exc
        tot["verdicts"].update(s["verdicts"])
        tot["exact_fallback_cases"] += s["exact_fallback_cases"]
        tot["seconds"] += s["seconds"]
        tot["max_seconds"] = max(tot["max_seconds"], s["max_seconds"])
    lines.append(f"| **all** | {tot['cases']} | " + " | ".join(str(tot["verdicts"].get(v, 0)) for v in V)
                 + f" | {tot['exactness_limit']} | {tot['exceptions']['all']} | {tot['verify_failed']} | "
                 f"{tot['exact_fallback_cases']} | {1000 * tot['seconds'] / max(tot['cases'], 1):.1f} | "
                 f"{tot['max_seconds']:.2f} |")
    lines += ["", "FC, EQ, NO: FORCE_CLOSURE, EQUILIBRIUM, NO_EQUILIBRIUM. exact fallback: cases where the "
              "float filter fell back to exact arithmetic at least once. Times are check plus verify, per case, "
              "in one process.", ""]
    lines += ["## Evidence for the collinear 3-D grasps", "",
              "`r.details[\"evidence\"]`: which step of `closure.core.collinear.decide_collinear_3d` answered.", "",
              "| evidence | " + " | ".join(k for k in S if any(
                  not e.endswith("cone point test") for e in S[k]["evidence"])) + " |",
              "|---|" + "---:|" * sum(1 for k in S if any(not e.endswith("cone point test")
                                                           for e in S[k]["evidence"]))]
    cols = [k for k in S if any(not e.endswith("cone point test") for e in S[k]["evidence"])]
    kinds = sorted({e for k in cols for e in S[k]["evidence"]},
                   key=lambda e: -sum(S[k]["evidence"].get(e, 0) for k in cols))
    for e in kinds:
        lines.append(f"| {e} | " + " | ".join(str(S[k]["evidence"].get(e, 0)) for k in cols) + " |")
    lines += ["", "## What falls short", ""]
    short = False
    for name, s in S.items():
        for kind, lst in s["reproducers"].items():
            short = True
            count = (s["exactness_limit"] if kind == "ExactnessLimit" else s["verify_failed"]
                     if kind == "verify failed" else s["uncertified"] if kind == "uncertified"
                     else s["exceptions"].get(kind, len(lst)))
            lines.append(f"- **{name}**: {kind} ({count}); first: `{lst[0]['call']}`")
            if kind == "verify failed":
                for r, g in zip(lst, s.get("diagnosis", [])):
                    lines.append(f"  - index {r['index']}: {g['verdict']} by \"{g['evidence']}\" in "
                                 f"{g['check_seconds']} s; the certificate has {g['radicands']} radicands "
                                 f"(verify's bound: {g['max_radicands']}) and {g['certificate_chars']:,} characters "
                                 f"of JSON; verify: {g['verify']}. `{r['call']}`")
    if not short:
        lines.append("Nothing: no ExactnessLimit, no other exception, every certificate verified.")
    slow = max(S.items(), key=lambda kv: kv[1]["max_seconds"])
    lines += ["", f"Slowest case: {slow[1]['max_seconds']:.2f} s ({slow[0]}): `{slow[1]['slowest']['call']}`", ""]
    path.write_text("\n".join(lines) + "\n")


def diagnose(call):
    """Why a kept certificate did not verify: re-check the grasp and measure its certificate."""
    import closure
    from closure.core.certificate import BOUNDS

    P, N, M = ast.literal_eval(call[len("closure.check"):])  # our own repr: three lists and a float
    t0 = time.perf_counter()
    r = closure.check(P, N, M)
    dt = time.perf_counter() - t0
    c = r.certificate or {}
    text = json.dumps(c)
    return {"verdict": r.verdict.name, "evidence": r.details.get("evidence"), "check_seconds": round(dt, 2),
            "radicands": len(c.get("radicands", [])), "certificate_chars": len(text),
            "max_radicands": BOUNDS["MAX_RADICANDS"], "verify": closure.verify(P, N, M, c) is True}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=100000, help="random dyadic collinear 3-D grasps (default 100000)")
    ap.add_argument("--per-family", type=int, default=300, help="cases of each generator family (default 300)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--jobs", type=int, default=2, help="worker processes (default 2)")
    ap.add_argument("--chunk", type=int, default=250, help="cases per task (default 250)")
    ap.add_argument("--json", type=Path, default=ROOT / "reports" / "exactness.json")
    ap.add_argument("--md", type=Path, default=ROOT / "reports" / "exactness.md")
    a = ap.parse_args(argv)
    command = (f"python reports/make_exactness.py --n {a.n} --per-family {a.per_family} --seed {a.seed} "
               f"--jobs {a.jobs}")
    work = tasks(a.n, a.per_family, a.seed, a.chunk)
    order = ["issue-11", COLLINEAR] + [t[0] for t in work if t[0] not in ("issue-11", COLLINEAR)]
    stats = {k: _new_stats() for k in dict.fromkeys(order)}
    t0 = time.time()
    done = 0
    with mp.get_context("spawn").Pool(a.jobs) as pool:
        for source, s in pool.imap_unordered(run_chunk, work, chunksize=1):
            _merge(stats[source], s)
            done += 1
            if done % 20 == 0 or done == len(work):
                print(f"{done}/{len(work)} tasks, {time.time() - t0:.0f} s", file=sys.stderr, flush=True)
    wall = time.time() - t0
    import closure

    for st in stats.values():
        for kind, lst in st["reproducers"].items():
            if kind == "verify failed":
                st.setdefault("diagnosis", [diagnose(t) for _, t in lst[:3]])

    data = {"command": command, "n": a.n, "per_family": a.per_family, "seed": a.seed, "jobs": a.jobs,
            "closure_version": closure.__version__, "python": platform.python_version(),
            "machine": f"{platform.machine()}, {os.cpu_count()} cpus",
            "finished": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()), "wall_seconds": round(wall, 1),
            "sources": {k: _jsonable(v) for k, v in stats.items()}}
    a.json.write_text(json.dumps(data, indent=1) + "\n")
    write_md(data, a.md)
    print(f"wrote {a.json} and {a.md} in {wall:.0f} s", file=sys.stderr)


if __name__ == "__main__":
    main()
