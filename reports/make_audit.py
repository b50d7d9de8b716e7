"""Write reports/audit.md: one audit end to end, a miscalled grasp drawn, and the audit's throughput.

Run from the repository root (a few minutes on two cores; the 10^7-row measurement writes a 1.6 GB
file in a temporary folder):

    python examples/planner/make_example.py        # examples/planner/grasps.npz (committed)
    python reports/make_audit.py

Writes reports/audit.md, reports/audit.json and reports/figures/audit-*.png. Every count is exact
and seeded; only the times change from run to run.
"""

import contextlib
import io
import json
import os
import platform
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np

from closure.audit.bench import audit_bench, write_npz
from closure.audit.run import audit_file
from closure.audit.verify_file import verify_file
from closure.batch.driver import check_batch
from closure.cli import main as cli

ROOT = Path(__file__).resolve().parent.parent
EXAMPLE = ROOT / "examples" / "planner" / "grasps.npz"
FIG = ROOT / "reports" / "figures"
#: rows of 3d-random for the throughput with and without certificates
CERT_N = 100_000
#: rows for the rate and memory requirement (--no-figure: the rows' pipeline; see closure/audit/bench.py)
RATE_N = (1_000_000, 10_000_000)


def _quiet(f, *a, **k):
    with contextlib.redirect_stdout(io.StringIO()) as out, contextlib.redirect_stderr(io.StringIO()):
        rc = f(*a, **k)
    return rc, out.getvalue()


def _table(s):
    conf = s["confusion"]
    out = ["| claimed \\ certified | " + " | ".join(conf["certified"]) + " |",
           "|---|" + "---:|" * len(conf["certified"])]
    out += [f"| {name} | " + " | ".join(f"{x:,}" for x in row) + " |"
            for name, row in zip(conf["claimed"], conf["counts"])]
    return out


def _miscalls(s):
    m = s["miscalled"]
    return [f"- {m[k]['meaning']}: **{m[k]['count']}**" for k in
            ("false_force_closure", "equilibrium_claimed_force_closure", "missed_force_closure", "wrong_verdict")]


def draw_miscalled(tmp, s):
    """The first EQUILIBRIUM grasp the planner called force closure, drawn; its case file replayed."""
    from closure.api import check
    from closure.studies.plot import grasp_figure, save

    kind = "equilibrium_claimed_force_closure"
    row = s["miscalled"][kind]["rows"][0]
    gid = s["miscalled"][kind]["ids"][0]
    with np.load(EXAMPLE) as z:
        P, N, mu, score = z["points"][row], z["normals"][row], float(z["mu"][row]), float(z["score"][row])
    r = check(P, N, mu)
    fig = grasp_figure(P, N, mu, title=f"{gid}: the planner says force closure (epsilon {score:.2g}); "
                       f"certified {r.verdict.name}\n(mu = {mu:g}; normals inward, cones drawn as their generators)")
    path = save(fig, FIG / "audit-miscalled-grasp.png")
    return {"row": row, "id": gid, "mu": mu, "score": score, "verdict": r.verdict.name,
            "details": {k: r.details[k] for k in ("contacts", "cones") if k in r.details},
            "points": P.tolist(), "normals": N.tolist(), "figure": os.path.relpath(path, ROOT)}


def certificates_round_trip(tmp):
    """Audit the example with certificates, verify every line, then tamper one and verify again."""
    out = tmp / "certs"
    audit_file(str(EXAMPLE), str(out), certificates=True, progress=False, figure=False)
    ok = verify_file(str(EXAMPLE), str(out / "certificates.jsonl"), jobs=2)
    lines = (out / "certificates.jsonl").read_text().splitlines()
    k = next(i for i, ln in enumerate(lines) if '"FORCE_CLOSURE"' in ln)
    rec = json.loads(lines[k])
    f = rec["certificate"]["internal_force"]
    f[0][0] = f[0][0] + "1" if "/" not in f[0][0] else f[0][0].replace("/", "1/", 1)  # one digit more
    lines[k] = json.dumps(rec)
    bad = tmp / "tampered.jsonl"
    bad.write_text("\n".join(lines) + "\n")
    failures = []
    tampered = verify_file(str(EXAMPLE), str(bad), jobs=2, on_failure=lambda *a: failures.append(a))
    rc_ok, _ = _quiet(cli, ["verify", str(EXAMPLE), str(out / "certificates.jsonl"), "--jobs", "2"])
    rc_bad, text = _quiet(cli, ["verify", str(EXAMPLE), str(bad), "--jobs", "2"])
    return {"accepted": ok, "tampered": tampered, "tampered_row": k, "exit_ok": rc_ok, "exit_tampered": rc_bad,
            "tampered_output": [ln.replace(str(tmp), "audit-out").replace(str(ROOT) + os.sep, "")
                                for ln in text.splitlines() if ln.strip()][:3]}


def throughput(tmp):
    """On the example and on CERT_N 3d-random rows, in one run: check_batch, the audit without and with
    certificates (no figure), and the certificate paths' counts."""
    from closure.studies.bench import workload

    src = tmp / "random.npz"
    write_npz(str(src), CERT_N, seed=7)
    out = {}
    for name, path in (("planner example", EXAMPLE), (f"3d-random, {CERT_N:,} rows", src)):
        with np.load(path) as z:
            P, N, M = z["points"], z["normals"], z["mu"]
        audit_file(str(path), str(tmp / "warm"), progress=False, figure=False)  # one-time costs
        t = time.perf_counter()
        check_batch(P, N, M, on_invalid="code")
        t_cb = time.perf_counter() - t
        t = time.perf_counter()
        audit_file(str(path), str(tmp / "plain"), progress=False, figure=False, max_cases=0)
        t_plain = time.perf_counter() - t
        t = time.perf_counter()
        s = audit_file(str(path), str(tmp / "cert"), certificates=True, progress=False, figure=False, max_cases=0)
        t_cert = time.perf_counter() - t
        n = len(P)
        out[name] = {"rows": n, "check_batch_rows_per_second": n / t_cb, "audit_rows_per_second": n / t_plain,
                     "audit_with_certificates_rows_per_second": n / t_cert,
                     "certificates": s.get("certificates"), "counts": s["counts"]}
        for d in ("warm", "plain", "cert"):
            shutil.rmtree(tmp / d, ignore_errors=True)
    del workload
    return out


def main():
    FIG.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix="closure-audit-report-"))
    try:
        res = {"commands": ["python examples/planner/make_example.py", "python reports/make_audit.py"]}
        a = tmp / "bools"
        rc, line = _quiet(cli, ["audit", str(EXAMPLE), "--out", str(a), "--quiet"])
        res["bools"] = json.loads((a / "summary.json").read_text())
        shutil.copy(a / "confusion.png", FIG / "audit-planner-claims.png")
        res["replay_exit"], _ = _quiet(cli, ["replay", *sorted(str(p) for p in (a / "cases").glob("*.json"))])
        b = tmp / "scores"
        _quiet(cli, ["audit", str(EXAMPLE), "--out", str(b), "--claimed", "score", "--claimed-threshold", "0",
                     "--quiet"])
        res["scores"] = json.loads((b / "summary.json").read_text())
        shutil.copy(b / "confusion.png", FIG / "audit-planner-scores.png")
        res["audit_line"] = line.strip().replace(str(a), "audit-out")  # the folder the page's command names
        res["miscalled_grasp"] = draw_miscalled(tmp, res["bools"])
        res["certificates"] = certificates_round_trip(tmp)
        res["throughput"] = throughput(tmp)
        res["rate"] = [audit_bench(n, seed=0, repeat=3 if n <= 1_000_000 else 1, folder=str(tmp / f"b{n}"))
                       for n in RATE_N]
        for d in (tmp / f"b{n}" for n in RATE_N):
            shutil.rmtree(d, ignore_errors=True)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    for k in ("bools", "scores"):  # the per-row lists are in the audit's own summary.json; keep the counts here
        for m in res[k]["miscalled"].values():
            m["rows"], m["ids"] = m["rows"][:20], (m["ids"] or [])[:20]
        res[k]["cases"] = res[k]["cases"][:20]
    (ROOT / "reports" / "audit.json").write_text(json.dumps(res, indent=1) + "\n", encoding="utf-8")
    (ROOT / "reports" / "audit.md").write_text(markdown(res), encoding="utf-8")


def markdown(res):
    b, s, g, c = res["bools"], res["scores"], res["miscalled_grasp"], res["certificates"]
    mib = 1 << 20
    out = ["# Auditing a planner's grasps", "",
           "Commands (from the repository root; this page, reports/audit.json and the figures come from them):", "",
           *[f"    {cmd}" for cmd in res["commands"]], "",
           f"Machine: {os.cpu_count()}-core {platform.machine()} virtual machine, Python "
           f"{platform.python_version()}. Counts are exact and do not depend on the machine; rates do.", "",
           "## The planner's file", "",
           "examples/planner/grasps.npz is what a naive planner hands to an auditor: 2,000 three-finger grasps at "
           "the centroids of a coarse box mesh's and cylinder mesh's triangles (trimesh), inward normals, a friction "
           "coefficient per grasp (0.2 to 0.8), and the planner's own test: force closure when the origin is inside "
           "or on the convex hull of an inscribed 8-edge pyramid per contact, to within 1e-9, with that hull's "
           "epsilon quality as `score` (examples/planner/make_example.py says how each is made).", "",
           "## The planner's claims (`claimed`: bools)", "",
           "    closure audit examples/planner/grasps.npz --out audit-out", "",
           f"prints `{res['audit_line']}`.", "", *_table(b), "", *_miscalls(b), "",
           f"{b['cases_written']} case files under audit-out/cases/; `closure replay` on all of them exits "
           f"{res['replay_exit']} (every verdict reproduced).", "",
           "![claims](figures/audit-planner-claims.png)", "",
           "Triangle centroids are often exactly opposite each other across the box or the cylinder, which makes "
           "exact equilibria (two fingers squeezing along one line, the third unable to stop the rotation about "
           "it); the planner's on-hull rule calls every one of them force closure. Its inscribed pyramid, on the "
           "other hand, misses force closure near the cone's boundary.", "",
           "## The planner's quality score (`--claimed score --claimed-threshold 0`)", "",
           "    closure audit examples/planner/grasps.npz --out audit-scores --claimed score --claimed-threshold 0",
           "", *_table(s), "", *_miscalls(s), "",
           "![scores](figures/audit-planner-scores.png)", "",
           "With the strict threshold the planner's rounding decides: an exact equilibrium's epsilon is 0 in exact "
           "arithmetic, and qhull's rounding puts it a little above or below, so some of those equilibria still "
           "pass as force closure.", "",
           "## A miscalled grasp", "",
           f"Row {g['row']} (`{g['id']}`): the planner's epsilon {g['score']:.3g} and claim force closure; certified "
           f"**{g['verdict']}** (mu = {g['mu']:g}; contacts {g['details'].get('contacts')}, cones "
           f"{g['details'].get('cones')}).", "",
           f"![miscalled]({g['figure'].replace('reports/', '')})", "",
           "## Certificates, checked by someone else", "",
           "    closure audit examples/planner/grasps.npz --out audit-out --certificates",
           "    closure verify examples/planner/grasps.npz audit-out/certificates.jsonl", "",
           f"`closure verify` (closure.verify only, no decision code) accepts {c['accepted']['accepted']:,} of "
           f"{c['accepted']['rows']:,} rows (exit {c['exit_ok']}). With one digit added to one number of row "
           f"{c['tampered_row']}'s internal force it rejects that row (exit {c['exit_tampered']}): "
           f"`{c['tampered_output'][0] if c['tampered_output'] else ''}`.", "",
           "## Throughput", "",
           "In one run of the script, after one small audit has loaded the compiled kernels; audits without the "
           "figure (`--no-figure`; it is a fixed cost, below) and without case files (`--max-cases 0`: writing "
           "the example's 100 case files takes about a second):", "",
           "| rows | check_batch rows/s | audit rows/s | audit with certificates rows/s | certificates (fast / "
           "scalar path) |", "|---|---:|---:|---:|---|"]
    for name, t in res["throughput"].items():
        cp = t.get("certificates") or {}
        paths = " / ".join(f"{cp.get(k, 0):,}" for k in ("fast", "scalar")) if cp else "-"
        out.append(f"| {name} | {t['check_batch_rows_per_second']:.3g} | {t['audit_rows_per_second']:.3g} | "
                   f"{t['audit_with_certificates_rows_per_second']:.3g} | {paths} |")
    out += ["", "The audit's rate beside check_batch's on the same rows, from `closure bench --audit` "
            "(closure/audit/bench.py: check_batch timed in memory; the audit reads an .npz and writes every "
            "output; warm runs are the fastest of three; cold is a fresh process, with its peak memory):", ""]
    for r in res["rate"]:
        once = len(r["check_batch"]["runs_seconds"]) == 1
        out += [f"**{r['n']:,} rows** (.npz of {r['input_bytes'] / mib:,.0f} MiB" +
                ("; one run of each, so the machine's other load and the page cache move these by tens of "
                 "percent" if once else "") + "):", "",
                "| | seconds | rows/s | rate / check_batch's |", "|---|---:|---:|---:|",
                f"| check_batch | {r['check_batch']['seconds']:.3f} | {r['check_batch']['rows_per_second']:.3g} | 1 |"]
        for k, what in (("warm", "audit, --no-figure"), ("warm_with_figure", "audit, with confusion.png"),
                        ("cold", "audit, fresh process, --no-figure")):
            if k in r:
                x = r[k]
                out.append(f"| {what} | {x['seconds']:.3f} | {x['rows_per_second']:.3g} | {x['ratio']:.2f} |")
        if "cold" in r:
            x = r["cold"]
            out += ["", f"Peak resident memory of the fresh process: {x['peak_rss_bytes'] / mib:,.0f} MiB, of which "
                    f"{x['rss_before_bytes'] / mib:,.0f} MiB before the audit began (interpreter, numpy, numba, "
                    f"kernels): {x['peak_above_start_bytes'] / mib:,.0f} MiB above that for "
                    f"{r['input_bytes'] / mib:,.0f} MiB of input."]
        out += [""]
    return "\n".join(out) + "\n"


if __name__ == "__main__":
    import sys

    if sys.argv[1:] == ["--markdown-only"]:  # rewrite audit.md from audit.json (no measurement)
        (ROOT / "reports" / "audit.md").write_text(markdown(json.loads((ROOT / "reports" / "audit.json").read_text())),
                                                  encoding="utf-8")
    else:
        main()
