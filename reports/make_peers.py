"""Write reports/peers.md, reports/peers.json, reports/figures/peers-*.png and reports/cases/peers/.

Run from the repository root:

    python reports/make_peers.py            # about 5 minutes on two loaded cores
    python reports/make_peers.py --n 40     # grasps per family (the paper's cube: 2 n)

Every peer convention (the definition-level `graspit`, `dexnet` of oracles/peers.py and the
code-faithful conventions of oracles/conventions/) on the same grasps: random 3-D grasps, the
paper's cube (side 3, friction half-angle 10 degrees), the object surfaces, the three-contact
degenerate families of closure/testing/generators.py and two two-contact 3-D families (GROUPS
names them all). For each: the confusion against the certified verdict
(check_batch), the causes of its disagreements (closure/testing/causes.py) with counts and one
shrunk case file per cause, its time per grasp beside check_batch's, and a figure.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from collections import Counter, defaultdict
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from closure.api import check  # noqa: E402
from closure.batch.driver import check_batch  # noqa: E402
from closure.studies.bench import workload  # noqa: E402
from closure.testing import causes as C  # noqa: E402
from closure.testing import harness as H  # noqa: E402
from closure.testing.fuzz.shrinking import write_case  # noqa: E402
from closure.testing.generators import cases  # noqa: E402
from closure.testing.versions import versions  # noqa: E402
from closure.verdict import Verdict  # noqa: E402
from oracles import conventions, registry  # noqa: E402

PEERS = ("graspit", "dexnet") + registry.OPT_IN
RANDOM = ("random-3d",)
SURFACES = ("box", "cone", "cylinder", "sphere", "mesh")
#: the families, named (not taken from FAMILIES at run time: new families must not change the report)
DEGENERATE_3D = ("marginal-3d", "parallel-3d", "collinear-3d", "coincident-3d", "frictionless-3d",
                 "tangent-plane-3d", "huge-3d", "tiny-3d", "near-marginal-3d")
PLANAR = ("random-2d", "marginal-2d", "parallel-2d", "collinear-2d", "coincident-2d", "frictionless-2d",
          "concurrent-2d", "edge-in-cone-2d", "huge-2d", "tiny-2d", "near-marginal-2d", "near-concurrent-2d")
#: two contacts in 3-D: the antipodal tests' path (dexnet-antipodal, graspnet-soft's k = 2)
TWO_CONTACTS = ("antipodal-3d-k2", "random-3d-k2")
GROUPS = {"random 3-D": RANDOM, "the paper's cube": ("cube",), "object surfaces": SURFACES,
          "degenerate 3-D": DEGENERATE_3D, "planar (2-D)": PLANAR, "two contacts (3-D)": TWO_CONTACTS}
TRUTHS = ("FORCE_CLOSURE", "EQUILIBRIUM", "NO_EQUILIBRIUM")
ANSWERS = ("FC", "not FC", "UNKNOWN", "ERROR")
CASES_DIR = ROOT / "reports" / "cases" / "peers"
FIG = ROOT / "reports" / "figures" / "peers-equilibria.png"
#: rows of the separate check_batch timing
BATCH = 10_000


def rows(family, n, seed):
    if family == "cube":
        return workload("cube", 2 * n, seed)
    return cases(family, seed, 0, n)


def answer(v):
    return "FC" if v == "FORCE_CLOSURE" else ("UNKNOWN" if v == "UNKNOWN" else
                                              ("not FC" if v in TRUTHS else "ERROR"))


def run(n, seed, budget):
    out = {"n": n, "seed": seed, "peers": list(PEERS), "groups": {g: list(f) for g, f in GROUPS.items()},
           "sources": {p: conventions.convention(p)["source"] for p in registry.OPT_IN}, "families": {}}
    conf = {p: {g: {t: Counter() for t in TRUTHS} for g in GROUPS} for p in PEERS}
    causes = {p: Counter() for p in PEERS}
    example = {}
    secs, calls = Counter(), Counter()  # keyed by (peer, group); check_batch is the peer "check_batch"
    check_batch(*rows("random-3d", 4, 0))  # load the kernels before timing
    check_batch(*rows("marginal-2d", 4, 0))
    check_batch(*rows(TWO_CONTACTS[0], 4, 0))
    for group, fams in GROUPS.items():
        for fam in fams:
            P, N, M = (np.ascontiguousarray(a) for a in rows(fam, n, seed))
            t = time.perf_counter()
            codes = check_batch(P, N, M, on_invalid="code")
            secs["check_batch", group] += time.perf_counter() - t
            calls["check_batch", group] += len(P)
            truth = [Verdict(int(c)).name if c >= -1 else "INVALID" for c in codes]
            t = time.perf_counter()
            for i in range(len(P)):  # the scalar certified check (with its certificate), for scale
                check(P[i], N[i], M[i])
            secs["closure.check", group] += time.perf_counter() - t
            calls["closure.check", group] += len(P)
            fam_out = {"truth": dict(Counter(truth)), "answers": {}}
            for p in PEERS:
                fn = H.resolve(p)
                got = Counter()
                for i in range(len(P)):
                    t = time.perf_counter()
                    v, _, raw = H.run_method(p, P[i], N[i], M[i], fn)
                    secs[p, group] += time.perf_counter() - t
                    calls[p, group] += 1
                    if truth[i] not in TRUTHS:
                        continue
                    a = answer(v)
                    got[f"{truth[i]}->{a}"] += 1
                    conf[p][group][truth[i]][a] += 1
                    status = (raw.get("details") or {}).get("status") if isinstance(raw, dict) else None
                    c = C.classify(p, P[i], N[i], M[i], v, truth[i], run=fn, status=status)
                    if c is None:
                        continue
                    key = c["cause"] + (f" ({c['how']})" if c["how"] else "")
                    causes[p][key] += 1
                    example.setdefault((p, key), (fam, i, P[i], N[i], M[i], truth[i], v, c))
                fam_out["answers"][p] = dict(got)
            out["families"][fam] = fam_out
            print(f"  {fam}: {len(P)} grasps", flush=True)
    out["confusion"] = {p: {g: {t: dict(c) for t, c in d.items()} for g, d in conf[p].items()} for p in PEERS}
    out["causes"] = {p: dict(causes[p].most_common()) for p in PEERS}
    out["seconds_per_grasp"] = {p: {g: secs[p, g] / calls[p, g] for g in GROUPS if calls[p, g]}
                                for p in ("check_batch", "closure.check") + PEERS}
    # check_batch at its own scale: one call of BATCH rows (its per-call cost spread as in use)
    out["check_batch_batch_seconds_per_grasp"] = {}
    for g, fam in (("random 3-D", "random-3d"), ("the paper's cube", "cube")):
        P, N, M = workload("3d-random" if fam == "random-3d" else "cube", BATCH, seed)
        t = time.perf_counter()
        check_batch(P, N, M)
        out["check_batch_batch_seconds_per_grasp"][g] = (time.perf_counter() - t) / BATCH
    out["cases"] = write_cases(example, budget)
    out["versions"] = versions()
    return out


def write_cases(example, budget):
    """One shrunk case file per (peer, cause) under reports/cases/peers/: {peer: {cause: id}}. A
    grasp shrunk for several peers is one file recording each of them."""
    from closure.contact import as_grasp
    from closure.testing.case import case_id

    CASES_DIR.mkdir(parents=True, exist_ok=True)
    for old in CASES_DIR.glob("*.json"):
        old.unlink()
    ids, files = defaultdict(dict), {}
    for (p, key), (fam, i, P, N, M, true, v, c) in sorted(example.items()):
        try:
            Ps, Ns, Ms = C.shrink_cause(p, P, N, M, true, v, c["cause"], budget=budget)
        except Exception:
            Ps, Ns, Ms = P, N, M
        cid = case_id(as_grasp(Ps, Ns, Ms))
        f = files.setdefault(cid, {"inputs": (Ps, Ns, Ms), "methods": [], "notes": [], "fam": fam, "i": int(i),
                                   "sig": f"{p}: {true} -> {v} [{fam}]",
                                   "original": {"points": np.asarray(P).tolist(), "normals": np.asarray(N).tolist(),
                                                "mu": np.asarray(M).tolist()}})
        if p not in f["methods"]:
            f["methods"].append(p)
        f["notes"].append(f"{p}: {key} ({c['detail']})")
        ids[p][key] = cid
    for f in files.values():
        write_case(str(CASES_DIR), *f["inputs"], f["methods"], generator={"family": f["fam"], "index": f["i"]},
                   signature=f["sig"], original=f["original"], note="peer causes: " + "; ".join(f["notes"]))
    return dict(ids)


def figure(out):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    peers = out["peers"]
    share = {t: [] for t in TRUTHS}
    for p in peers:
        tot = {t: Counter() for t in TRUTHS}
        for g in out["confusion"][p].values():
            for t in TRUTHS:
                tot[t].update(g[t])
        for t in TRUTHS:
            decided = sum(tot[t][a] for a in ("FC", "not FC"))
            fc = tot[t]["FC"] if t != "FORCE_CLOSURE" else tot[t]["not FC"]
            share[t].append(100.0 * fc / decided if decided else None)
    labels = {"EQUILIBRIUM": "equilibria called force closure", "NO_EQUILIBRIUM": "no-equilibrium called force closure",
              "FORCE_CLOSURE": "force closure missed"}
    fig, ax = plt.subplots(figsize=(9, 4.2))
    x = np.arange(len(peers))
    for k, t in enumerate(("EQUILIBRIUM", "NO_EQUILIBRIUM", "FORCE_CLOSURE")):
        ax.bar(x + (k - 1) * 0.27, [v or 0.0 for v in share[t]], width=0.27, label=labels[t])
    ax.set_xticks(x, peers, rotation=35, ha="right", fontsize=8)
    ax.set_ylabel("% of the grasps of that truth it decided")
    ax.set_title("each peer convention against the certified verdict (all families)", fontsize=10)
    ax.legend(fontsize=8)
    fig.tight_layout()
    FIG.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(FIG, dpi=110)
    plt.close(fig)
    return {"equilibria_called_fc_percent": dict(zip(peers, share["EQUILIBRIUM"])),
            "no_equilibrium_called_fc_percent": dict(zip(peers, share["NO_EQUILIBRIUM"])),
            "force_closure_missed_percent": dict(zip(peers, share["FORCE_CLOSURE"]))}


def markdown(out, command):
    peers = out["peers"]
    fig = out["figure"]
    L = ["# How the field's tools decide force closure: peer conventions against the certified verdict", "",
         f"Command: `{command}` ({out['n']} grasps per family, the paper's cube {2 * out['n']}, seed "
         f"{out['seed']}; {out['wall_seconds']:.0f} s wall time on two shared cores).", "",
         "Each convention answers only \"force closure or not\" and is compared on that question with the "
         "certified verdict of `check_batch`. The code-faithful conventions follow each tool's code at the "
         "commit below (oracles/conventions/, docs/design.md section \"Oracles and peer conventions\"); "
         "`graspit` and `dexnet` are the definition-level versions of oracles/peers.py. UNKNOWN is a "
         "convention declining an input its tool does not take (a planar grasp for a 3-D tool, three "
         "contacts for a two-contact test); ERROR is the tool stopping (FRoGGeR's `assert mu > 0`, an "
         "uncaught qhull error).", "", "| convention | tool | commit |", "|---|---|---|",
         "| graspit | GraspIt! (published definition) | - |", "| dexnet | Dex-Net (published definition) | - |"]
    for p in registry.OPT_IN:
        s = out["sources"][p]
        L.append(f"| {p} | {s['repo']} | `{s['commit'][:12]}` |")
    sp = out["seconds_per_grasp"]
    planner = ("random 3-D", "the paper's cube")

    def per_grasp(p, groups):
        return sum(sp[p][g] for g in groups) / len(groups)

    bb = out["check_batch_batch_seconds_per_grasp"]
    base = sum(bb[g] for g in planner) / len(planner)
    L += ["", "## Headline", "",
          "| convention | equilibria called FC | no-equilibrium called FC | FC missed | ms per grasp | "
          "x check_batch |", "|---|---:|---:|---:|---:|---:|"]
    def pct(v):
        return "-" if v is None else f"{v:.1f}%"

    for p in peers:
        s = per_grasp(p, planner)
        L.append(f"| {p} | {pct(fig['equilibria_called_fc_percent'][p])} | "
                 f"{pct(fig['no_equilibrium_called_fc_percent'][p])} | {pct(fig['force_closure_missed_percent'][p])} | "
                 f"{1e3 * s:.2f} | {s / base:.0f} |")
    L += ["", "Each convention's most frequent causes (section Causes):", ""]
    for p in peers:
        top = list(out["causes"][p].items())[:3]
        total = sum(out["causes"][p].values())
        L.append(f"* {p}: {total} disagreements" + (": " + ", ".join(f"{k} {v}" for k, v in top) if top else ""))
    L += ["", "Read with the rules behind them:", "",
          "* graspnet-soft with three or more contacts answers force closure for every input: its torsion columns "
          "+tau n_i and -tau n_i have the origin as midpoint, so the min-norm point is always below the threshold "
          "(oracles/conventions/graspnet.py). Its figures on three-contact grasps are a consequence of that rule, "
          "not a measurement of closure; only its two-contact rows (the antipodal test) discriminate.",
          "* dexnet-antipodal decides only two contacts: it declines (UNKNOWN) every three-contact grasp; its "
          "rows are the two-contact families.",
          "* frogger-min-weight reads an infeasible LP as FRoGGeR does (quantecon leaves its result unwritten, "
          "read as l* = 0: accepted); those are the `unwritten-lp` causes.",
          "* dexnet-*: the tangent frame is the exact maximiser of the inner product with (1, 0, 0), not Dex-Net's "
          "search over 1000 angles from an SVD basis (LAPACK's basis differs between builds); on marginal grasps "
          "this flips verdicts against the threshold: 2 of 20 marginal-3d grasps (seed 0) that Dex-Net's own code "
          "calls not force closure are force closure here.",
          "* Dex-Net's solver failing (cvxopt raises on huge grasps and Dex-Net does not catch it) is ERROR.",
          "* two contacts in 3-D are never force closure with point contacts (nothing resists a torque about "
          "their line): every two-contact answer of force closure is a disagreement."]
    L += ["", f"Times per grasp: the mean over the random 3-D grasps and the paper's cube (the grasps a planner "
          f"produces), one process, wall time on a shared machine; check_batch takes {1e6 * base:.2f} us a grasp "
          f"there in one call of {BATCH:,} rows (its float filter decides nearly every row; the table below gives "
          "it per family call, where the call's own cost counts). Shares are of the grasps of that truth the "
          "convention decided, all families (UNKNOWN and ERROR left out; they are in the tables below).", "",
          "![share of each truth each convention gets wrong](figures/peers-equilibria.png)", "",
          "| time per grasp (ms) | check_batch | closure.check | " + " | ".join(peers) + " |",
          "|---|" + "---:|" * (len(peers) + 2)]
    for g in GROUPS:
        L.append(f"| {g} | " + " | ".join(f"{1e3 * sp[p][g]:.3g}" if g in sp[p] else "-"
                                           for p in ("check_batch", "closure.check") + tuple(peers)) + " |")
    L += ["", "check_batch's time on the degenerate families is mostly its exact fallback (the float filter declines "
          "exactly marginal rows); every convention decides every row in floats.", ""]
    L += ["## Confusion against the certified verdict", "",
          "Rows: a set of families and the certified verdict; columns: the convention's answer.", ""]
    for p in peers:
        L += [f"**{p}**", "", "| families | truth | " + " | ".join(ANSWERS) + " |",
              "|---|---|" + "---:|" * len(ANSWERS)]
        for g in GROUPS:
            for t in TRUTHS:
                c = out["confusion"][p][g][t]
                if sum(c.values()):
                    L.append(f"| {g} | {t} | " + " | ".join(str(c.get(a, 0)) for a in ANSWERS) + " |")
        L.append("")
    L += ["## Causes", "",
          "Each disagreement classified by closure/testing/causes.py (the hull relation of the convention's own "
          "float wrenches decided exactly, in Fractions): crash, soft-finger (torsion columns), rank (no rank "
          "check: collinear or coincident contacts, a flat wrench set), scale (beyond 2^+-20; agrees once scaled "
          "by an exact power of two), rounding (the float wrenches exactly force closure, the grasp not), "
          "equilibrium and tolerance (an equilibrium, or no equilibrium, let through by what the bracket names, "
          "read from that case's own answer: joggle when another qhull seed answers otherwise, on-hull for an "
          "offset of exactly 0, float-offset for negative float offsets with the origin not inside, threshold "
          "for a positive min-norm below 1e-3, tolerance for FRoGGeR's success tolerance, float-lp, "
          "unwritten-lp for an infeasible LP read as l* = 0), "
          "pyramid (its own pyramid exactly not force closure: the documented miss near the boundary), rule "
          "(its own pyramid force closure, refused by the status in brackets). One shrunk case file per cause "
          "(reports/cases/peers/, `closure replay` re-runs it).", "", "| convention | cause | count | case file |",
          "|---|---|---:|---|"]
    for p in peers:
        for key, k in out["causes"][p].items():
            cid = out["cases"].get(p, {}).get(key)
            link = f"[{cid}](cases/peers/{cid}.json)" if cid else ""
            L.append(f"| {p} | {key} | {k} | {link} |")
    L += ["", "## Per family", "", "| family | truth | " + " | ".join(peers) + " |",
          "|---|---|" + "---:|" * len(peers)]
    for fam, f in out["families"].items():
        tr = ", ".join(f"{k} {v}" for k, v in sorted(f["truth"].items()))
        wrong = []
        for p in peers:
            a = f["answers"].get(p, {})
            bad = sum(v for k, v in a.items() if (k.startswith("FORCE_CLOSURE") and k.endswith("not FC"))
                      or (not k.startswith("FORCE_CLOSURE") and k.endswith("->FC")) or k.endswith("ERROR"))
            wrong.append(str(bad))
        L.append(f"| {fam} | {tr} | " + " | ".join(wrong) + " |")
    L += ["", "Per family: the grasps each convention gets wrong on \"force closure or not\" (ERROR included).", "",
          "## Versions", "", ", ".join(f"{k} {v}" for k, v in out["versions"].items()), ""]
    return "\n".join(L)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--n", type=int, default=100, help="grasps per family (default 100; the cube: twice as many)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--shrink-budget", type=int, default=20, help="checks per shrunk case file (default 20)")
    a = ap.parse_args(argv)
    t = time.perf_counter()
    out = run(a.n, a.seed, a.shrink_budget)
    out["wall_seconds"] = time.perf_counter() - t
    out["figure"] = figure(out)
    cmd = "python reports/make_peers.py" + ("" if a.n == 100 else f" --n {a.n}") + \
        ("" if a.seed == 0 else f" --seed {a.seed}")
    (ROOT / "reports" / "peers.json").write_text(json.dumps(out, indent=1, default=str))
    (ROOT / "reports" / "peers.md").write_text(markdown(out, cmd))
    print(f"reports/peers.md written ({out['wall_seconds']:.0f} s)")


if __name__ == "__main__":
    os.chdir(ROOT)
    main()
