"""The scaling section of reports/bench.md and its figures, from reports/scaling.json.

    closure bench --scaling --json reports/scaling.json
    python reports/make_bench_md.py   # calls section() below; figures under reports/figures/
"""

import json
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

from closure.studies.scaling import table  # noqa: E402

FIG = HERE / "figures"
NAMES = ("scaling-n.png", "scaling-parallel.png", "scaling-stages.png")


def figures(res):
    """Rate against N (log-log), rate against threads and jobs, the mix's stage shares."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    FIG.mkdir(exist_ok=True)
    fig, ax = plt.subplots(figsize=(5.5, 3.8))
    for d, rows in res["sizes"].items():
        ax.loglog([r["n"] for r in rows], [r["grasps_per_second"] for r in rows], "o-", label=f"random {d}")
    ax.set_xlabel("N (grasps in the run)")
    ax.set_ylabel("grasps / s (check_batch)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(FIG / NAMES[0], dpi=120)
    plt.close(fig)

    c = res.get("campaigns")
    fig, axes = plt.subplots(1, 2 if c else 1, figsize=(9 if c else 5, 3.6), squeeze=False)
    ax = axes[0][0]
    for d, rows in res["threads"].items():
        ax.plot([r["threads"] for r in rows], [r["grasps_per_second"] for r in rows], "o-", label=f"random {d}")
    ax.set_xlabel("threads")
    ax.set_ylabel("grasps / s (check_batch)")
    ax.set_xticks(sorted({r["threads"] for rows in res["threads"].values() for r in rows}))
    ax.set_ylim(bottom=0)
    ax.legend()
    if c:
        ax = axes[0][1]
        for ex in dict.fromkeys(r["executor"] for r in c["runs"]):
            rs = [r for r in c["runs"] if r["executor"] == ex]
            ax.plot([r["jobs"] for r in rs], [r["cases_per_second"] for r in rs], "o-", label=ex)
        ax.set_xlabel("jobs (worker processes)")
        ax.set_ylabel("campaign cases / s")
        ax.set_xticks(sorted({r["jobs"] for r in c["runs"]}))
        ax.set_ylim(bottom=0)
        ax.legend()
    fig.tight_layout()
    fig.savefig(FIG / NAMES[1], dpi=120)
    plt.close(fig)

    x = res["mix"]
    labels = ["mix"] + list(x["per_family"])
    parts = [x] + list(x["per_family"].values())
    # each bar: the rows the kernel decides, then the rest split by the stage shares of their sign tests
    stages = [("kernel filter", lambda p: p["kernel_share"])] + [
        (name, lambda p, k=k: (1 - p["kernel_share"]) * p["sign_shares"][k])
        for name, k in (("scalar float filter", "filter"), ("double-double", "expansion"), ("exact", "exact"))]
    fig, ax = plt.subplots(figsize=(8, 3.8))
    left = [0.0] * len(parts)
    for name, f in stages:
        vals = [f(p) for p in parts]
        ax.barh(labels, vals, left=left, label=name)
        left = [a + b for a, b in zip(left, vals)]
    ax.invert_yaxis()
    ax.set_xlabel("share (kernel: of rows; other stages: of the remaining rows, by their sign tests)")
    ax.set_xlim(0, 1)
    ax.legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    fig.savefig(FIG / NAMES[2], dpi=120)
    plt.close(fig)


def section():
    """The markdown of the scaling section ('' when reports/scaling.json is missing); writes the figures."""
    path = HERE / "scaling.json"
    if not path.exists():
        return ""
    res = json.loads(path.read_text())
    figures(res)
    m = res["machine"]
    load = m["load_start"][0] if m.get("load_start") else None
    # the 1-minute load average counts the minute before the run too (the main bench, if it ran
    # just before): below about one busy core the machine is taken as otherwise idle
    if load is not None and load < 1.2:
        state = (f"Measured on an otherwise idle machine (1-minute load average {load:.1f} at the start, on "
                 f"{m['cores']} cores); verdict counts do not depend on the load.")
    else:
        state = (f"Provisional: measured on a shared machine whose 1-minute load average was "
                 f"{load if load is None else round(load, 1)} at the start on {m['cores']} cores, so rates are "
                 "lower and noisier than on an idle machine; verdict counts do not depend on the load.")
    calls = [(r["threads"], r.get("small_call_ms")) for r in res["threads"].get("3d", [])]
    calls = [(t, ms) for t, ms in calls if ms is not None]
    fixed = ("" if not calls else " A call's fixed cost (a 1e3-row 3-D call) was "
             + ", ".join(f"{ms:.2g} ms with {t} thread{'s' if t > 1 else ''}" for t, ms in calls)
             + ": where it grows with the threads, the parallel kernel waits for its threads to be scheduled"
             " on the busy cores, which is what the small N pay.")
    return f"""
## Scaling: cost as the work grows

Command (one run; `closure bench --scaling --scaling-top 1e8` goes to 1e8 rows):

    closure bench --scaling --json reports/scaling.json
    python reports/make_bench_md.py   # this page and the figures below, from the JSON

{state} Rates are wall-clock; check_batch's rate against N counts its own time only
(the random rows are drawn chunk by chunk, outside the timing).{fixed}

{table(res)}

![grasps a second against N](figures/{NAMES[0]})
![grasps a second against threads, campaign cases a second against jobs](figures/{NAMES[1]})
![the share each stage decides](figures/{NAMES[2]})
"""


if __name__ == "__main__":
    print(section())
