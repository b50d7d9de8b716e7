"""Write reports/paper.md from reports/paper.json (made by `closure paper`).

Run from the repository root:

    closure paper --n 10000 --oracle-n 10000 --seed 0 --json reports/paper.json --figures reports/figures
    python reports/make_paper_study.py
    python reports/make_paper_md.py
"""

import json
import math
import os
import platform
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
#: the paper's timings (SGI O2, 300 MHz): total ms for 10,000 triples
PAPER_MS = {("cube", 10): 154, ("cone", 10): 83}


def _p(p):
    if p < 1e-5:  # the test's p is never below its gamma, 1e-6 (closure.studies.paper_counts.barnard)
        return "< 1e-5"
    return f"{p:.2g}" if p >= 1e-4 else f"{p:.1e}"


#: a configuration class is counted as shown by the paper if it holds at least this share of a reading's
#: force-closure grasps (10% of the paper's 33 is about 3 grasps)
CLASS_SHARE = 0.10
#: the paper's Fig. 12: the cone's classes at 10 degrees (one) and at 20 (two)
FIG12 = {"10": ("base + lateral + lateral",), "20": ("base + lateral + lateral", "lateral + lateral + lateral")}


def _classes(by):
    """The classes of a count dict holding at least CLASS_SHARE of it, largest first."""
    total = sum(by.values())
    return [k for k, v in sorted(by.items(), key=lambda kv: -kv[1]) if total and v >= CLASS_SHARE * total]


def fig12(c) -> bool:
    """Whether a confirmation's force-closure classes are the paper's Fig. 12: one class, base + lateral +
    lateral, at 10 degrees, and two at 20 (each class with at least CLASS_SHARE of the grasps)."""
    return all(sorted(_classes(c["angles"][a]["classes"])) == sorted(FIG12[a]) for a in ("10", "20"))


def _cls_text(by):
    return "; ".join(f"{k}: {v}" for k, v in by.items()) or "none"


def _turn_text(x):
    t = x.get("turns")
    if not t:
        return "-"
    return "; ".join(f"{k} deg: {v['per_10000']:.1f} (p {_p(v['p_value'])})" for k, v in t.items())


def _crossing_text(cr):
    if not cr:
        return "never crosses"
    out = []
    for c in cr:
        lo, hi = c["interval"]
        lo_t = f"<= {lo:.3g}" if c["open"][0] else f"{lo:.3g}"
        hi_t = f">= {hi:.3g}" if c["open"][1] else f"{hi:.3g}"
        out.append(f"{', '.join(f'{h:.3g}' for h in c['heights'])} ({lo_t} to {hi_t})")
    return "; ".join(out)


def _conf_table(rows, first="reading"):
    out = [f"| {first} | height | per 10,000 at 10 deg (p) | per 10,000 at 20 deg (p) | classes at 10 deg | "
           "classes at 20 deg | Fig. 12 classes | pyramid turned (10 deg) | pyramid turned (20 deg) | "
           "hull UNKNOWN | consistent with both |", "|---|---:|---|---|---|---|---|---|---|---:|---|"]
    for c in rows:
        a10, a20 = c["angles"]["10"], c["angles"]["20"]
        out.append(f"| {c['reading']} | {c['height']:.3g} | {a10['per_10000']:.1f} ({_p(a10['p_value'])}) | "
                   f"{a20['per_10000']:.1f} ({_p(a20['p_value'])}) | {_cls_text(a10['classes'])} | "
                   f"{_cls_text(a20['classes'])} | {'yes' if fig12(c) else 'no'} | {_turn_text(a10)} | "
                   f"{_turn_text(a20)} | {a10['unknown'] + a20['unknown']} | {'yes' if c['holds'] else 'no'} |")
    return out


def study_section(st):
    """The published counts' study (reports/paper-study.json, from reports/make_paper_study.py), as lines."""
    ci = st["paper_ci95"]
    out = ["", f"### The paper's rows from {st['big_n']:,} triples", "",
           f"The same rows from {st['big_n']:,} seeded triples each (`python reports/make_paper_study.py`). "
           "`p (one-sample)`: the two-sided binomial test of the paper's count out of 10,000 against this rate, "
           "which is known about ten times better than the paper's (its interval is a tenth as wide), so it is "
           "treated as exact; `p (two-sample)`: the unconditional two-sample test beside it.", "",
           "| experiment | half-angle | force closure | rate (95% interval) | per 10,000 | paper's count (of 10,000) "
           "| p (one-sample) | p (two-sample) |", "|---|---:|---:|---|---:|---:|---:|---:|"]
    for r in st["big_rates"]:
        lo, hi = r["ci95"]
        out.append(f"| {r['experiment']} | {r['half_angle_degrees']} | {r['force_closure']} | "
                   f"{100 * r['rate']:.3f}% ({100 * lo:.3f}% to {100 * hi:.3f}%) | {1e4 * r['rate']:.1f} | "
                   f"{r['paper']} | {_p(r['p_value'])} | {_p(r['p_two_sample'])} |")
    out += ["", "## The cone's published counts: what could produce them", "",
            f"The test throughout: {st['test']}; p is never below 1e-6 and is printed `< 1e-5` below that. "
            "A reading *fits* a count at a height if this test of the paper's count against the count measured "
            "there gives p > 0.05; with the paper's own 10,000 grasps that is, roughly, a rate inside the "
            f"paper's 95% interval: {ci['10'][0]:.1f} to {ci['10'][1]:.1f} per 10,000 for its 33, "
            f"{ci['20'][0]:.0f} to {ci['20'][1]:.0f} for its 217. Fitting both angles is a test at a level of "
            "about 0.1.", "",
            f"Each reading below changes one thing in the set-up; for each, the cone's height (base radius 1) "
            f"is scanned over {len(st['heights'])} values from {st['heights'][0]} to {st['heights'][-1]}, "
            f"{st['scan_n']:,} seeded triples per height (the hull oracle's pyramid readings: the first "
            f"{st['pyramid_n']:,}), the same triples for both angles. `crosses`: the heights where the curve "
            "crosses the paper's count (interpolated between grid points), with the heights over which the "
            "curve's 95% band meets the paper's; `joint`: the scanned height with the largest smaller p of the "
            "two angles. Pyramids: edges at turn 0 of the hull oracle's frame (t1 = n x e_k with k the "
            "smallest component of n, t2 = n x t1); its UNKNOWN verdicts count as not force closure.", "",
            "| reading | meaning | 10 deg: crosses 33 at | 20 deg: crosses 217 at "
            "| joint: height, per 10,000 at 10 / 20 deg, p at 10 / 20 deg | fits both | hull UNKNOWN (scan) |",
            "|---|---|---|---|---|---|---:|"]
    for r, f in st["fit"].items():
        j = f["joint"]
        pa = f["per_angle"]
        unk = sum(row.get("unknown", 0) for a in ("10", "20") for row in st["scan"][r][a])
        out.append(f"| {r} | {st['readings'][r]} | {_crossing_text(pa['10']['crossings'])} | "
                   f"{_crossing_text(pa['20']['crossings'])} | {j['height']:.3g}: {j['per_10000']['10']:.1f} / "
                   f"{j['per_10000']['20']:.1f}, p {_p(j['p_10'])} / {_p(j['p_20'])} | "
                   f"{'yes' if j['fits_both'] else 'no'} | {unk if r.startswith('pyramid') else '-'} |")
    out += ["", f"![count against height]({st['figure'].replace('reports/', '')})", ""]
    turned = ("Pyramid turned: the same pyramid's count with its edges turned about each normal by a quarter "
              "and a half of the angle between edges (4 edges: 22.5 and 45 deg), where turn 0 is consistent "
              "with a published count. ")
    if st.get("confirmed"):
        out += [f"Each joint fit, retested on {st['confirm_n']:,} fresh triples at its height (seeded by the reading "
                f"and the height). Classes: the configuration classes of the force-closure grasps; `Fig. 12 "
                f"classes`: one class, base + lateral + lateral, at 10 degrees and two at 20, each class holding at "
                f"least {CLASS_SHARE:.0%} of the grasps. " + turned, ""]
        out += _conf_table(st["confirmed"]) + [""]
    if st.get("literal_slant_10"):
        out += ["At the printed text's literal slant 10 (height sqrt(99) = 9.95), a height fixed before any "
                f"count was seen, every reading on {st['confirm_n']:,} fresh triples:", ""]
        out += _conf_table(st["literal_slant_10"]) + [""]
    if st.get("rim_apex_at_paper_height"):
        out += [f"Contacts near the rim or the apex excluded, at the paper's height {st['paper_height']:g}: each "
                "contact within the distance of the rim circle or the apex is rejected and drawn again "
                f"({st['confirm_n']:,} fresh triples; `kept`: the share of drawn contacts kept):", "",
                "| reading | kept | per 10,000 at 10 deg (p) | per 10,000 at 20 deg (p) | classes at 10 deg | "
                "classes at 20 deg | consistent with both |", "|---|---:|---|---|---|---|---|"]
        for c in st["rim_apex_at_paper_height"]:
            a10, a20 = c["angles"]["10"], c["angles"]["20"]
            out.append(f"| {c['reading']} | {100 * c['kept']:.0f}% | {a10['per_10000']:.1f} ({_p(a10['p_value'])}) | "
                       f"{a20['per_10000']:.1f} ({_p(a20['p_value'])}) | {_cls_text(a10['classes'])} | "
                       f"{_cls_text(a20['classes'])} | {'yes' if c['holds'] else 'no'} |")
        out += [""]
    out += conclusion(st)
    return out


def _crosses(cr, k):
    if not cr:
        return f"never crosses {k} in the scanned range"
    return f"crosses {k} at height{'s' if sum(len(c['heights']) for c in cr) > 1 else ''} {_crossing_text(cr)}"


def _list(xs):
    xs = list(xs)
    if not xs:
        return ""
    return xs[0] if len(xs) == 1 else ", ".join(xs[:-1]) + " and " + xs[-1]


def conclusion(st):
    """The plain conclusion: every statement is read off the study's JSON (`st`)."""
    ci = st["paper_ci95"]
    fit = st["fit"]
    h3 = st.get("paper_height", 3.0)
    at3 = {a: next(row for row in st["scan"]["area"][a] if abs(row["height"] - h3) < 1e-12) for a in ("10", "20")}
    big = {(r["experiment"], r["half_angle_degrees"]): r for r in st["big_rates"]}
    txt = (f"At the paper's cone (height {h3:g}, uniform by area) the scan gives {at3['10']['per_10000']:.1f} and "
           f"{at3['20']['per_10000']:.1f} force-closure grasps per 10,000 at 10 and 20 degrees")
    if ("cone", 10) in big and ("cone", 20) in big:
        b10, b20 = big[("cone", 10)], big[("cone", 20)]
        txt += (f" ({1e4 * b10['rate']:.1f} and {1e4 * b20['rate']:.1f} from {st['big_n']:,} triples, p "
                f"{_p(b10['p_value'])} and {_p(b20['p_value'])})")
    txt += ", against the paper's 33 and 217. "
    area = fit["area"]
    txt += (f"Under that reading the 10-degree curve {_crosses(area['per_angle']['10']['crossings'], 33)} and the "
            f"20-degree curve {_crosses(area['per_angle']['20']['crossings'], 217)} (interpolated, with the heights "
            "where the two 95% bands meet); ")
    txt += ("one height fits both (height {:.3g}). ".format(area["joint"]["height"]) if area["joint"]["fits_both"]
            else "no scanned height fits both. ")
    fits = [r for r, f in fit.items() if f["joint"]["fits_both"]]
    others = [r for r in fits if r != "area"]
    if not others:
        txt += (f"None of the other {len(fit) - 1} readings (equal weight per surface, the angle as the full apex "
                "angle, equilibria counted as force closure, inscribed or circumscribed pyramids, contacts near "
                "the rim or apex excluded) fits 33 and 217 together at any scanned height. ")
    else:
        txt += (f"Of the other readings, {_list(others)} fit{'s' if len(others) == 1 else ''} both at one "
                "scanned height. ")
    confirmed = st.get("confirmed", [])
    held = [c for c in confirmed if c["holds"]]
    failed = [c for c in confirmed if not c["holds"]]

    def conf(c):
        a10, a20 = c["angles"]["10"], c["angles"]["20"]
        cl = "; ".join(f"{a} deg: {_cls_text(c['angles'][a]['classes'])}" for a in ("10", "20"))
        return (f"{c['reading']} at height {c['height']:.3g}: {a10['per_10000']:.1f} and {a20['per_10000']:.1f} "
                f"per 10,000, p {_p(a10['p_value'])} and {_p(a20['p_value'])} (classes {cl})")

    if confirmed:
        txt += f"Retested on {st['confirm_n']:,} fresh triples at its height, "
        if failed:
            txt += "not consistent again: " + "; ".join(conf(c) for c in failed) + (". " if not held else "; ")
        if held:
            txt += "consistent again: " + "; ".join(conf(c) for c in held) + ". "
    lit = st.get("literal_slant_10", [])
    lit_held = [c for c in lit if c["holds"]]
    if lit:
        txt += "At the printed slant 10, a height chosen before any count was seen, "
        txt += ("; ".join(conf(c) for c in lit_held) + " is consistent with both counts and no other reading is. "
                if lit_held else "no reading is consistent with both counts. ")
    rim = st.get("rim_apex_at_paper_height", [])
    if rim:
        parts = ", ".join(f"d = {c['reading'].rsplit('-', 1)[1]}: {c['angles']['10']['per_10000']:.1f} / "
                          f"{c['angles']['20']['per_10000']:.1f}" for c in rim)
        rim_held = [c["reading"].rsplit("-", 1)[1] for c in rim if c["holds"]]
        below = all(c["angles"]["10"]["per_10000"] < ci["10"][0] for c in rim)
        txt += (f"Rejecting (and drawing again) contacts within a distance d of the rim or apex at height {h3:g} "
                f"gives, per 10,000 at 10 / 20 degrees, {parts}: ")
        txt += (f"consistent with both counts at d = {_list(rim_held)}. " if rim_held else
                "consistent with both counts at no d tried" +
                (f"; the 10-degree count stays below the paper's interval ({ci['10'][0]:.0f} to "
                 f"{ci['10'][1]:.0f}). " if below else ". "))
    cands, seen = [], set()
    for c in held + lit_held + [c for c in rim if c["holds"]]:  # a rim reading at height 3 may be both
        if (c["reading"], c["height"]) not in seen:
            seen.add((c["reading"], c["height"]))
            cands.append(c)
    cls_ok = [c for c in cands if fig12(c)]
    cls_bad = [c for c in cands if not fig12(c)]
    if cls_bad:
        txt += ("The paper's Fig. 12 shows one configuration class, base + lateral + lateral, at 10 degrees and "
                "two at 20; " + "; ".join(f"{c['reading']} at height {c['height']:.3g} has "
                                          f"{_list(_classes(c['angles']['10']['classes'])) or 'none'} at 10 "
                                          f"degrees and {_list(_classes(c['angles']['20']['classes'])) or 'none'}"
                                          " at 20" for c in cls_bad) +
                f", so {'it contradicts' if len(cls_bad) == 1 else 'they contradict'} the figure. ")
    turn_bad = [c for c in cls_ok if any(t["p_value"] <= 0.05 for a in ("10", "20")
                                         for t in (c["angles"][a].get("turns") or {}).values())]
    for c in turn_bad:
        rng = "; ".join(f"{a} deg: " + ", ".join(f"{t['per_10000']:.1f} (p {_p(t['p_value'])})"
                                                for t in c["angles"][a]["turns"].values())
                        for a in ("10", "20") if c["angles"][a].get("turns"))
        turns = next(c["angles"][a]["turns"] for a in ("10", "20") if c["angles"][a].get("turns"))
        txt += (f"{c['reading']} at height {c['height']:.3g} depends on the turn of its pyramids' edges about the "
                f"normal: turned by {_list(list(turns))} deg, it gives {rng} per 10,000, not all consistent with "
                "the paper. ")
    if cands:
        txt += (f"The heights of the scan's fits were selected because they fit; the fresh triples remove the "
                f"scan's own noise at that height, not the selection, and a test that does not reject is not a "
                f"confirmation: any rate within {ci['10'][0]:.0f} to {ci['10'][1]:.0f} and {ci['20'][0]:.0f} to "
                f"{ci['20'][1]:.0f} per 10,000 is consistent with the paper's 10,000 grasps. ")
    best = [c for c in cls_ok if c not in turn_bad]
    if best:
        txt += ("**Answer:** the one reading consistent with both counts on fresh triples, with Fig. 12's classes "
                "and at every turn of its edges tried is " if len(best) == 1 else
                "**Answer:** the readings consistent with both counts on fresh triples, with Fig. 12's classes "
                "and at every turn tried are ")
        txt += "; ".join(conf(c) for c in best) + ". " + ("This is" if len(best) == 1 else "These are")
        txt += " a candidate, not an explanation: the paper's text does not describe it"
        txt += ("; and the paper's method intersects exact circular cones with the contact plane (its "
                "Proposition 5), not pyramids. " if any(c["reading"].startswith("pyramid") for c in best) else ". ")
    else:
        txt += ("**Answer:** no single reading tried fits 33 and 217 together on fresh triples, with the paper's "
                "Fig. 12 classes and at every turn of a pyramid's edges tried")
        txt += (("; the nearest, " + "; ".join(conf(c) for c in turn_bad) + ", does so only at turn 0 of the hull "
                 "oracle's frame, which nothing in the paper fixes") if turn_bad else "")
        txt += ". The data do not identify what produced the paper's cone counts. "
    # the steps of the curves: the friction angle passes the elevation of the lateral normals, atan(1 / height)
    steps = ", ".join(f"cot {a} deg = {1 / math.tan(math.radians(a)):.3g}" for a in (20, 10))
    txt += (f"The counts jump where the friction angle passes the elevation of the lateral surface's normals, "
            f"atan(1 / height): at heights {steps} (the figure), so small differences in the set-up move the "
            "counts a lot. ")
    if ("cube", 10) in big:
        c = big[("cube", 10)]
        txt += (f"The cube's count, {1e4 * c['rate']:.1f} per 10,000 from {st['big_n']:,} triples, is "
                f"{'consistent' if c['p_value'] > 0.05 else 'not consistent'} with the paper's 284 "
                f"(p = {_p(c['p_value'])}); the cube's flat faces do not exercise the cone's curved lateral "
                "surface, so this says nothing of how the paper's implementation treated the cone.")
    return ["**Conclusion.** " + txt, ""]


def results_rows(res):
    """The rows of the results table (paper.json's experiments), the paper's count and p beside its rows."""
    n = res["n"]
    out = []
    for e in res["experiments"]:
        lo, hi = e["force_closure_ci95"]
        pub = e.get("published")
        v = e["verdicts"]
        out.append(f"| {e['experiment']} | {e['half_angle_degrees']} | {e['convention']} | {e['force_closure']} | "
                   f"{lo * n:.0f} to {hi * n:.0f} ({100 * lo:.2f}% to {100 * hi:.2f}%) | "
                   f"{pub['paper'] if pub else '-'} | {_p(pub['p_value']) if pub else '-'} | "
                   f"{v['EQUILIBRIUM']} | {v['NO_EQUILIBRIUM']} |")
    return out


def main():
    res = json.loads((ROOT / "reports" / "paper.json").read_text())
    n = res["n"]
    out = ["# The paper's Section IV examples, reproduced", "",
           "Commands (from the repository root; the figures and this page are regenerated by them):", "",
           f"    closure paper --n {n} --oracle-n {res['oracle_n']} --seed {res['seed']} "
           "--json reports/paper.json --figures reports/figures",
           "    python reports/make_paper_study.py", "    python reports/make_paper_md.py", "",
           f"Machine: {os.cpu_count()}-core {platform.machine()} virtual machine, Python {platform.python_version()}. "
           "Counts are exact verdicts (closure.check_batch, equal to closure.check row for row) and do not "
           "depend on the machine; times do.", "",
           "## Set-up", "",
           "- Cube: side 3, centred at the origin, friction half-angle 10 degrees (mu = tan 10 deg).",
           "- Cone: base radius 1 at z = 0, apex on the z axis. Slant height sqrt(10) (height 3) is the reading "
           "of the extracted text's \"generatrix ... is 10\" with a lost square-root sign; the literal slant 10 "
           "(height sqrt(99)) is reported beside it (`cone-slant-10`). Half-angles 10 and 20 degrees.",
           f"- {n} triples of independent contacts per experiment, seeded (`numpy.random.default_rng([seed, "
           "experiment, convention])`); the same triples for both half-angles of one object and convention, so "
           "the counts are comparable (more friction never loses a force-closure grasp).",
           "- Sampling `area` (default): each contact uniform by area over the whole surface. Sampling `equal` "
           "(cone only): base or lateral surface with probability 1/2, then uniform on it. The paper says only "
           "\"at random\"; for the cube the two conventions coincide (six equal faces).",
           "- Inward normals; edges and the apex are reached with probability zero (see closure/testing/objects.py).",
           "", "## Results", "",
           "The paper's counts are out of its own 10,000 random grasps; `p` is the two-sided unconditional test "
           "of the two samples (here and the paper's; Barnard's, pooled z, see below), given for the reading the "
           "paper describes (uniform by area; its cone of slant sqrt(10)).", "",
           "| experiment | half-angle | sampling | force closure | 95% interval (Clopper-Pearson) "
           "| paper's count (of 10,000) | p | EQUILIBRIUM | NO_EQUILIBRIUM |",
           "|---|---:|---|---:|---|---:|---:|---:|---:|"]
    out += results_rows(res)
    path = ROOT / "reports" / "paper-study.json"
    out += (study_section(json.loads(path.read_text())) if path.exists() else
            ["", "(The study of the published counts is missing: run `python reports/make_paper_study.py`.)"])
    out += ["", "## Configuration classes of the force-closure grasps", "",
            "Cube classes follow the paper's Fig. 11: (a) \"three contact points lie on the paralleling surfaces\" "
            "is `2 + 1 on opposite faces`; (b) \"two contact points lie on the paralleling surfaces, "
            "respectively, and one lies on a side face\" is `1 + 1 on opposite faces, 1 on a side face`.", "",
            "| experiment | half-angle | sampling | classes (count) |", "|---|---:|---|---|"]
    for e in res["experiments"]:
        cls = "; ".join(f"{k}: {c}" for k, c in e["classes_force_closure"].items()) or "none"
        out.append(f"| {e['experiment']} | {e['half_angle_degrees']} | {e['convention']} | {cls} |")
    ncls = {(e["experiment"], e["half_angle_degrees"]): len(e["classes_force_closure"])
            for e in res["experiments"] if e["convention"] == "area"}
    out += ["", "The paper shows one contact configuration for the cone's force-closure grasps at 10 degrees "
            "(Fig. 12(a)) and two at 20 degrees (Fig. 12(a) and (b)), and two for the cube (Fig. 11). Classes "
            f"found here (uniform by area): cube {ncls.get(('cube', 10))}; cone with slant sqrt(10): "
            f"{ncls.get(('cone', 10))} at 10 degrees, {ncls.get(('cone', 20))} at 20; literal slant 10: "
            f"{ncls.get(('cone-slant-10', 10))} at 10 degrees, {ncls.get(('cone-slant-10', 20))} at 20. "
            "Only the sqrt(10) reading matches the paper's description at both angles, which supports it.",
            "", "## Agreement with the oracles on the same triples", "",
            f"The first {res['oracle_n']} triples of each experiment through the SOCP oracle (exact cones, "
            "Clarabel, band 1e-6) and the qhull oracle (inscribed 8-edge pyramids, band 1e-9). `unknown`: inside "
            "the oracle's band (it says UNKNOWN); `expected`: the inscribed pyramid says less than the truth, as "
            "its approximation allows; `wrong`: anything else.", "",
            "| experiment | half-angle | sampling | SOCP agree | SOCP unknown | SOCP wrong | hull agree | "
            "hull unknown | hull expected | hull wrong |", "|---|---:|---|---:|---:|---:|---:|---:|---:|---:|"]
    for e in res["experiments"]:
        s, h = e["oracles"].get("socp", {}), e["oracles"].get("hull-inner", {})
        out.append(f"| {e['experiment']} | {e['half_angle_degrees']} | {e['convention']} | {s.get('agree')} | "
                   f"{s.get('unknown')} | {s.get('wrong')} | {h.get('agree')} | {h.get('unknown')} | "
                   f"{h.get('expected')} | {h.get('wrong')} |")
    out += ["", "## Time per grasp", "",
            "The paper: 10,000 cube triples in 154 ms (15.4 us a grasp) and 10,000 cone triples (10 degrees) in "
            "83 ms (8.3 us) on a 300 MHz SGI O2, uncertified floating point. Here, CPU time (both cores) of "
            "`check_batch` per grasp, exact fallbacks included, and of the scalar certified `closure.check` "
            "(with its certificate) on the first 200 triples:", "",
            "| experiment | half-angle | sampling | rows decided by the float filter | check_batch CPU us/grasp | "
            "check_batch wall us/grasp | closure.check CPU us/grasp | paper us/grasp |",
            "|---|---:|---|---:|---:|---:|---:|---:|"]
    for e in res["experiments"]:
        ms = PAPER_MS.get((e["experiment"], e["half_angle_degrees"])) if e["convention"] == "area" else None
        out.append(f"| {e['experiment']} | {e['half_angle_degrees']} | {e['convention']} | "
                   f"{100 * e['filter_decided']:.2f}% | {e['cpu_us_per_grasp_batch']:.3g} | "
                   f"{e['wall_us_per_grasp_batch']:.3g} | {e['cpu_us_per_grasp_scalar_check']:.3g} | "
                   f"{ms * 1000 / 10000 if ms else '-'} |")
    cube = next(e for e in res["experiments"] if e["experiment"] == "cube")
    rest = (f"the filter still leaves {100 - 100 * cube['filter_decided']:.2f}% of the cube's rows to exact "
            "arithmetic, and they dominate its time per grasp." if cube["filter_decided"] < 1 else
            "the kernel certifies them anyway: the candidates that may pass are summed into a probe point, and "
            "where every row is certainly strict there, force closure is certain whatever the zero is, so no "
            "cube row needs exact arithmetic.")
    out += ["", "On the cube, about 2% of the triples (two contacts on one face and the third on the opposite "
            "face, all normals parallel) have cone boundary lines that are exactly parallel, so some sign the "
            "point test needs is exactly zero, which floats cannot certify; " + rest, "",
            "## Figures", "",
            "Force-closure grasps by configuration class (up to four examples each; red: contacts, blue: inward "
            "normals and friction-cone generators, orange: the contact triangle):", ""]
    for stem, paths in res.get("figures", {}).items():
        for p in paths:
            out.append(f"![{stem}](figures/{os.path.basename(p)})")
            out.append("")
    (ROOT / "reports" / "paper.md").write_text("\n".join(out) + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()
