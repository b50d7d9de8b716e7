"""`closure paper`: the paper's Section IV examples, reproduced and cross-checked.

Experiments (docs/design.md, section "The paper's examples"):

* ``cube``: a cube of side 3, friction half-angle 10 degrees;
* ``cone``: base radius 1, slant height sqrt(10) (height 3), 10 and 20 degrees;
* ``cone-slant-10``: the literal reading of the extracted text, slant 10.

Each draws ``n`` contact triples (three independent contacts) with a seeded
generator, decides them with `check_batch`, and reports the force-closure
count with a 95% Clopper-Pearson interval (beside the paper's published count,
with a two-sided unconditional test of the two samples,
`paper_counts.compare`, where the paper gives one), the split of verdicts, the
configuration classes (which surfaces the contacts lie on), CPU time per
grasp, and the agreement of the SOCP and hull oracles on the first
``oracle_n`` of the same triples. Sampling conventions: ``area`` (uniform by
area, the default) and, for the cone, ``equal`` (base or lateral surface with
probability 1/2 each, then uniform on it). For the cube both conventions are
the same distribution (equal faces), so only ``area`` is run.
"""

from __future__ import annotations

import math
import time
from collections import Counter

import numpy as np

from closure.api import check
from closure.batch.driver import check_batch
from closure.studies.paper_counts import PUBLISHED, compare
from closure.testing.objects import Box, Cone
from closure.verdict import Verdict

__all__ = ["EXPERIMENTS", "configuration", "run", "table"]

#: (name, object, friction half-angles in degrees, sampling conventions)
EXPERIMENTS = (
    ("cube", lambda: Box(3.0), (10,), ("area",)),
    ("cone", lambda: Cone(1.0, slant=math.sqrt(10.0)), (10, 20), ("area", "equal")),
    ("cone-slant-10", lambda: Cone(1.0, slant=10.0), (10, 20), ("area", "equal")),
)

_BOX_CLASS = {
    (3, False): "3 on one face",
    (2, True): "2 + 1 on opposite faces",
    (2, False): "2 + 1 on adjacent faces",
    (1, True): "1 + 1 on opposite faces, 1 on a side face",
    (1, False): "1 + 1 + 1 on three mutually adjacent faces",
}


def configuration(obj, labels) -> list:
    """Configuration class of each contact triple (labels: (n, 3) surface ids).

    Box: by how many contacts share a face and whether two faces are opposite
    (faces 2a and 2a+1 are opposite); the paper's Fig. 11(a) is
    "2 + 1 on opposite faces", Fig. 11(b) "1 + 1 on opposite faces, 1 on a
    side face". Other objects: the multiset of surface names, e.g.
    "base + lateral + lateral".
    """
    labels = np.asarray(labels)
    out = []
    for row in labels:
        if isinstance(obj, Box):
            counts = Counter(int(f) for f in row)
            axes = Counter(int(f) // 2 for f in counts)
            opposite = any(c == 2 for c in axes.values())
            out.append(_BOX_CLASS[(max(counts.values()), opposite)])
        else:
            out.append(" + ".join(sorted(obj.surfaces[int(f)] for f in row)))
    return out


def _interval(k, n):
    from scipy.stats import binomtest

    if n == 0:
        return (0.0, 1.0)
    ci = binomtest(k, n).proportion_ci(confidence_level=0.95, method="exact")
    return (float(ci.low), float(ci.high))


def _oracle_agreement(P, N, mu, codes, k):
    import oracles
    from closure.testing.harness import relation

    out = {}
    for name in ("socp", "hull-inner"):
        f = oracles.get(name)
        rel = Counter()
        t = time.perf_counter()
        for i in range(k):
            r = relation(name, f(P[i], N[i], mu).verdict.name, Verdict(int(codes[i])).name, 3)
            rel["wrong" if r == "real" else r] += 1
        dt = time.perf_counter() - t
        out[name] = {"rows": k, **{r: rel.get(r, 0) for r in ("agree", "unknown", "expected", "wrong")},
                     "grasps_per_second": k / dt if dt > 0 else None}
    return out


def run_one(obj, angle, convention, n, seed, oracle_n, scalar_n=200):
    """One experiment: a dict of counts, classes, times and oracle agreement."""
    mu = math.tan(math.radians(angle))
    rng = np.random.default_rng(seed)
    P, N, L = obj.sample_grasps(n, rng, surface_weights=convention)
    t, c = time.perf_counter(), time.process_time()
    codes, decided = check_batch(P, N, mu, return_filter=True)
    wall, cpu = time.perf_counter() - t, time.process_time() - c
    k_s = min(scalar_n, n)
    t = time.process_time()
    for i in range(k_s):
        check(P[i], N[i], mu)
    scalar_cpu = (time.process_time() - t) / k_s if k_s else None
    classes = configuration(obj, L)
    fc = codes == int(Verdict.FORCE_CLOSURE)
    n_fc = int(fc.sum())
    by_class = Counter(cl for cl, f in zip(classes, fc) if f)
    all_classes = Counter(classes)
    return {
        "mu": mu, "half_angle_degrees": angle, "convention": convention, "n": n, "seed": seed,
        "force_closure": n_fc, "force_closure_ci95": _interval(n_fc, n),
        "verdicts": {v.name: int(np.sum(codes == int(v)))
                     for v in (Verdict.FORCE_CLOSURE, Verdict.EQUILIBRIUM, Verdict.NO_EQUILIBRIUM)},
        "classes_force_closure": dict(by_class.most_common()),
        "classes_sampled": dict(all_classes.most_common()),
        "filter_decided": float(decided.mean()) if n else 1.0,
        "cpu_us_per_grasp_batch": 1e6 * cpu / n if n else None,
        "wall_us_per_grasp_batch": 1e6 * wall / n if n else None,
        "cpu_us_per_grasp_scalar_check": 1e6 * scalar_cpu if scalar_cpu is not None else None,
        "oracles": _oracle_agreement(P, N, mu, codes, min(oracle_n, n)) if oracle_n else {},
        "published": None,
        "_samples": (P, N, L, codes, classes),
    }


def run(n=10_000, seed=0, oracle_n=1000, experiments=None, progress=None):
    """Every experiment (or the named ones); seeds are derived per experiment, so subsets agree."""
    res = {"n": n, "seed": seed, "oracle_n": oracle_n, "experiments": []}
    warm = np.random.default_rng(0).standard_normal((2, 4, 3, 3))
    check_batch(warm[0], warm[1], 0.5)  # load (or compile) the kernel before anything is timed
    for e_idx, (name, make, angles, conventions) in enumerate(EXPERIMENTS):
        if experiments and name not in experiments:
            continue
        obj = make()
        for angle in angles:
            for c_idx, conv in enumerate(conventions):
                # the same triples for every angle of one object and convention: counts are comparable
                r = run_one(obj, angle, conv, n, [seed, e_idx, c_idx], oracle_n)
                r["experiment"] = name
                r["object"] = _describe(obj)
                k_paper = PUBLISHED.get((name, angle))
                if k_paper is not None and conv == "area":  # the paper's reading; its cone is height 3
                    r["published"] = compare(r["force_closure"], n, k_paper)
                res["experiments"].append(r)
                if progress:
                    progress(r)
    return res


#: the planar grasp of the 2-D figure: a triangle-like grasp in force closure
PLANAR_EXAMPLE = ([[0.0, 0.0], [2.0, 0.0], [0.75, 1.5]], [[0.5, 1.0], [-0.75, 1.0], [0.125, -1.0]], 0.5)


def figures(res, out_dir):
    """PNG figures: per experiment (uniform-by-area sampling) one figure per configuration
    class of its force-closure grasps, and the planar example. Returns {name: [paths]}."""
    import os

    from closure.studies.plot import class_figures, grasp_figure, save

    os.makedirs(out_dir, exist_ok=True)
    out = {}
    for e in res["experiments"]:
        if e["convention"] != "area":
            continue
        P, N, L, codes, classes = e["_samples"]
        obj = dict((x[0], x[1]) for x in EXPERIMENTS)[e["experiment"]]()
        stem = f"{e['experiment']}-{e['half_angle_degrees']}deg"
        out[stem] = list(class_figures(obj, P, N, e["mu"], classes, codes, out_dir, stem).values())
    P, N, mu = PLANAR_EXAMPLE
    r = check(P, N, mu)
    fig = grasp_figure(P, N, mu, title=f"planar grasp, mu = {mu}: {r.verdict.name}\nshaded: where the "
                       "double-side cones overlap")
    out["planar"] = [save(fig, os.path.join(out_dir, "planar-double-side-cones.png"))]
    return out


def _describe(obj):
    if isinstance(obj, Box):
        return {"kind": "box", "size": obj.size.tolist()}
    return {"kind": "cone", "radius": obj.radius, "height": obj.height, "slant": obj.slant}


def public(res):
    """The result without the sample arrays (JSON-ready)."""
    return {**res, "experiments": [{k: v for k, v in e.items() if not k.startswith("_")} for e in res["experiments"]]}


def table(res) -> str:
    out = [f"n = {res['n']} triples per experiment, seed = {res['seed']}, oracles on the first {res['oracle_n']}",
           "",
           "| experiment | half-angle | sampling | FC | FC 95% interval | paper's FC (of 10,000) "
           "| p (Barnard, two-sided) | EQ | NO_EQ "
           "| CPU us/grasp (batch) | CPU us/grasp (scalar) | SOCP agree/unknown/wrong "
           "| hull agree/unknown/expected/wrong |",
           "|---|---:|---|---:|---|---:|---:|---:|---:|---:|---:|---|---|"]
    for e in res["experiments"]:
        lo, hi = e["force_closure_ci95"]
        v = e["verdicts"]
        so, hu = e["oracles"].get("socp"), e["oracles"].get("hull-inner")
        s_txt = f"{so['agree']}/{so['unknown']}/{so['wrong']}" if so else "-"
        h_txt = f"{hu['agree']}/{hu['unknown']}/{hu['expected']}/{hu['wrong']}" if hu else "-"
        pub = e.get("published")
        p_txt = f"{pub['paper']} | {pub['p_value']:.2g}" if pub else "- | -"
        out.append(f"| {e['experiment']} | {e['half_angle_degrees']} | {e['convention']} | {e['force_closure']} | "
                   f"{lo * e['n']:.0f}-{hi * e['n']:.0f} ({100 * lo:.2f}-{100 * hi:.2f}%) | {p_txt} | "
                   f"{v['EQUILIBRIUM']} | "
                   f"{v['NO_EQUILIBRIUM']} | {e['cpu_us_per_grasp_batch']:.3g} | "
                   f"{e['cpu_us_per_grasp_scalar_check']:.3g} | {s_txt} | {h_txt} |")
    out.append("")
    out.append("Configuration classes of the force-closure grasps:")
    for e in res["experiments"]:
        cls = "; ".join(f"{k}: {v}" for k, v in e["classes_force_closure"].items()) or "none"
        out.append(f"- {e['experiment']}, {e['half_angle_degrees']} degrees, {e['convention']}: {cls}")
    return "\n".join(out)
