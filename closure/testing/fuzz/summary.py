"""The summary of a campaign, computed from its log alone, and its findings (``--fail-on``).

Lines are taken in shard order, so a resumed campaign ends with exactly the summary of an
uninterrupted one (timings, kept apart under ``"speed"``, excepted). Findings are counted per
class of method (`closure.testing.harness.method_class`).
"""

from __future__ import annotations

import json
import os
from collections import Counter

from closure.testing import harness as H
from closure.testing.fuzz.files import LOG, check_folder, write_atomic
from closure.testing.fuzz.log import REJECT_KINDS, read_log
from closure.testing.fuzz.settings import plan, read_params, shard_key
from closure.testing.fuzz.shard import DECIDED, KEEP, MARGIN_EDGES, from_hex, sig_method
from closure.testing.fuzz.shrinking import shrink, write_case
from closure.testing.versions import versions

#: of the KEEP examples of a signature, how many are shrunk into case files (shrinking costs about a
#: second a case)
SHRINK = 1


def summarize(out, wall_seconds=None, write=True, plugins=None):
    """Aggregate the log of `out` (in shard order) into summary.json / summary.md, plots and cases.

    Only log lines that belong to the campaign count (see `read_log`); the
    rejected ones are counted under "rejected_lines". Writing runs every
    method on the shrunk cases, so a campaign with plug-ins needs them in
    `plugins` ({name: callable}, `closure.testing.harness.load_plugins`); reading
    (`write=False`) runs nothing.
    """
    from closure.testing.case import FileError

    if write:
        check_folder(out)
    params = read_params(out)
    lines, rejected, _ = read_log(os.path.join(out, LOG), params)
    order = {shard_key(s): i for i, s in enumerate(plan(params["n"], params["seed"], params["families"],
                                                    params["shard_size"]))}
    lines = sorted(lines, key=lambda ln: order[ln["key"]])
    methods = params["methods"]
    missing = [m for m in methods if H.is_plugin(m) and not (plugins and m in plugins)]
    if write and missing:
        raise FileError(f"the campaign in {out!r} used the plug-in {', '.join(missing)}: its summary runs every "
                        "method on the shrunk cases, so pass " + " ".join(f"--method {m}" for m in missing))
    verdicts, relations, margins, pairs, real, examples = {}, {}, {}, {}, Counter(), {}
    speed, cases_n, decided = Counter(), 0, 0
    for ln in lines:
        fam = ln["spec"]["family"]
        cases_n += ln["n"]
        decided += ln["filter_decided"]
        for m, c in ln["verdicts"].items():
            tgt = verdicts.setdefault(m, {}).setdefault(fam, Counter())
            tgt.update(c)
        for m, c in ln["relations"].items():
            relations.setdefault(m, Counter()).update(c)
            relations.setdefault(f"{m} [{fam}]", Counter()).update(c)
        for m, h in ln["margins"].items():
            margins[m] = [a + b for a, b in zip(margins.get(m, [0] * len(h)), h)]
        for p, (b, e) in ln["pairs"].items():
            acc = pairs.setdefault(p, [0, 0])
            acc[0] += b
            acc[1] += e
        real.update(ln["real"])
        for sig, ex in ln["examples"].items():
            keep = examples.setdefault(sig, [])
            for x in ex:
                if len(keep) < KEEP:
                    keep.append({**x, "family": fam, "seed": ln["spec"]["seed"]})
        speed.update(ln["speed"])
    summary = {
        "params": params, "cases": cases_n, "shards": len(lines), "complete": len(lines) == len(order),
        "filter_fallback_rate": (1 - decided / cases_n) if cases_n else 0.0,
        "verdicts": {m: {f: dict(sorted(c.items())) for f, c in fams.items()} for m, fams in verdicts.items()},
        "relations": {m: dict(sorted(c.items())) for m, c in sorted(relations.items())},
        "agreement": {p: {"both_decided": b, "equal": e, "rate": (e / b if b else None)}
                      for p, (b, e) in pairs.items()},
        "margin_bins": MARGIN_EDGES[1:-1], "margins": margins,
        "disagreements": [], "versions": versions(),
        "classes": {m: H.method_class(m) for m in methods},
        "findings": findings(methods, relations, verdicts),
        "rejected_lines": {k: rejected[k] for k in REJECT_KINDS if rejected[k]},
        "speed": {"cases_per_second": {m: (cases_n / t if t > 0 else None) for m, t in speed.items()},
                  "seconds": dict(speed), "wall_seconds": wall_seconds},
    }
    if write:
        cdir = os.path.join(out, "cases")
        for sig in sorted(real):
            ids, cause = [], None
            for x in examples.get(sig, [])[:SHRINK]:
                P, N, M = (from_hex(x["inputs"][k]) for k in ("points", "normals", "mu"))
                if cause is None:  # a peer's disagreement: why, from its first example (closure/testing/causes.py)
                    cause = H.peer_cause(x["method"], P, N, M, x["verdict"], x["truth"])
                Ps, Ns, Ms = shrink(x["method"], P, N, M, x["truth"], x["verdict"], plugins=plugins)
                cid, _ = write_case(cdir, Ps, Ns, Ms, methods, signature=sig, original=x["inputs"],
                                    generator={"family": x["family"], "seed": x["seed"], "index": x["index"]},
                                    plugins=plugins)
                if cid not in ids:
                    ids.append(cid)
            summary["disagreements"].append({"signature": sig, "count": real[sig], "cases": ids,
                                             "class": H.method_class(sig_method(sig)),
                                             **({"cause": cause} if cause else {})})
        from closure.testing.report import markdown, plots

        summary["plots"] = plots(summary, out)
        write_atomic(os.path.join(out, "summary.json"), json.dumps(summary, indent=1, sort_keys=True))
        write_atomic(os.path.join(out, "summary.md"), markdown(summary))
    else:
        summary["disagreements"] = [{"signature": s, "count": real[s], "class": H.method_class(sig_method(s))}
                                    for s in sorted(real)]
    return summary


def findings(methods, relations, verdicts):
    """Real disagreements per class of method (`closure.testing.harness.CLASSES`), and "no_truth": cases
    where the certified check gave no certified verdict (a finding against the certified methods)."""
    out = {c: 0 for c in H.CLASSES}
    for m in methods:
        out[H.method_class(m)] += relations.get(m, {}).get("real", 0)
    out["no_truth"] = sum(c for fam in verdicts.get("truth", {}).values() for v, c in fam.items()
                          if v not in DECIDED)
    return out


#: --fail-on names: classes, and "real" for every method that claims to be right
FAIL_ON = {"never": (), "certified": ("certified",), "oracle": ("oracle",), "plugin": ("plugin",),
           "baseline": ("baseline",), "peer": ("peer",), "real": ("certified", "oracle", "plugin"),
           "any": H.CLASSES}


def failing(summary, fail_on):
    """{class: count} of the findings that `fail_on` (names of FAIL_ON) makes a failure; no-truth
    cases count against the certified methods."""
    classes = {c for name in fail_on for c in FAIL_ON[name]}
    f = summary["findings"]
    out = {c: f.get(c, 0) + (f.get("no_truth", 0) if c == "certified" else 0) for c in H.CLASSES if c in classes}
    return {c: k for c, k in out.items() if k}
