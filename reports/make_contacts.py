"""Write reports/contacts.md and reports/contacts.json: any number of contacts, measured.

    python reports/make_contacts.py [--n N] [--n-spatial N] [--out DIR]
    python reports/make_contacts.py --markdown-only [--out DIR]     (rewrite the md from the json)

N grasps per family (default 200 for planar and two-contact 3-D families, 100 for 3-D k >= 4),
seed 0, `closure.testing.generators.case`. Four parts (issue 14's "Done when"):

1. planar grasps, k = 2..6 (every planar family of k != 3 and the paper's planar families for
   k = 3): closure.check against `reference_planar`, an exact reference written here in
   Fractions (an exact simplex, no code of closure's decision), every certificate checked
   by closure.verify;
2. 3-D two contacts: verdict counts, verified certificates, never FORCE_CLOSURE (asserted), and
   the segment test of docs/design.md, "Any number of contacts", written here in Fractions;
3. 3-D k = 4, 5, 6: agreement with oracles.socp wherever its margin is outside its band,
   certified count, closure.ExactnessLimit per family;
4. rates: closure.check per family and check_batch per (d, k), CPU seconds of this process
   (time.process_time; the machine is shared), and check_batch equal to check row for row.

Counts are exact and seeded; only the times change from run to run.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from collections import Counter
from fractions import Fraction
from pathlib import Path

import numpy as np

import closure
from closure.batch.driver import check_batch
from closure.errors import ExactnessLimit
from closure.testing.generators import FAMILIES, case, family_names
from closure.verdict import Verdict

ROOT = Path(__file__).resolve().parent.parent
NAMES = ("FORCE_CLOSURE", "EQUILIBRIUM", "NO_EQUILIBRIUM")


# ---- the exact planar reference (Fractions only) ----------------------------------------

def _feasible(A, b):
    """Is {x >= 0 : A x = b} nonempty? A: rows of Fractions (r x m), b: r Fractions.

    Phase I of the simplex method, exact, Bland's rule (so it terminates): artificial variables
    a >= 0 with A x + a = b (rows signed so that b >= 0), minimise sum a; feasible iff the optimum
    is 0."""
    r, m = len(A), len(A[0])
    T = []
    for i in range(r):
        s = -1 if b[i] < 0 else 1
        T.append([s * A[i][j] for j in range(m)] + [Fraction(int(i == j)) for j in range(r)] + [s * b[i]])
    basis = [m + i for i in range(r)]
    ncol = m + r
    while True:
        # reduced costs of the phase-I objective sum(a): c_j - c_B B^-1 A_j, with c = 1 on artificials
        red = [(Fraction(int(j >= m)) - sum(T[i][j] for i in range(r) if basis[i] >= m)) for j in range(ncol)]
        enter = next((j for j in range(ncol) if red[j] < 0), None)
        if enter is None:
            break
        rows = [(T[i][-1] / T[i][enter], basis[i], i) for i in range(r) if T[i][enter] > 0]
        _, _, p = min(rows)  # Bland: least ratio, ties by least basic index
        piv = T[p][enter]
        T[p] = [x / piv for x in T[p]]
        for i in range(r):
            if i != p and T[i][enter] != 0:
                f = T[i][enter]
                T[i] = [x - f * y for x, y in zip(T[i], T[p])]
        basis[p] = enter
    return sum(T[i][-1] for i in range(r) if basis[i] >= m) == 0


def _rank(rows):
    M = [list(r) for r in rows]
    rank, col, ncol = 0, 0, len(M[0]) if M else 0
    while rank < len(M) and col < ncol:
        p = next((i for i in range(rank, len(M)) if M[i][col] != 0), None)
        if p is None:
            col += 1
            continue
        M[rank], M[p] = M[p], M[rank]
        for i in range(rank + 1, len(M)):
            f = M[i][col] / M[rank][col]
            M[i] = [x - f * y for x, y in zip(M[i], M[rank])]
        rank, col = rank + 1, col + 1
    return rank


def primitive_wrenches(P, N, M):
    """The planar primitive wrenches (e, c x e), e = n +- mu perp(n) (frictionless: e = n), exact."""
    out = []
    for c, n, mu in zip(P, N, M):
        cx, cy = map(Fraction, c)
        nx, ny = map(Fraction, n)
        mu = Fraction(mu)
        edges = [(nx, ny)] if mu == 0 else [(nx - mu * ny, ny + mu * nx), (nx + mu * ny, ny - mu * nx)]
        out += [(ex, ey, cx * ey - cy * ex) for ex, ey in edges]
    return out


def reference_planar(P, N, M):
    """Verdict of a planar grasp from docs/design.md, section "The model", decided in Fractions.

    G(K) is the cone of the primitive wrenches g_j. FORCE_CLOSURE iff it is R^3: rank 3 and a
    strictly positive combination sum l_j g_j = 0 (l_j = 1 + x_j, x >= 0); otherwise EQUILIBRIUM iff
    a nonzero nonnegative combination is zero (sum l_j = 1); else NO_EQUILIBRIUM."""
    g = primitive_wrenches(P, N, M)
    cols = list(zip(*g))  # 3 rows, m columns
    if _rank(g) == 3 and _feasible([list(r) for r in cols], [-sum(r) for r in cols]):
        return Verdict.FORCE_CLOSURE
    if _feasible([list(r) for r in cols] + [[Fraction(1)] * len(g)], [Fraction(0)] * 3 + [Fraction(1)]):
        return Verdict.EQUILIBRIUM
    return Verdict.NO_EQUILIBRIUM


def _in_cone3(f, n, mu):
    """f in the closed cone K(n, mu) (docs/design.md, "The model"), Fractions."""
    fn = sum(a * b for a, b in zip(f, n))
    if mu == 0:
        cross = (f[1] * n[2] - f[2] * n[1], f[2] * n[0] - f[0] * n[2], f[0] * n[1] - f[1] * n[0])
        return fn >= 0 and not any(cross)
    return fn >= 0 and sum(x * x for x in n) * sum(x * x for x in f) - (1 + mu * mu) * fn * fn <= 0


def reference_pair(P, N, M):
    """Two 3-D contacts at distinct points: EQUILIBRIUM iff +-d in K_0 and -+d in K_1, else
    NO_EQUILIBRIUM (never FORCE_CLOSURE); None for coincident points (not referenced here)."""
    c0, c1 = ([Fraction(x) for x in c] for c in P)
    n0, n1 = ([Fraction(x) for x in n] for n in N)
    m0, m1 = map(Fraction, M)
    d = [b - a for a, b in zip(c0, c1)]
    if not any(d):
        return None
    nd = [-x for x in d]
    eq = (_in_cone3(d, n0, m0) and _in_cone3(nd, n1, m1)) or (_in_cone3(nd, n0, m0) and _in_cone3(d, n1, m1))
    return Verdict.EQUILIBRIUM if eq else Verdict.NO_EQUILIBRIUM


# ---- measurement ----------------------------------------------------------------------

def _check(P, N, M):
    """(verdict name or "ExactnessLimit", certified and verified, limit message)"""
    try:
        r = closure.check(P, N, M)
    except ExactnessLimit as e:
        return "ExactnessLimit", False, str(e)
    ok = bool(r.certified and r.certificate is not None and closure.verify(P, N, M, certificate=r.certificate))
    return r.verdict.name, ok, None


def _cases(name, n):
    return [case(name, 0, i) for i in range(n)]


def _timed_check(grasps):
    t0 = time.process_time()
    for P, N, M in grasps:
        try:
            closure.check(P, N, M)
        except ExactnessLimit:
            pass
    return time.process_time() - t0


def planar(n):
    rows = []
    for k in (2, 3, 4, 5, 6):
        for name in family_names(k):
            if FAMILIES[name].dim != 2:
                continue
            grasps = _cases(name, n)
            counts, agree, disagree, certified, bad = Counter(), 0, 0, 0, []
            for i, (P, N, M) in enumerate(grasps):
                v, ok, _ = _check(P, N, M)
                ref = reference_planar(P, N, M).name
                counts[v] += 1
                certified += ok
                if v == ref:
                    agree += 1
                else:
                    disagree += 1
                    bad.append({"index": i, "check": v, "reference": ref})
            rows.append({"family": name, "k": k, "n": n, **{x: counts[x] for x in NAMES},
                         "agree": agree, "disagree": disagree, "certified": certified,
                         "disagreements": bad[:10], "check_cpu_seconds": _timed_check(grasps)})
            print(f"planar {name:24} {rows[-1]}", file=sys.stderr, flush=True)
    return rows


def pairs(n):
    rows = []
    for name in family_names(2):
        if FAMILIES[name].dim != 3:
            continue
        grasps = _cases(name, n)
        counts, certified, agree, disagree, coincident, bad = Counter(), 0, 0, 0, 0, []
        for i, (P, N, M) in enumerate(grasps):
            v, ok, _ = _check(P, N, M)
            assert v != "FORCE_CLOSURE", (name, i)  # two point contacts in 3-D: never force closure
            counts[v] += 1
            certified += ok
            ref = reference_pair(P, N, M)
            if ref is None:
                coincident += 1
            elif ref.name == v:
                agree += 1
            else:
                disagree += 1
                bad.append({"index": i, "check": v, "reference": ref.name})
        rows.append({"family": name, "k": 2, "n": n, **{x: counts[x] for x in NAMES},
                     "limit": counts["ExactnessLimit"], "certified": certified, "agree": agree,
                     "disagree": disagree, "coincident": coincident, "disagreements": bad[:10],
                     "check_cpu_seconds": _timed_check(grasps)})
        print(f"pair {name:24} {rows[-1]}", file=sys.stderr, flush=True)
    return rows


def _why(reason):
    """oracles.socp's UNKNOWN reason, as a short key"""
    reason = reason or ""
    if reason.startswith("margin"):
        return "margin in band"
    if reason.startswith("solver status"):
        return reason.replace("solver status", "solver")
    return "flat span"


def spatial(n):
    from oracles import socp

    rows = []
    for k in (4, 5, 6):
        for name in family_names(k):
            if FAMILIES[name].dim != 3:
                continue
            grasps = _cases(name, n)
            counts, certified, decisive, agree, unknown, bad, limits = Counter(), 0, 0, 0, Counter(), [], []
            for i, (P, N, M) in enumerate(grasps):
                v, ok, msg = _check(P, N, M)
                counts[v] += 1
                certified += ok
                if msg:
                    limits.append({"index": i, "message": msg[:300]})
                s = socp.check(P, N, M)
                if s.verdict == Verdict.UNKNOWN:
                    unknown[_why(s.reason)] += 1
                    continue
                decisive += 1
                if s.verdict.name == v:
                    agree += 1
                else:
                    bad.append({"index": i, "check": v, "socp": s.verdict.name,
                                "margin": s.details.get("margin"), "status": s.details.get("status")})
            rows.append({"family": name, "k": k, "n": n, "doc": FAMILIES[name].doc,
                         "exactly_marginal": name.startswith("marginal-3d-"),
                         **{x: counts[x] for x in NAMES}, "limit": counts["ExactnessLimit"],
                         "certified": certified, "socp_decisive": decisive, "agree": agree,
                         "disagree": len(bad), "socp_unknown": dict(unknown), "disagreements": bad[:10],
                         "limits": limits[:5], "check_cpu_seconds": _timed_check(grasps)})
            print(f"spatial {name:24} {rows[-1]['limit']} {rows[-1]['disagree']}", file=sys.stderr, flush=True)
    return rows


def batches(n_planar, n_spatial):
    """check_batch per (d, k) over every family of that d and k stacked: CPU seconds and rows
    differing from closure.check (ExactnessLimit rows are left out: check_batch raises there)."""
    check_batch(*(np.asarray(a)[None] for a in case("random-2d-k4", 0, 0)))  # load the kernels once
    out = []
    for d, ks in ((2, (2, 4, 5, 6)), (3, (2, 4, 5, 6))):
        for k in ks:
            n = n_spatial if (d == 3 and k >= 4) else n_planar
            grasps, expect = [], []
            for name in family_names(k):
                if FAMILIES[name].dim != d:
                    continue
                for P, N, M in _cases(name, n):
                    try:
                        expect.append(int(closure.check(P, N, M).verdict))
                    except ExactnessLimit:
                        continue
                    grasps.append((P, N, M))
            P, N, M = (np.stack(a) for a in zip(*grasps))
            t0 = time.process_time()
            codes = check_batch(P, N, M)
            cpu = time.process_time() - t0
            out.append({"d": d, "k": k, "rows": len(grasps), "cpu_seconds": cpu,
                        "differ": int((codes != np.asarray(expect)).sum())})
            print(f"batch {out[-1]}", file=sys.stderr, flush=True)
    return out


def main(n=200, n_spatial=100, out=ROOT / "reports"):
    out = Path(out)
    cmd = "python reports/make_contacts.py" + (f" --n {n}" if n != 200 else "") + (
        f" --n-spatial {n_spatial}" if n_spatial != 100 else "")
    w0, load0 = time.time(), os.getloadavg()
    res = {"command": cmd, "n": n, "n_spatial": n_spatial, "seed": 0,
           "machine": {"cpus": os.cpu_count(), "arch": platform.machine(), "python": platform.python_version(),
                       "load_average_start": load0},
           "planar": planar(n), "pairs": pairs(n), "spatial": spatial(n_spatial),
           "batch": batches(n, n_spatial)}
    res["machine"]["load_average_end"] = os.getloadavg()
    res["wall_seconds"] = time.time() - w0
    out.mkdir(parents=True, exist_ok=True)
    (out / "contacts.json").write_text(json.dumps(res, indent=1) + "\n", encoding="utf-8")
    (out / "contacts.md").write_text(markdown(res, out), encoding="utf-8")
    return res


def _rate(n, cpu):
    return f"{n / cpu:,.0f}" if cpu > 0 else "-"


def markdown(res, out_dir=ROOT / "reports"):
    cmd, m = res["command"], res["machine"]
    P, S, Z = res["planar"], res["pairs"], res["spatial"]
    out = ["# Any number of contacts: agreement, certificates and exactness limits", "",
           "Command (from the repository root; this page and reports/contacts.json come from it; "
           "`--markdown-only` rewrites this page from the json):", "", f"    {cmd}", "",
           f"Machine: {m['cpus']}-core {m['arch']} virtual machine shared with other work, Python {m['python']}, "
           f"load average {m['load_average_start'][0]:.1f} at the start and {m['load_average_end'][0]:.1f} at the "
           f"end; the whole run took {res['wall_seconds']:.0f} s of wall time. Counts are exact and seeded "
           f"(`closure.testing.generators.case(family, {res['seed']}, i)`, i < n) and do not depend on the machine; "
           "**timings** (CPU seconds of this one process, `time.process_time`) do, and vary by a third between "
           "runs with the load.", ""]
    # 1. planar
    tot = {x: sum(r[x] for r in P) for x in ("n", "agree", "disagree", "certified")}
    out += ["## 1. Planar grasps, k = 2 to 6", "",
            f"    {cmd}", "",
            "closure.check against `reference_planar` (reports/make_contacts.py): the exact definition of "
            "docs/design.md, section \"The model\", decided in Fractions with no code of closure's decision. The "
            "cone G(K) is spanned by the primitive wrenches `g_j = (e, c x e)`, `e = n +- mu perp(n)` (one ray "
            "`e = n` for a frictionless contact): FORCE_CLOSURE iff their rank is 3 and some strictly positive "
            "combination is zero (an exact phase-I simplex on `sum (1 + x_j) g_j = 0`, `x >= 0`: every force in "
            "its cone's relative interior, the frictionless rule included); EQUILIBRIUM iff some nonzero "
            "nonnegative combination is zero (`sum l_j g_j = 0`, `sum l_j = 1`); else NO_EQUILIBRIUM. "
            "*certified*: the result carries a certificate and closure.verify accepts it.", "",
            f"Totals: **{tot['n']:,} grasps, {tot['agree']:,} agree, {tot['disagree']} disagree, "
            f"{tot['certified']:,} certified**.", "",
            "| family | k | n | FC | EQ | NO | agree | disagree | certified | check grasps / CPU s (timing) |",
            "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    out += [f"| {r['family']} | {r['k']} | {r['n']} | {r['FORCE_CLOSURE']} | {r['EQUILIBRIUM']} | "
            f"{r['NO_EQUILIBRIUM']} | {r['agree']} | {r['disagree']} | {r['certified']} | "
            f"{_rate(r['n'], r['check_cpu_seconds'])} |" for r in P]
    bad = [(r["family"], d) for r in P for d in r["disagreements"]]
    if bad:
        out += ["", "Disagreements (family, index, check, reference): "
                + "; ".join(f"{f} {d['index']} {d['check']} {d['reference']}" for f, d in bad)]
    # 2. pairs
    fc = sum(r["FORCE_CLOSURE"] for r in S)
    out += ["", "## 2. Two contacts in 3-D", "", f"    {cmd}", "",
            "closure.check on every two-contact 3-D family; every certificate checked by closure.verify; the "
            f"script asserts that none is FORCE_CLOSURE (here: **{fc}**). *reference*: the segment test of "
            "docs/design.md, \"Any number of contacts\" (EQUILIBRIUM iff `d in K_0` and `-d in K_1` or the "
            "reverse, `d = c_1 - c_0`), in Fractions, for distinct points; coincident points are not referenced "
            "(closure's own angle test decides them, checked only through its certificates).", "",
            "| family | n | EQ | NO | ExactnessLimit | certified | reference agree / disagree (coincident) | "
            "check grasps / CPU s (timing) |", "|---|---:|---:|---:|---:|---:|---|---:|"]
    out += [f"| {r['family']} | {r['n']} | {r['EQUILIBRIUM']} | {r['NO_EQUILIBRIUM']} | {r['limit']} | "
            f"{r['certified']} | {r['agree']} / {r['disagree']} ({r['coincident']}) | "
            f"{_rate(r['n'], r['check_cpu_seconds'])} |" for r in S]
    # 3. spatial
    tz = {x: sum(r[x] for r in Z) for x in ("n", "socp_decisive", "agree", "disagree", "certified", "limit")}
    out += ["", "## 3. Four to six contacts in 3-D", "", f"    {cmd}", "",
            "closure.check beside oracles.socp (the exact-cone margin problem, Clarabel's defaults): the oracle "
            "decides only where its margin t is outside its band (`socp.BAND` = 1e-6: t > band and the cones' "
            "span of rank 6 is FORCE_CLOSURE, t < -band or an infeasible normalisation NO_EQUILIBRIUM) and "
            "answers UNKNOWN otherwise (margin within the band, a flat span, a failed solve); it never answers "
            "EQUILIBRIUM. *agree* counts the decisive answers equal to closure.check's. ExactnessLimit: "
            "closure.check raised `closure.ExactnessLimit` (no certificate found). The exactly marginal families "
            "are `marginal-3d-k*` (a squeeze along two cone boundaries, every other cone in the closed half-space "
            "the pair's cones touch: every grasp is exactly EQUILIBRIUM); `marginal-plus-3d-k*` contains an exactly "
            "marginal three-contact subset, the grasp itself being anything.", "",
            f"Totals: **{tz['n']:,} grasps, SOCP decisive on {tz['socp_decisive']:,}: {tz['agree']:,} agree, "
            f"{tz['disagree']} disagree; {tz['certified']:,} certified; {tz['limit']} ExactnessLimit**. "
            "Families with an ExactnessLimit: "
            + (", ".join(f"{r['family']} {r['limit']} of {r['n']}" for r in Z if r["limit"]) or
               "none, the exactly marginal ones included") + ".", "",
            "| family | k | exactly marginal | n | FC | EQ | NO | ExactnessLimit | certified | SOCP decisive | "
            "agree | disagree | SOCP UNKNOWN (why) | check grasps / CPU s (timing) |",
            "|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|---:|"]
    for r in Z:
        why = ", ".join(f"{k} {v}" for k, v in sorted(r["socp_unknown"].items())) or "-"
        out.append(f"| {r['family']} | {r['k']} | {'yes' if r['exactly_marginal'] else 'no'} | {r['n']} | "
                   f"{r['FORCE_CLOSURE']} | {r['EQUILIBRIUM']} | {r['NO_EQUILIBRIUM']} | {r['limit']} | "
                   f"{r['certified']} | {r['socp_decisive']} | {r['agree']} | {r['disagree']} | {why} | "
                   f"{_rate(r['n'], r['check_cpu_seconds'])} |")
    out += ["", "SOCP UNKNOWN reasons: `margin in band` (|t| <= 1e-6: every exactly marginal grasp is here), "
            "`solver <status>` (a Clarabel status other than Solved or PrimalInfeasible), `flat span` (t > band "
            "but the cones' span is numerically rank deficient, `oracles._common.FLAT_SPAN`). Where the oracle is "
            "UNKNOWN only closure.verify stands behind closure.check's answer."]
    bad = [(r["family"], d) for r in Z for d in r["disagreements"]]
    if bad:
        out += ["", "Disagreements (family, index, check, socp, margin, status): "
                + "; ".join(f"{f} {d['index']} {d['check']} {d['socp']} {d['margin']} {d['status']}" for f, d in bad)]
    lim = [(r["family"], d) for r in Z for d in r["limits"]]
    if lim:
        out += ["", "ExactnessLimit messages:", ""] + [f"- {f} {d['index']}: `{d['message']}`" for f, d in lim]
    # 4. batch
    out += ["", "## 4. check_batch per contact count (timing)", "", f"    {cmd}", "",
            "Every family of one dimension and contact count stacked into one (N, k, d) batch (n a family, "
            "grasps where closure.check raised ExactnessLimit left out), after one call that loads the kernels; "
            "*differ*: rows whose code is not closure.check's verdict.", "",
            "| d | k | rows | differ | CPU s | rows / CPU s |", "|---:|---:|---:|---:|---:|---:|"]
    out += [f"| {b['d']} | {b['k']} | {b['rows']} | {b['differ']} | {b['cpu_seconds']:.2f} | "
            f"{_rate(b['rows'], b['cpu_seconds'])} |" for b in res["batch"]]
    text = "\n".join(out) + "\n"
    rates = Path(out_dir) / "k_rates.json"
    if rates.exists():  # 5. check_batch rates, measured by reports/make_k_rates.py
        sys.path.insert(0, str(Path(__file__).resolve().parent))
        from make_k_rates import section

        text += "\n" + section(json.loads(rates.read_text()))
    return text


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=200, help="grasps per planar and two-contact 3-D family")
    ap.add_argument("--n-spatial", type=int, default=100, help="grasps per 3-D family of k >= 4")
    ap.add_argument("--out", default=str(ROOT / "reports"))
    ap.add_argument("--markdown-only", action="store_true", help="rewrite contacts.md from contacts.json")
    a = ap.parse_args()
    if a.markdown_only:
        o = Path(a.out)
        (o / "contacts.md").write_text(markdown(json.loads((o / "contacts.json").read_text()), o), encoding="utf-8")
    else:
        main(a.n, a.n_spatial, a.out)
