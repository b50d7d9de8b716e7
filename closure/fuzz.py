"""Fuzzing campaigns: seeded shards, an append-only log, resume, summary, case files.

A campaign is ``n`` cases spread over families; family f's cases are
split into shards ``(f, seed, shard)`` of ``shard_size`` consecutive indices.
Each shard runs every method (`closure.harness`) and appends one JSON line
to ``OUT/log.jsonl``, flushed and fsynced, so a campaign killed at any
moment (``kill -9`` included) loses at most the shards in flight; ``resume``
drops a torn last line, skips the shards already logged and runs the rest.
The summary is computed from the log alone, in shard order, so a resumed
campaign ends with exactly the summary of an uninterrupted one (timings,
kept apart under ``"speed"``, excepted).

Real disagreements are counted per signature (method, truth, answer,
family); the first ``KEEP`` examples of each, in shard order, are shrunk
(`shrink`) and written as case files under ``OUT/cases/``, named by their
id (a hash of the inputs), so repeats of one small case are one file.
"""

from __future__ import annotations

import json
import math
import os
import platform
import time
from collections import Counter

import numpy as np

from . import harness as H
from .generators import FAMILIES, cases

__all__ = ["plan", "run_shard", "campaign", "summarize", "shrink", "write_case", "DEFAULT_N"]

#: examples of each disagreement signature kept in a shard line and in the summary
KEEP = 3
#: of those, how many are shrunk into case files (shrinking costs about a second a case)
SHRINK = 1
#: about a minute on the 2-core reference machine across all families and methods
DEFAULT_N = 900
#: signed bins of the margin histograms ("near zero" in decades)
MARGIN_EDGES = [-math.inf, -1e-1, -1e-2, -1e-3, -1e-4, -1e-6, -1e-9, 0.0, 1e-9, 1e-6, 1e-4, 1e-3, 1e-2, 1e-1,
                math.inf]
LOG, PARAMS = "log.jsonl", "campaign.json"


def _hex(a):
    return np.vectorize(float.hex, otypes=[object])(np.asarray(a, dtype=float)).tolist()


def _unhex(a):
    return np.vectorize(float.fromhex, otypes=[float])(np.asarray(a, dtype=object))


def plan(n, seed, families, shard_size):
    """Shard specs (dicts) of a campaign, in their canonical order."""
    per = [n // len(families) + (1 if i < n % len(families) else 0) for i in range(len(families))]
    specs = []
    for fam, count in zip(families, per):
        for s in range(0, count, shard_size):
            specs.append({"family": fam, "seed": seed, "shard": s // shard_size, "start": s,
                          "count": min(shard_size, count - s)})
    return specs


def _key(spec):
    return f"{spec['family']}/{spec['seed']}/{spec['shard']}"


def run_shard(spec, methods, threads=None):
    """Run one shard; returns its log line (a JSON-ready dict). Deterministic but for 'speed'."""
    if threads:
        try:
            import numba

            numba.set_num_threads(threads)
        except (ImportError, ValueError):
            pass
    if "socp-cvxpy" in methods:
        # the compiled cvxpy model carries state between solves (margins move by ~1e-13 with the order
        # of earlier problems), so each shard starts from a fresh one: answers independent of scheduling
        from oracles import socp

        socp._CVXPY_CACHE.clear()
    fam, dim = spec["family"], FAMILIES[spec["family"]].dim
    t0 = time.perf_counter()
    P, N, M = cases(fam, spec["seed"], spec["start"], spec["count"])
    timer = H.Timer()
    timer.add("generate", time.perf_counter() - t0)
    true, decided, answers = H.run_cases(fam, P, N, M, methods, timer)
    verdicts = {"truth": dict(Counter(true))}
    relations, margins, real_counts, examples = {}, {}, Counter(), {}
    for m in methods:
        verdicts[m] = dict(Counter(v for v, _ in answers[m]))
        rel = Counter()
        hist = [0] * (len(MARGIN_EDGES) - 1)
        for k, ((v, mg), t) in enumerate(zip(answers[m], true)):
            r = H.relation(m, v, t, dim)
            rel[r or "no-truth"] += 1
            if mg is not None and math.isfinite(mg):
                hist[int(np.searchsorted(MARGIN_EDGES, mg, side="right")) - 1] += 1
            if r == "real":
                sig = H.signature(m, t, v, fam)
                real_counts[sig] += 1
                ex = examples.setdefault(sig, [])
                if len(ex) < KEEP:
                    ex.append({"index": spec["start"] + k, "method": m, "truth": t, "verdict": v,
                               "inputs": {"points": _hex(P[k]), "normals": _hex(N[k]), "mu": _hex(M[k])}})
        relations[m] = dict(rel)
        margins[m] = hist
    names = ["truth"] + list(methods)
    cols = [true] + [[v for v, _ in answers[m]] for m in methods]
    pairs = {}
    for i in range(len(names)):
        for j in range(i + 1, len(names)):
            both = eq = 0
            binary = H.is_binary(names[i]) or H.is_binary(names[j])
            for a, b in zip(cols[i], cols[j]):
                if a in _DECIDED and b in _DECIDED:
                    both += 1
                    eq += (a == b) if not binary else ((a == "FORCE_CLOSURE") == (b == "FORCE_CLOSURE"))
            pairs[f"{names[i]}|{names[j]}"] = [both, eq]
    return {"key": _key(spec), "spec": spec, "dim": dim, "n": spec["count"], "filter_decided": decided,
            "verdicts": verdicts, "relations": relations, "margins": margins, "pairs": pairs,
            "real": dict(real_counts), "examples": examples, "speed": {k: round(v, 6) for k, v in timer.t.items()}}


_DECIDED = ("FORCE_CLOSURE", "EQUILIBRIUM", "NO_EQUILIBRIUM")


# ---- the log ----------------------------------------------------------------------

def _read_log(path):
    """Good lines of a log, and whether a torn line had to be dropped."""
    good, torn = [], False
    if not os.path.exists(path):
        return good, torn
    with open(path, "rb") as fh:
        data = fh.read()
    for raw in data.split(b"\n"):
        if not raw.strip():
            continue
        try:
            good.append(json.loads(raw))
        except (json.JSONDecodeError, UnicodeDecodeError):
            torn = True  # a line cut by a kill: its shard runs again
    return good, torn


def _append(fh, line):
    fh.write(json.dumps(line, sort_keys=True) + "\n")
    fh.flush()
    os.fsync(fh.fileno())


def _params(n, seed, families, methods, shard_size):
    return {"format": "closure-campaign/1", "n": n, "seed": seed, "families": list(families),
            "methods": list(methods), "shard_size": shard_size}


def campaign(out, *, n=DEFAULT_N, seed=0, families=None, methods=None, shard_size=25, jobs=1, resume=False,
             scheduler=None, progress=True):
    """Run (or resume) a campaign into directory `out`; returns the summary dict."""
    from .verdict import InvalidGrasp

    families = list(families or FAMILIES)
    methods = list(methods or H.METHODS)
    for f in families:
        if f not in FAMILIES:
            raise InvalidGrasp(f"family {f!r}: choose from {', '.join(FAMILIES)}")
    for m in methods:
        H.resolve(m)  # unknown names and unimportable plug-ins fail here, before any work
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise InvalidGrasp(f"n is {n!r}: give a positive integer")
    if shard_size < 1 or jobs < 1:
        raise InvalidGrasp("shard_size and jobs must be >= 1")
    os.makedirs(out, exist_ok=True)
    ppath, lpath = os.path.join(out, PARAMS), os.path.join(out, LOG)
    params = _params(n, seed, families, methods, shard_size)
    if os.path.exists(ppath):
        old = json.loads(open(ppath, encoding="utf-8").read())
        if resume:
            params = old  # --resume continues the campaign as it was started
            n, seed, families, methods, shard_size = (old[k] for k in ("n", "seed", "families", "methods",
                                                                       "shard_size"))
        elif old != params:
            raise InvalidGrasp(f"out {out!r} holds a campaign with other settings (n={old['n']}, "
                               f"seed={old['seed']}, ...): continue it with --resume, or choose a new --out")
        # the same settings: the same campaign, continued (an append-only log makes this safe)
    else:
        if resume:
            raise InvalidGrasp(f"out {out!r} holds no campaign to resume (no {PARAMS})")
        with open(ppath, "w", encoding="utf-8") as fh:
            json.dump(params, fh, indent=1)
    lines, torn = _read_log(lpath)
    if torn:  # rewrite without the torn line, atomically, so appends start on a clean line
        tmp = lpath + ".tmp"
        with open(tmp, "w", encoding="utf-8") as fh:
            for line in lines:
                fh.write(json.dumps(line, sort_keys=True) + "\n")
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, lpath)
    done = {line["key"] for line in lines}
    specs = [s for s in plan(n, seed, families, shard_size) if _key(s) not in done]
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=n, initial=n - sum(s["count"] for s in specs), unit="case", dynamic_ncols=True,
                   desc="closure fuzz")
    real_so_far = sum(sum(line["real"].values()) for line in lines)
    t_start = time.perf_counter()
    with open(lpath, "a", encoding="utf-8") as fh:
        for line in _execute(specs, methods, jobs, scheduler):
            _append(fh, line)
            real_so_far += sum(line["real"].values())
            if bar is not None:
                bar.update(line["n"])
                bar.set_postfix(disagreements=real_so_far)
    if bar is not None:
        bar.close()
    summary = summarize(out, wall_seconds=time.perf_counter() - t_start)
    return summary


def _execute(specs, methods, jobs, scheduler):
    """Yield shard lines as they complete (in any order)."""
    if not specs:
        return
    if scheduler is not None:
        from distributed import Client, as_completed

        client = scheduler if isinstance(scheduler, Client) else Client(scheduler)
        try:
            futures = client.map(run_shard, specs, methods=methods, pure=False)
            for fut in as_completed(futures):
                yield fut.result()
        finally:
            if client is not scheduler:
                client.close()
        return
    if jobs == 1:
        for s in specs:
            yield run_shard(s, methods)
        return
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed

    with ProcessPoolExecutor(max_workers=jobs, mp_context=multiprocessing.get_context("spawn")) as ex:
        futs = [ex.submit(run_shard, s, methods, max(1, (os.cpu_count() or 1) // jobs)) for s in specs]
        for f in as_completed(futs):
            yield f.result()


# ---- shrinking and case files --------------------------------------------------------

def _bits(x):
    if x == 0:
        return 0
    num, den = abs(float(x)).as_integer_ratio()
    return num.bit_length() + den.bit_length() + (1 if x < 0 else 0)


def _complexity(P, N, M):
    return sum(_bits(x) for x in np.concatenate([np.ravel(P), np.ravel(N), np.ravel(M)]))


def _candidates(P, N, M):
    """Simpler variants of a case, simplest first."""
    for simple in (0.0, 0.25, 0.5, 1.0):
        for i in range(3):
            if M[i] != simple:
                M2 = M.copy()
                M2[i] = simple
                yield P, N, M2
    if np.any(P[0] != 0):
        yield P - P[0], N, M
    for k in range(0, 9):
        g = 2.0 ** k
        yield np.round(P * g) / g, N, M
        scale = 2.0 ** np.ceil(np.log2(np.max(np.abs(N), axis=1, keepdims=True)))
        Nn = np.round(N / scale * g) / g
        if np.all(np.any(Nn != 0, axis=1)):
            yield P, Nn, M
        yield P, N, np.round(M * g) / g
    for A_idx in (0, 1):
        for i in range(3):
            for t in range(P.shape[1]):
                A = (P, N)[A_idx]
                if A[i, t] != 0:
                    B = A.copy()
                    B[i, t] = 0.0
                    if A_idx == 1 and not B[i].any():
                        continue
                    yield (B, N, M) if A_idx == 0 else (P, B, M)


#: cases simpler than this (bits of all their numbers) are kept as they are: the exact families
#: already build small dyadic cases, and each shrinking step costs an exact check
SMALL = 256


def shrink(method, P, N, M, true, verdict, *, budget=40, fn=None):
    """A simpler case with the same disagreement (method answers `verdict`, truth is `true`).

    Greedy: try the candidates of `_candidates` (simpler mu, a translation to
    the origin, coordinates rounded to coarser dyadic grids, zeroed
    coordinates), keep the first that shows the same disagreement, repeat;
    at most `budget` checks, so the result is deterministic.
    """
    from .api import check

    fn = fn or H.resolve(method)
    dim = P.shape[1]

    def same(p, q, m):
        try:
            t = check(p, q, m).verdict.name
        except Exception:  # invalid or beyond exactness: not the same disagreement
            return False
        if t != true:
            return False
        v = H.run_method(method, p, q, m, fn)[0]
        return v == verdict and H.relation(method, v, t, dim) == "real"

    P, N, M = (np.array(a, dtype=float) for a in (P, N, M))
    best = _complexity(P, N, M)
    if best <= SMALL:
        return P, N, M
    improved = True
    while improved and budget > 0:
        improved = False
        for cand in _candidates(P, N, M):
            c = _complexity(*cand)
            if c >= best:
                continue
            budget -= 1
            if same(*cand):
                (P, N, M), best, improved = (np.array(a, dtype=float) for a in cand), c, True
                break
            if budget <= 0:
                break
    return P, N, M


def versions():
    import importlib.metadata as md

    from . import __version__

    out = {"closure": __version__, "python": platform.python_version()}
    for pkg in ("numpy", "scipy", "cvxpy", "clarabel", "numba"):
        try:
            out[pkg] = md.version(pkg)
        except md.PackageNotFoundError:
            out[pkg] = None
    out["qhull"] = "from scipy " + str(out["scipy"])
    return out


def write_case(directory, P, N, M, methods, *, generator, signature=None, original=None, note=None):
    """Run every method on one case and write its case file; returns (id, path)."""
    from .case import FORMAT, case_id
    from .contact import as_grasp

    g = as_grasp(P, N, M)
    results = {}
    for m in methods:
        v, margin, raw = H.run_method(m, g.points, g.normals, g.mu)
        results[m] = {"verdict": v, "margin": margin, "raw": _jsonable(raw)}
    t = H.run_method("check", g.points, g.normals, g.mu)
    cid = case_id(g)
    data = {"format": FORMAT, "id": cid,
            "inputs": {"points": _hex(g.points), "normals": _hex(g.normals), "mu": _hex(g.mu)},
            "generator": generator, "signature": signature, "original_inputs": original, "note": note,
            "truth": t[0], "results": results, "versions": versions()}
    os.makedirs(directory, exist_ok=True)
    path = os.path.join(directory, f"{cid}.json")
    with open(path, "w", encoding="utf-8") as fh:
        json.dump(data, fh, indent=1)
    return cid, path


def _jsonable(x):
    return json.loads(json.dumps(x, default=lambda o: o.item() if hasattr(o, "item") else str(o)))


# ---- summary ----------------------------------------------------------------------------

def summarize(out, wall_seconds=None, write=True):
    """Aggregate the log of `out` (in shard order) into summary.json / summary.md, plots and cases."""
    params = json.loads(open(os.path.join(out, PARAMS), encoding="utf-8").read())
    lines, _ = _read_log(os.path.join(out, LOG))
    order = {_key(s): i for i, s in enumerate(plan(params["n"], params["seed"], params["families"],
                                                    params["shard_size"]))}
    by_key = {}
    for line in lines:
        by_key.setdefault(line["key"], line)  # a shard logged twice (killed after its write): once
    lines = sorted((ln for k, ln in by_key.items() if k in order), key=lambda ln: order[ln["key"]])
    methods = params["methods"]
    verdicts, relations, margins, pairs, real, examples = {}, {}, {}, {}, Counter(), {}
    speed, cases_n, decided = Counter(), 0, 0
    for ln in lines:
        fam = ln["spec"]["family"]
        cases_n += ln["n"]
        decided += ln["filter_decided"]
        for m, c in ln["verdicts"].items():
            tgt = verdicts.setdefault(m, {}).setdefault(fam, Counter())
            tgt.update(c)
        for m, c in ln["relations"].items():
            relations.setdefault(m, Counter()).update(c)
            relations.setdefault(f"{m} [{fam}]", Counter()).update(c)
        for m, h in ln["margins"].items():
            margins[m] = [a + b for a, b in zip(margins.get(m, [0] * len(h)), h)]
        for p, (b, e) in ln["pairs"].items():
            acc = pairs.setdefault(p, [0, 0])
            acc[0] += b
            acc[1] += e
        real.update(ln["real"])
        for sig, ex in ln["examples"].items():
            keep = examples.setdefault(sig, [])
            for x in ex:
                if len(keep) < KEEP:
                    keep.append({**x, "family": fam, "seed": ln["spec"]["seed"]})
        speed.update(ln["speed"])
    summary = {
        "params": params, "cases": cases_n, "shards": len(lines), "complete": len(lines) == len(order),
        "filter_fallback_rate": (1 - decided / cases_n) if cases_n else 0.0,
        "verdicts": {m: {f: dict(sorted(c.items())) for f, c in fams.items()} for m, fams in verdicts.items()},
        "relations": {m: dict(sorted(c.items())) for m, c in sorted(relations.items())},
        "agreement": {p: {"both_decided": b, "equal": e, "rate": (e / b if b else None)} for p, (b, e) in pairs.items()},
        "margin_bins": MARGIN_EDGES[1:-1], "margins": margins,
        "disagreements": [], "versions": versions(),
        "speed": {"cases_per_second": {m: (cases_n / t if t > 0 else None) for m, t in speed.items()},
                  "seconds": dict(speed), "wall_seconds": wall_seconds},
    }
    if write:
        cdir = os.path.join(out, "cases")
        for sig in sorted(real):
            ids = []
            for x in examples.get(sig, [])[:SHRINK]:
                P, N, M = (_unhex(x["inputs"][k]) for k in ("points", "normals", "mu"))
                Ps, Ns, Ms = shrink(x["method"], P, N, M, x["truth"], x["verdict"])
                cid, _ = write_case(cdir, Ps, Ns, Ms, methods, signature=sig, original=x["inputs"],
                                    generator={"family": x["family"], "seed": x["seed"], "index": x["index"]})
                if cid not in ids:
                    ids.append(cid)
            summary["disagreements"].append({"signature": sig, "count": real[sig], "cases": ids})
        from .campaign_report import markdown, plots

        summary["plots"] = plots(summary, out)
        with open(os.path.join(out, "summary.json"), "w", encoding="utf-8") as fh:
            json.dump(summary, fh, indent=1, sort_keys=True)
        with open(os.path.join(out, "summary.md"), "w", encoding="utf-8") as fh:
            fh.write(markdown(summary))
    else:
        summary["disagreements"] = [{"signature": s, "count": real[s]} for s in sorted(real)]
    return summary
