"""A campaign's summary.md and its PNG plots (agreement heatmap, margins near zero, throughput)."""

from __future__ import annotations

import os

import numpy as np

__all__ = ["markdown", "plots"]


def _names(summary):
    return ["truth"] + list(summary["params"]["methods"])


def _matrix(summary):
    names = _names(summary)
    A = np.full((len(names), len(names)), np.nan)
    for i in range(len(names)):
        A[i, i] = 1.0
    for p, v in summary["agreement"].items():
        a, b = p.split("|")
        if v["rate"] is not None and a in names and b in names:
            i, j = names.index(a), names.index(b)
            A[i, j] = A[j, i] = v["rate"]
    return names, A


def _save(fig, path):
    """A PNG written whole, never through a link (`closure.testing.fuzz.files.write_atomic`); a failed write (a
    full disk) names the file."""
    import io

    from closure.testing.fuzz.files import write_atomic

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    write_atomic(path, buf.getvalue())


def plots(summary, out):
    """The campaign's PNGs, {name: file}; none (an empty dict, and summary.md says why) without
    matplotlib, which the ``plot`` extra installs: a campaign never fails for want of a figure."""
    try:
        import matplotlib
    except ImportError:
        return {}

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    paths = {}
    names, A = _matrix(summary)
    fig, ax = plt.subplots(figsize=(1 + 0.6 * len(names), 0.8 + 0.55 * len(names)))
    im = ax.imshow(A, vmin=np.nanmin(A) if np.isfinite(A).any() else 0, vmax=1, cmap="viridis")
    ax.set_xticks(range(len(names)), names, rotation=60, ha="right", fontsize=8)
    ax.set_yticks(range(len(names)), names, fontsize=8)
    for i in range(len(names)):
        for j in range(len(names)):
            if np.isfinite(A[i, j]):
                ax.text(j, i, f"{100 * A[i, j]:.1f}", ha="center", va="center", fontsize=6,
                        color="w" if A[i, j] < 0.9 * np.nanmax(A) else "k")
    fig.colorbar(im, ax=ax, label="share of cases both decided with equal verdicts")
    ax.set_title("agreement between methods (%)", fontsize=10)
    fig.tight_layout()
    paths["agreement"] = os.path.join(out, "agreement.png")
    _save(fig, paths["agreement"])
    plt.close(fig)

    ms = {m: h for m, h in summary["margins"].items() if sum(h)}
    if ms:
        edges = summary["margin_bins"]
        labels = [f"<{edges[0]:g}"] + [f"[{a:g},{b:g})" for a, b in zip(edges[:-1], edges[1:])] + [f">={edges[-1]:g}"]
        fig, ax = plt.subplots(figsize=(10, 4))
        w = 0.8 / len(ms)
        for k, (m, h) in enumerate(ms.items()):
            ax.bar(np.arange(len(h)) + k * w, h, width=w, label=m)
        ax.set_yscale("log")
        ax.set_xticks(np.arange(len(labels)) + 0.4, labels, rotation=60, ha="right", fontsize=7)
        ax.set_ylabel("cases")
        ax.set_title("oracle margins near zero (> 0: force-closure side)", fontsize=10)
        ax.legend(fontsize=7)
        fig.tight_layout()
        paths["margins"] = os.path.join(out, "margins.png")
        _save(fig, paths["margins"])
        plt.close(fig)

    cps = {m: v for m, v in summary["speed"]["cases_per_second"].items() if v}
    if cps:
        fig, ax = plt.subplots(figsize=(8, 0.6 + 0.35 * len(cps)))
        items = sorted(cps.items(), key=lambda kv: kv[1])
        ax.barh([k for k, _ in items], [v for _, v in items])
        ax.set_xscale("log")
        ax.set_xlabel("cases per second (one process; includes each method's exact fallbacks)")
        ax.set_title("throughput per method", fontsize=10)
        fig.tight_layout()
        paths["throughput"] = os.path.join(out, "throughput.png")
        _save(fig, paths["throughput"])
        plt.close(fig)
    return {k: os.path.basename(v) for k, v in paths.items()}


CLASS_NOTES = {
    "certified": "claim exact, certified verdicts: any real disagreement is a bug",
    "oracle": "optimisation and hull oracles: claim the verdict outside their tolerance band",
    "plugin": "your own checkers (module:function)",
    "baseline": "the paper's literal procedure and floats without error bounds: documented to fail on "
                "degenerate grasps, shown for comparison",
    "peer": "the GraspIt! and Dex-Net conventions: documented to differ (binary, inscribed pyramids)",
}


def findings_lines(summary):
    """Real disagreements per class of method: what is a bug apart from documented behaviour."""
    from closure.testing.harness import CLASSES, method_class

    f = summary.get("findings")
    if f is None:  # a summary written before classes: derive them from the relations
        from closure.testing.fuzz import findings

        f = findings(summary["params"]["methods"], summary["relations"], summary["verdicts"])
    present = {method_class(m) for m in summary["params"]["methods"]}
    out = ["| class | real disagreements | methods | meaning |", "|---|---:|---|---|"]
    for c in CLASSES:
        if c in present:
            ms = ", ".join(m for m in summary["params"]["methods"] if method_class(m) == c)
            out.append(f"| {c} | {f.get(c, 0)} | {ms} | {CLASS_NOTES[c]} |")
    if f.get("no_truth"):
        k = f["no_truth"]
        out += ["", f"{k} case{'s' if k != 1 else ''} got no certified verdict from the certified check (counted "
                "against the certified methods by --fail-on)."]
    rej = summary.get("rejected_lines") or {}
    if rej:
        out += ["", "Log lines not counted (incomplete, of the wrong shape or of another campaign): "
                + ", ".join(f"{v} {k}" for k, v in rej.items()) + "."]
    return out


def markdown(summary) -> str:
    p = summary["params"]
    methods = list(p["methods"])
    out = ["# Fuzzing campaign", "",
           f"Command: `closure fuzz --n {p['n']} --seed {p['seed']} --shard-size {p['shard_size']} "
           f"--families {' '.join(p['families'])} --methods {' '.join(methods)}`", "",
           f"{summary['cases']} cases in {summary['shards']} shards"
           + ("" if summary["complete"] else " (INCOMPLETE: resume it with --resume)")
           + f"; the float filter of the certified check fell back to exact arithmetic on "
           f"{100 * summary['filter_fallback_rate']:.2f}% of cases.", ""]
    out += ["## Findings", ""] + findings_lines(summary) + [""]
    out += ["## Answers against the certified verdict", "",
            "| method | agree | unknown | expected | real | no truth |", "|---|---:|---:|---:|---:|---:|"]
    for m in methods:
        r = summary["relations"].get(m, {})
        out.append(f"| {m} | {r.get('agree', 0)} | {r.get('unknown', 0)} | {r.get('expected', 0)} | "
                   f"{r.get('real', 0)} | {r.get('no-truth', 0)} |")
    out += ["", "unknown: the method said UNKNOWN (inside its tolerance band); expected: allowed by its declared "
            "approximation (inscribed pyramids may say less, circumscribed more); real: anything else; "
            "no truth: the certified check hit its exactness limit (collinear 3-D marginal cases).", ""]
    out += ["## Real disagreements", ""]
    if not summary["disagreements"]:
        out.append("None.")
    else:
        out += ["| signature | count | shrunk case files |", "|---|---:|---|"]
        for d in summary["disagreements"]:
            links = ", ".join(f"[{c}](cases/{c}.json)" for c in d.get("cases", []))
            c = d.get("cause")  # a peer's: closure/testing/causes.py
            why = f" (cause: {c['cause']}{', ' + c['how'] if c.get('how') else ''})" if c else ""
            out.append(f"| {d['signature']}{why} | {d['count']} | {links} |")
    out += ["", "## Verdicts per method and family", ""]
    fams = p["families"]
    for m in ["truth"] + methods:
        v = summary["verdicts"].get(m, {})
        keys = sorted({k for f in v.values() for k in f})
        out += [f"**{m}**", "", "| family | " + " | ".join(keys) + " |", "|---|" + "---:|" * len(keys)]
        for f in fams:
            if f in v:
                out.append(f"| {f} | " + " | ".join(str(v[f].get(k, 0)) for k in keys) + " |")
        out.append("")
    names, A = _matrix(summary)
    out += ["## Agreement matrix (% of cases both decided with equal verdicts; binary methods on FC or not)", "",
            "| | " + " | ".join(names) + " |", "|---|" + "---:|" * len(names)]
    for i, a in enumerate(names):
        out.append(f"| {a} | " + " | ".join("" if not np.isfinite(A[i, j]) else f"{100 * A[i, j]:.2f}"
                                           for j in range(len(names))) + " |")
    sp = summary["speed"]
    out += ["", "## Speed (one process per shard; timings vary between runs)", "",
            "| method | cases/s | seconds |", "|---|---:|---:|"]
    for m, t in sorted(sp["seconds"].items(), key=lambda kv: -kv[1]):
        c = sp["cases_per_second"].get(m)
        out.append(f"| {m} | {c:.3g} | {t:.2f} |" if c else f"| {m} | - | {t:.2f} |")
    if sp.get("wall_seconds"):
        out.append(f"\nWall time of this run: {sp['wall_seconds']:.1f} s.")
    out += ["", "## Plots", ""]
    for k, f in summary.get("plots", {}).items():
        out.append(f"![{k}]({f})")
    if not summary.get("plots"):
        out.append("No plots: matplotlib is not installed (pip install 'closure[plot]').")
    v = summary["versions"]
    out += ["", "## Versions", "", ", ".join(f"{k} {val}" for k, val in v.items()), ""]
    return "\n".join(out)
