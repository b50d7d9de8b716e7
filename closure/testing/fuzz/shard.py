"""One shard: every method on its cases, and the log line that records it (`run_shard`).

A line holds counts (verdicts, relations to the truth, margin histograms, pairwise agreement),
the real disagreements per signature ``"method: truth -> answer [family]"`` and the first
``KEEP`` examples of each, their inputs as float.hex strings (exact).
"""

from __future__ import annotations

import math
import time
from collections import Counter

import numpy as np

from closure.testing import harness as H
from closure.testing.fuzz.settings import shard_key
from closure.testing.generators import FAMILIES, cases

#: examples of each disagreement signature kept in a shard line and in the summary
KEEP = 3
#: signed bins of the margin histograms ("near zero" in decades)
MARGIN_EDGES = [-math.inf, -1e-1, -1e-2, -1e-3, -1e-4, -1e-6, -1e-9, 0.0, 1e-9, 1e-6, 1e-4, 1e-3, 1e-2, 1e-1,
                math.inf]


def to_hex(a):
    return np.vectorize(float.hex, otypes=[object])(np.asarray(a, dtype=float)).tolist()


def from_hex(a):
    return np.vectorize(float.fromhex, otypes=[float])(np.asarray(a, dtype=object))


def run_shard(spec, methods, threads=None, *, plugins=()):
    """Run one shard; returns its log line (a JSON-ready dict). Deterministic but for 'speed'.

    `plugins`: the plug-in names among `methods` that the caller allows to be imported (the
    campaign passes those given on its command line)."""
    if threads:
        try:
            import numba

            numba.set_num_threads(threads)
        except (ImportError, ValueError):
            pass
    if "socp-cvxpy" in methods:
        # the compiled cvxpy model carries state between solves (margins move by ~1e-13 with the order
        # of earlier problems), so each shard starts from a fresh one: answers independent of scheduling
        import oracles

        oracles.reset()
    fam, dim = spec["family"], FAMILIES[spec["family"]].dim
    t0 = time.perf_counter()
    P, N, M = cases(fam, spec["seed"], spec["start"], spec["count"])
    timer = H.Timer()
    timer.add("generate", time.perf_counter() - t0)
    loaded = H.load_plugins(plugins)
    true, decided, answers = H.run_cases(fam, P, N, M, methods, timer, plugins=loaded)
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
                               "inputs": {"points": to_hex(P[k]), "normals": to_hex(N[k]), "mu": to_hex(M[k])}})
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
                if a in DECIDED and b in DECIDED:
                    both += 1
                    eq += (a == b) if not binary else ((a == "FORCE_CLOSURE") == (b == "FORCE_CLOSURE"))
            pairs[f"{names[i]}|{names[j]}"] = [both, eq]
    return {"key": shard_key(spec), "spec": spec, "dim": dim, "n": spec["count"], "filter_decided": decided,
            "verdicts": verdicts, "relations": relations, "margins": margins, "pairs": pairs,
            "real": dict(real_counts), "examples": examples, "speed": {k: round(v, 6) for k, v in timer.t.items()}}


DECIDED = ("FORCE_CLOSURE", "EQUILIBRIUM", "NO_EQUILIBRIUM")
#: every answer a method or the truth can have in a log line
ANSWERS = DECIDED + ("UNKNOWN", H.ERROR, H.UNVERIFIED, H.LIMIT, "INVALID")


def sig_method(sig):
    return sig.split(": ", 1)[0]  # method names hold no ": " (a plug-in is module:function)
