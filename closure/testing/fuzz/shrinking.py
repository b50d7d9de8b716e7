"""Shrinking a disagreement to a simpler case (`shrink`), and writing case files (`write_case`).

A case file holds the inputs as float.hex strings, every method's answer on them, the truth and
the versions of the software that gave them (`versions`); it is named by the case's id (a hash
of the inputs) and written whole.
"""

from __future__ import annotations

import json
import math
import os

import numpy as np

from closure.testing import harness as H
from closure.testing.fuzz.files import write_atomic
from closure.testing.fuzz.shard import to_hex
from closure.testing.versions import versions


def _bits(x):
    if x == 0:
        return 0
    num, den = abs(float(x)).as_integer_ratio()
    return num.bit_length() + den.bit_length() + (1 if x < 0 else 0)


def complexity(P, N, M):
    return sum(_bits(x) for x in np.concatenate([np.ravel(P), np.ravel(N), np.ravel(M)]))


def _candidates(P, N, M):
    """Simpler variants of a case, simplest first."""
    for simple in (0.0, 0.25, 0.5, 1.0):
        for i in range(len(M)):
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
        for i in range(P.shape[0]):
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


def shrink(method, P, N, M, true, verdict, *, budget=40, fn=None, plugins=None):
    """A simpler case with the same disagreement (method answers `verdict`, truth is `true`).

    Greedy: try the candidates of `_candidates` (simpler mu, a translation to
    the origin, coordinates rounded to coarser dyadic grids, zeroed
    coordinates), keep the first that shows the same disagreement, repeat;
    at most `budget` checks, so the result is deterministic.
    """
    from closure.api import check

    fn = fn or H.resolve(method, plugins)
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
    if complexity(P, N, M) <= SMALL:
        return P, N, M
    return greedy(P, N, M, same, budget)


def greedy(P, N, M, same, budget, *, until_small=False):
    """The greedy walk of `shrink`: the first simpler candidate for which same(p, q, m) holds is kept,
    at most `budget` tries; with until_small, the walk also stops once the case is at most SMALL bits
    (closure.testing.causes.shrink_cause)."""
    best = complexity(P, N, M)
    improved = True
    while improved and budget > 0 and not (until_small and best <= SMALL):
        improved = False
        for cand in _candidates(P, N, M):
            c = complexity(*cand)
            if c >= best:
                continue
            budget -= 1
            if same(*cand):
                (P, N, M), best, improved = (np.array(a, dtype=float) for a in cand), c, True
                break
            if budget <= 0:
                break
    return P, N, M


def write_case(directory, P, N, M, methods, *, generator, signature=None, original=None, note=None, plugins=None):
    """Run every method on one case and write its case file; returns (id, path). Plug-ins run
    from `plugins` ({name: callable}) only."""
    from closure.contact import as_grasp
    from closure.testing.case import FORMAT, case_id

    g = as_grasp(P, N, M)
    results = {}
    for m in methods:
        v, margin, raw = H.run_method(m, g.points, g.normals, g.mu, plugins=plugins)
        margin = margin if margin is not None and math.isfinite(margin) else None
        results[m] = {"verdict": v, "margin": margin, "raw": _jsonable(raw)}
    t = H.run_method("check", g.points, g.normals, g.mu)
    cid = case_id(g)
    data = {"format": FORMAT, "id": cid,
            "inputs": {"points": to_hex(g.points), "normals": to_hex(g.normals), "mu": to_hex(g.mu)},
            "generator": generator, "signature": signature, "original_inputs": original, "note": note,
            "truth": t[0], "results": results, "versions": versions()}
    os.makedirs(directory, exist_ok=True)
    if os.path.islink(directory) or not os.path.isdir(directory):
        from closure.testing.case import FileError

        raise FileError(f"{directory} is a symbolic link or not a folder: closure never writes through links; "
                        "remove it")
    path = os.path.join(directory, f"{cid}.json")
    write_atomic(path, json.dumps(data, indent=1))
    return cid, path


def _jsonable(x):
    # NaN and infinities become the strings "NaN", "Infinity": a case file is strict JSON (load_case
    # refuses those tokens)
    return json.loads(json.dumps(x, default=lambda o: o.item() if hasattr(o, "item") else str(o)),
                      parse_constant=str)
