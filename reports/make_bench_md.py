"""Write reports/bench.md from reports/bench.json (made by `closure bench`).

    closure bench --n 1000000 --sample 200 --json reports/bench.json
    closure bench --scaling --json reports/scaling.json   # the scaling section (reports/make_scaling.py)
    python reports/make_bench_md.py
"""

import json
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

from closure.studies.bench import table  # noqa: E402

#: check_batch on the same workloads before the lanes and the kernel's degenerate stages (main at
#: 87f65ca, reports/bench.md of that commit, same machine): the "not slower" goals compare with these
BEFORE = {"3d-random": 6.83e6, "2d-random": 9.09e6, "cube": 8.32e6, "near-degenerate": 22.6}


def goals(res):
    """The speed goals this page measures, each with what was measured and whether it is met."""
    w = res["workloads"]
    rate = {k: v["methods"]["check_batch"]["grasps_per_second"] for k, v in w.items()}
    scaling = HERE / "scaling.json"
    mix = json.loads(scaling.read_text())["mix"] if scaling.exists() else None

    def met(ok):
        return "met" if ok else "NOT met"

    def target(ok):
        return "; target reached" if ok else "; target not reached"

    rows = ["", "## Goals", "",
            "| goal | measured | |", "|---|---:|---|",
            f"| 3-D random, certified, 2 cores: >= 1.2e7 grasps/s (target 2e7) | {rate['3d-random']:.3g} | "
            f"{met(rate['3d-random'] >= 1.2e7)}{target(rate['3d-random'] >= 2e7)} |"]
    for wl in ("2d-random", "cube"):
        rows.append(f"| {wl}: not slower than before ({BEFORE[wl]:.3g}) | {rate[wl]:.3g} | "
                    f"{met(rate[wl] >= 0.95 * BEFORE[wl])} (within 5%) |")
    nd = rate["near-degenerate"]
    rows.append(f"| near-degenerate: >= 1e3 rows/s (target 1e4; before {BEFORE['near-degenerate']:.3g}) | {nd:.3g} | "
                f"{met(nd >= 1e3)}{target(nd >= 1e4)} |")
    if mix:
        rows.append(f"| degenerate mix (scaling section): >= 2e4 rows/s | {mix['grasps_per_second']:.3g} | "
                    f"{met(mix['grasps_per_second'] >= 2e4)} |")
    for d, r in res.get("first_compile", {}).items():
        runs = r.get("cold_cpu", [r["cold"]["first_check_batch"]["cpu"]])
        c = r.get("median_cpu", runs[0])
        rows.append(f"| first check_batch of {d} from an empty cache: < 20 s | {c:.1f} CPU s (median of "
                    f"{len(runs)}: {', '.join(f'{x:.1f}' for x in runs)}) | {met(c < 20)} |")
    return "\n".join(rows) + "\n"


def main():
    res = json.loads((HERE / "bench.json").read_text())
    w = res["workloads"]
    m3, m2 = w["3d-random"]["methods"], w["2d-random"]["methods"]
    b3, b2 = m3["check_batch"]["grasps_per_second"], m2["check_batch"]["grasps_per_second"]
    runs3 = ", ".join(f"{x:.3g}" for x in m3["check_batch"].get("runs_grasps_per_second", [b3]))
    runs2 = ", ".join(f"{x:.3g}" for x in m2["check_batch"].get("runs_grasps_per_second", [b2]))
    nd = w["near-degenerate"]["methods"]["plain-float"]["wrong"]
    k = w["near-degenerate"].get("kernel_rows") or {}
    kr_nd = (f"the kernel's float bounds decide {k.get('float', 0)} of them, its double-double stage "
             f"{k.get('double_double', 0)}, the exact path {k.get('exact', 0)}" if k else "the exact path takes them")
    cube = w["cube"]

    cube_rest = ("the kernel certifies force closure there from a probe point (the sum of the candidates "
                 "that may pass) where every row is certainly strict." if cube["filter_decided"] == 1 else
                 "the kernel's probe point (the sum of the candidates that may pass) does not settle every such "
                 "row; the rest go to exact arithmetic and dominate the cube's time.")

    def per_grasp(ms, name):
        return ms["check_batch"]["grasps_per_second"] / ms[name]["grasps_per_second"] if name in ms else None

    lines = []
    for label, ms in (("3-D", m3), ("2-D", m2)):
        parts = []
        for name in ("hull-inner", "socp-direct", "socp-cvxpy", "lp"):
            r = per_grasp(ms, name)
            if r:
                parts.append(f"{r:.3g}x {name}")
        if parts:
            worst = min(per_grasp(ms, n) for n in ("hull-inner", "socp-direct") if n in ms)
            lines.append(f"* {label} random: check_batch per grasp is " + ", ".join(parts)
                         + f" ({'meets' if worst >= 1000 else 'misses'} the 1000x target against the hull and "
                         "SOCP oracles).")
    soc = {}
    for ms in (m3, m2):
        if "socp-direct" in ms and "socp-cvxpy" in ms:
            soc = ms
            break
    txt = f"""# Benchmark: every method on the same workloads, one run

Command (one process, one run; timings vary between runs, verdict counts do not):

    closure bench --n 1000000 --sample 200 --json reports/bench.json
    python reports/make_bench_md.py   # this page, from the JSON

Machine: {res['machine']['cpus']}-core x86_64 virtual machine, {res['machine']['platform']}, Python
{res['machine']['python']}; numba kernel for check_batch. Rates are grasps per second; ratios are
to check_batch in the same run; the last four columns compare each answer with check_batch's
certified verdict (for oracles: agree, UNKNOWN inside their band, expected by their declared
approximation, wrong). check_batch's rate is the median of three runs where a run is short
(3-D runs: {runs3}; 2-D runs: {runs2}).

{table(res)}

## Reading it

* check_batch: {b3:.3g} certified grasps/s on the 3-D random workload, {b2:.3g} on the 2-D one
  (both in lanes of 128 grasps). Most random 3-D grasps stop once the contact plane is seen to miss
  two friction cones (decided in the lanes' classification); every random 2-D
  grasp with friction needs the full 15-candidate point test, run over lanes of 128 grasps, where
  only 24 of its 60 signs need an error bound (the others are exact products of certain signs).
* The float filter decides {100 * w['3d-random']['filter_decided']:.2f}% of the random 3-D rows and
  {100 * w['2d-random']['filter_decided']:.2f}% of the 2-D ones. On the paper's cube it decides
  {100 * cube['filter_decided']:.2f}%: triples with two contacts on one face and the third on the
  opposite face have exactly parallel cone boundary lines, so a sign is exactly zero, which floats
  cannot certify; {cube_rest}
* plain-float, the same algorithm without error bounds, is wrong on {nd} of the
  {w['near-degenerate']['methods']['plain-float']['sample']} near-degenerate rows (exactly marginal squeezes
  moved by a few ulps); check_batch is never wrong there: {kr_nd}.
* The "x check_batch" column of the slow methods compares a Python loop over a small sample with
  the compiled batch.
{chr(10).join(lines)}
"""
    if soc:
        txt += (f"* The direct Clarabel SOCP path runs {soc['socp-direct']['grasps_per_second']:.3g} grasps/s, "
                f"{soc['socp-direct']['grasps_per_second'] / soc['socp-cvxpy']['grasps_per_second']:.2g}x the "
                "cached cvxpy model (`reports/oracles.md` compares with a fresh cvxpy problem).\n")
    from make_scaling import section  # the scaling section and its figures, from reports/scaling.json

    txt += goals(res)
    txt += section()
    (HERE / "bench.md").write_text(txt, encoding="utf-8")
    print("wrote reports/bench.md")


if __name__ == "__main__":
    main()
