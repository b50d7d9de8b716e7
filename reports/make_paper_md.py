"""Write reports/paper.md from reports/paper.json (made by `closure paper`).

Run from the repository root:

    closure paper --n 10000 --oracle-n 10000 --seed 0 --json reports/paper.json --figures reports/figures
    python reports/make_paper_study.py
    python reports/make_paper_md.py
"""

import json
import os
import platform
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
#: the paper's timings (SGI O2, 300 MHz): total ms for 10,000 triples
PAPER_MS = {("cube", 10): 154, ("cone", 10): 83}


def _p(p):
    return f"{p:.2g}" if p >= 1e-4 else f"{p:.1e}"


def study_section():
    """The published counts' study (reports/paper-study.json, from reports/make_paper_study.py)."""
    path = ROOT / "reports" / "paper-study.json"
    if not path.exists():
        return ["", "(The study of the published counts is missing: run `python reports/make_paper_study.py`.)"]
    st = json.loads(path.read_text())
    out = ["", f"### The paper's rows from {st['big_n']:,} triples", "",
           f"The same rows from {st['big_n']:,} seeded triples each (`python reports/make_paper_study.py`); `p`: the "
           "two-sided binomial test of the paper's count out of 10,000 against this rate.", "",
           "| experiment | half-angle | force closure | rate (95% interval) | per 10,000 | paper's count | p |",
           "|---|---:|---:|---|---:|---:|---:|"]
    for r in st["big_rates"]:
        lo, hi = r["ci95"]
        out.append(f"| {r['experiment']} | {r['half_angle_degrees']} | {r['force_closure']} | "
                   f"{100 * r['rate']:.3f}% ({100 * lo:.3f}% to {100 * hi:.3f}%) | {1e4 * r['rate']:.1f} | "
                   f"{r['paper']} | {_p(r['p_value'])} |")
    out += ["", "## The cone's published counts: what could produce them", "",
            f"Each reading below changes one thing in the set-up; for each, the cone's height (base radius 1) "
            f"is scanned over {len(st['heights'])} values from {st['heights'][0]} to {st['heights'][-1]}, "
            f"{st['scan_n']:,} seeded triples per height (the hull oracle's pyramid readings: the first "
            f"{st['pyramid_n']:,}), the same triples for both angles. `consistent heights`: where the two-sided "
            "Fisher test of the paper's count against the scan's count gives p > 0.05; `joint`: the height "
            "with the largest smaller p-value of the two angles.", "",
            "| reading | meaning | 10 deg: consistent heights (paper 33) | 20 deg: consistent heights (paper 217) "
            "| joint: height, per 10,000 at 10 / 20 deg, p at 10 / 20 deg | fits both |",
            "|---|---|---|---|---|---|"]

    def hs(v):
        return ", ".join(f"{h:.3g}" for h in v) or "none"

    fits = []
    for r, f in st["fit"].items():
        j = f["joint"]
        pa = f["per_angle"]
        if j["fits_both"]:
            fits.append(r)
        out.append(f"| {r} | {st['readings'][r]} | {hs(pa['10']['heights_consistent'])} | "
                   f"{hs(pa['20']['heights_consistent'])} | {j['height']:.3g}: {j['per_10000']['10']:.1f} / "
                   f"{j['per_10000']['20']:.1f}, p {_p(j['p_10'])} / {_p(j['p_20'])} | "
                   f"{'yes' if j['fits_both'] else 'no'} |")
    out += ["", f"![count against height]({st['figure'].replace('reports/', '')})", ""]
    if st.get("literal_slant_10"):
        out += ["At the printed text's literal slant 10 (height sqrt(99) = 9.95), a reading fixed before any "
                f"count was seen, every reading on {st['confirm_n']:,} fresh triples (seed 1):", "",
                "| reading | per 10,000 at 10 deg (paper 33) | p | per 10,000 at 20 deg (paper 217) | p | "
                "consistent with both |", "|---|---:|---:|---:|---:|---|"]
        for c in st["literal_slant_10"]:
            a10, a20 = c["angles"]["10"], c["angles"]["20"]
            out.append(f"| {c['reading']} | {a10['per_10000']:.1f} | {_p(a10['p_value'])} | "
                       f"{a20['per_10000']:.1f} | {_p(a20['p_value'])} | {'yes' if c['holds'] else 'no'} |")
        out += [""]
    out += conclusion(st, fits)
    return out


def conclusion(st, fits):
    """The plain conclusion, from the numbers."""
    area = st["fit"]["area"]
    at3 = {a: next(row for row in st["scan"]["area"][a] if abs(row["height"] - 3.0) < 1e-12) for a in ("10", "20")}
    lines = ["**Conclusion.** ", ""]
    txt = (f"At the paper's cone (height 3, uniform by area) the scan gives {at3['10']['per_10000']:.1f} and "
           f"{at3['20']['per_10000']:.1f} force-closure grasps per 10,000 at 10 and 20 degrees, against the "
           f"paper's 33 and 217. Under that reading the 10-degree count is consistent with 33 only at heights "
           f"{hs_text(area['per_angle']['10']['heights_consistent'])} and the 20-degree count with 217 only at "
           f"{hs_text(area['per_angle']['20']['heights_consistent'])}: ")
    held = [c for c in st.get("confirmed", []) if c["holds"]]
    failed = [c for c in st.get("confirmed", []) if not c["holds"]]

    def conf(c):
        a10, a20 = c["angles"]["10"], c["angles"]["20"]
        return (f"{c['reading']} at height {c['height']:.3g}: {a10['per_10000']:.1f} and {a20['per_10000']:.1f} "
                f"per 10,000, p {_p(a10['p_value'])} and {_p(a20['p_value'])}")

    if not fits:
        txt += ("no single height fits both, and none of the other readings (equal weight per surface, the "
                "angle as the full apex angle, equilibria counted as force closure, inscribed or circumscribed "
                "pyramids) fits 33 and 217 together at any scanned height either. ")
    else:
        txt += (f"no single height fits both. Among the other readings, {', '.join(fits)} fit both at one "
                f"scanned height; the scan tests {len(st['fit'])} readings at {len(st['heights'])} heights (and "
                f"the pyramid readings on only {st['pyramid_n']:,} triples, as noisy as the paper's own sample), "
                "so fits are expected by chance, and each was retested on "
                f"{st['confirm_n']:,} fresh triples at its height. ")
        if failed:
            txt += "Not confirmed: " + "; ".join(conf(c) for c in failed) + ". "
        if held:
            txt += ("Consistent again on the fresh sample: " + "; ".join(conf(c) for c in held) + ". ")
    lit = [c["reading"] for c in st.get("literal_slant_10", []) if c["holds"]]
    txt += ("At the printed slant 10, a height chosen before any count was seen, " +
            (", ".join(lit) + " is consistent with both counts and no other reading is. " if lit else
             "no reading is consistent with both counts. "))
    if held or lit:
        txt += ("These are candidates, not explanations: each fit is at p values that a few tries in "
                f"{len(st['fit'])} readings reach by chance now and then, the paper's method intersects exact "
                "circular cones with the contact plane (its Proposition 5) rather than pyramids, and a "
                "pyramid's count depends on how its edges are turned about the normal (here the hull oracle's "
                "frame). ")
    txt += ("The counts jump where the friction angle passes the elevation of the lateral surface's normals, "
            "atan(1 / height): at height cot 20 deg = 2.75 and cot 10 deg = 5.67 (the figure); the paper's 217 "
            "lies on the first of these steps, so small differences in the set-up move it a lot. ")
    if not held and not lit:
        txt += ("The data do not identify what produced the paper's cone counts. ")
    txt += ("The cube's 284 is consistent with the reproduction, so the algorithm is not in question, only the "
            "cone's set-up as printed. Contacts on the rim or at the apex have probability zero under any "
            "continuous sampling, so excluding or including them cannot explain the difference.")
    lines[0] += txt
    return lines


def hs_text(v):
    if not v:
        return "none of those scanned"
    return ", ".join(f"{h:.3g}" for h in v)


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
           "The paper's counts are out of its own 10,000 random grasps; `p` is the two-sided Fisher exact test "
           "of the two samples (here and the paper's), given for the reading the paper describes (uniform by "
           "area; its cone of slant sqrt(10)).", "",
           "| experiment | half-angle | sampling | force closure | 95% interval (Clopper-Pearson) | paper's count "
           "| p | EQUILIBRIUM | NO_EQUILIBRIUM |",
           "|---|---:|---|---:|---|---:|---:|---:|---:|"]
    for e in res["experiments"]:
        lo, hi = e["force_closure_ci95"]
        pub = e.get("published")
        v = e["verdicts"]
        out.append(f"| {e['experiment']} | {e['half_angle_degrees']} | {e['convention']} | {e['force_closure']} | "
                   f"{lo * n:.0f} to {hi * n:.0f} ({100 * lo:.2f}% to {100 * hi:.2f}%) | "
                   f"{pub['paper'] if pub else '-'} | {_p(pub['p_value']) if pub else '-'} | "
                   f"{v['EQUILIBRIUM']} | {v['NO_EQUILIBRIUM']} |")
    out += study_section()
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
