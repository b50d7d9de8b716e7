"""The `closure` command."""

from __future__ import annotations

import argparse
import json
import os
import sys

from .api import check
from .verdict import InvalidGrasp

CONVENTION = """\
Input convention: a JSON object {"points": P, "normals": N, "mu": M} with
P and N lists of three rows (one per contact) of 2 or 3 coordinates, and
M one friction coefficient or a list of three. Normals point INTO the
object: the direction the finger pushes; any nonzero length. Numbers are
JSON numbers or float.hex strings ("0x1.8p+1"); closure decides exactly for
the floats given, so write floats with repr or float.hex to keep them exact.
"""


class _Fail(Exception):
    pass


def _hexfloats(obj, where):
    if isinstance(obj, list):
        return [_hexfloats(x, f"{where}[{i}]") for i, x in enumerate(obj)]
    if isinstance(obj, str):
        try:
            return float.fromhex(obj)
        except ValueError:
            raise _Fail(f"{where} is the string {obj!r}: give a number or a float.hex string") from None
    return obj


def _load(path: str) -> dict:
    try:
        if path == "-":
            text = sys.stdin.read()
        else:
            with open(path, encoding="utf-8") as fh:
                text = fh.read()
    except OSError as exc:
        raise _Fail(f"cannot read {path}: {exc.strerror or exc}") from None
    except UnicodeDecodeError:
        raise _Fail(f"{path} is not UTF-8 text") from None
    if not text.strip():
        raise _Fail(f"{path} is empty: expected a JSON object with points, normals and mu")
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise _Fail(f"{path} is not valid JSON: {exc.msg} at line {exc.lineno} column {exc.colno}") from None
    if not isinstance(data, dict):
        raise _Fail(f"{path} holds a JSON {type(data).__name__}: expected an object with points, normals and mu")
    missing = [k for k in ("points", "normals", "mu") if k not in data]
    if missing:
        raise _Fail(f"{path} lacks {', '.join(missing)}: expected keys points, normals and mu")
    return {k: _hexfloats(data[k], k) for k in ("points", "normals", "mu")}


def _cmd_check(args) -> int:
    grasp = _load(args.file)
    result = check(grasp["points"], grasp["normals"], grasp["mu"], method=args.method)
    out = result.to_dict()
    out["input"] = grasp
    json.dump(out, sys.stdout, indent=None if args.compact else 2)
    sys.stdout.write("\n")
    return 0


def _cmd_bench(args) -> int:
    from .bench import WORKLOADS, run, table

    if args.n < 1 or args.sample < 1:
        raise _Fail("--n and --sample must be >= 1")
    wls = args.workloads or list(WORKLOADS)
    for w in wls:
        if w not in WORKLOADS:
            raise _Fail(f"workload {w!r}: choose from {', '.join(WORKLOADS)}")
    res = run(n=args.n, sample=args.sample, seed=args.seed, workloads=wls, oracles_too=not args.no_oracles)
    print(table(res))
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump(res, fh, indent=1)
    return 0


def _cmd_paper(args) -> int:
    from . import reproduce as R

    if args.n < 1 or args.oracle_n < 0:
        raise _Fail("--n must be >= 1 and --oracle-n >= 0")
    names = [e[0] for e in R.EXPERIMENTS]
    for e in args.experiments or []:
        if e not in names:
            raise _Fail(f"experiment {e!r}: choose from {', '.join(names)}")

    def progress(r):
        print(f"closure paper: {r['experiment']} {r['half_angle_degrees']} deg ({r['convention']}): "
              f"{r['force_closure']} force closure of {r['n']}", file=sys.stderr)

    res = R.run(n=args.n, seed=args.seed, oracle_n=args.oracle_n, experiments=args.experiments,
                progress=None if args.quiet else progress)
    if args.figures:
        res["figures"] = R.figures(res, args.figures)
    print(R.table(res))
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump(R.public(res), fh, indent=1)
    return 0


def _cmd_plot(args) -> int:
    from .plot import grasp_figure, save

    grasp = _load(args.file)
    result = check(grasp["points"], grasp["normals"], grasp["mu"])
    out = args.output or (args.file.rsplit(".", 1)[0] + ".png" if args.file != "-" else "grasp.png")
    fig = grasp_figure(grasp["points"], grasp["normals"], grasp["mu"],
                       title=f"{result.verdict.name} (certified)" if result.certified else result.verdict.name)
    print(save(fig, out))
    return 0


def _cmd_fuzz(args) -> int:
    from . import fuzz as F
    from . import harness as H
    from .generators import FAMILIES

    families = args.families or list(FAMILIES)
    methods = args.methods or list(H.METHODS)
    if args.method:
        methods = methods + [m for m in args.method if m not in methods]
    s = F.campaign(args.out, n=F.DEFAULT_N if args.n is None else args.n, seed=args.seed, families=families, methods=methods,
                   shard_size=args.shard_size, jobs=args.jobs, resume=args.resume, scheduler=args.scheduler,
                   progress=not args.quiet)
    real = sum(d["count"] for d in s["disagreements"])
    print(f"closure fuzz: {s['cases']} cases, {real} real disagreements in {len(s['disagreements'])} signatures; "
          f"report: {args.out}/summary.md")
    return 0


def _cmd_replay(args) -> int:
    from .case import load_case, replay

    changed_any = False
    for path in args.cases:
        case = load_case(path)
        changed = replay(case)
        if changed:
            changed_any = True
            for m, (was, now) in changed.items():
                print(f"CHANGED {case.get('id')} ({path}): {m}: {was} -> {now}")
        else:
            print(f"same    {case.get('id')} ({path}): {len(case.get('results', {}))} methods")
    return 1 if changed_any else 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="closure",
        description="Certified three-finger force-closure checks in 2-D and 3-D.",
        epilog=CONVENTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    p = sub.add_parser(
        "check",
        help="decide one grasp and print the certified result as JSON",
        description="Decide one grasp (FORCE_CLOSURE, EQUILIBRIUM or NO_EQUILIBRIUM) "
        "and print the result with its certificate as JSON.",
        epilog=CONVENTION + "\nExit status: 0 decided, 2 bad input.\n",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("file", metavar="FILE", help="grasp JSON file, or - for standard input")
    p.add_argument("--method", choices=["exact", "paper"], default="exact",
                   help="exact: certified (default); paper: the paper's literal procedure, uncertified")
    p.add_argument("--compact", action="store_true", help="print the JSON on one line")
    p.set_defaults(func=_cmd_check)
    b = sub.add_parser(
        "bench",
        help="grasps per second of every method on the same workloads, in one run",
        description="Run check_batch, a plain float version without error bounds, scalar closure.check, the "
        "paper's literal method and the oracles on the same seeded workloads (3d-random, 2d-random, cube, "
        "near-degenerate) and print grasps per second, ratios to check_batch, the share of rows the float "
        "filter decided, and how many answers differ from the certified ones.",
    )
    b.add_argument("--n", type=int, default=1_000_000, help="grasps per workload for the batch methods (default 1e6)")
    b.add_argument("--sample", type=int, default=200, help="grasps per workload for the slow methods (default 200)")
    b.add_argument("--seed", type=int, default=0)
    b.add_argument("--workloads", nargs="*", metavar="NAME", help="a subset of the workloads")
    b.add_argument("--no-oracles", action="store_true", help="skip the optimisation oracles")
    b.add_argument("--json", metavar="FILE", help="also write the numbers as JSON")
    b.set_defaults(func=_cmd_bench)
    q = sub.add_parser(
        "paper",
        help="reproduce the paper's Section IV examples (cube, cone) with intervals and oracle agreement",
        description="Sample contact triples on the paper's cube (side 3, 10 degrees) and cone (radius 1, slant "
        "sqrt(10), and the literal slant 10; 10 and 20 degrees), decide them, and report force-closure counts "
        "with 95%% intervals, verdict splits, configuration classes, CPU time per grasp and agreement with the "
        "SOCP and hull oracles. Sampling: uniform by area; the cone also with base or lateral surface at "
        "probability 1/2 each.",
    )
    q.add_argument("--n", type=int, default=10_000, help="triples per experiment (default 10000, as in the paper)")
    q.add_argument("--seed", type=int, default=0)
    q.add_argument("--oracle-n", type=int, default=1000,
                   help="triples of each experiment also run through the SOCP and hull oracles (default 1000)")
    q.add_argument("--experiments", nargs="*", metavar="NAME", help="cube, cone, cone-slant-10 (default: all)")
    q.add_argument("--figures", metavar="DIR", help="write PNG figures of the force-closure grasps per class")
    q.add_argument("--json", metavar="FILE", help="also write the results as JSON")
    q.add_argument("--quiet", action="store_true", help="no progress lines on standard error")
    q.set_defaults(func=_cmd_paper)
    g = sub.add_parser(
        "plot",
        help="draw one grasp from a JSON file as a PNG",
        description="Draw a grasp (the JSON of `closure check`): in 2-D with its double-side friction cones and "
        "the region where the lines of action can meet, in 3-D with normals, cones and the contact triangle.",
        epilog=CONVENTION, formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    g.add_argument("file", metavar="FILE", help="grasp JSON file, or - for standard input")
    g.add_argument("-o", "--output", metavar="PNG", help="output file (default: FILE with .png)")
    g.set_defaults(func=_cmd_plot)
    z = sub.add_parser(
        "fuzz",
        help="differential-testing campaign: every method on random and degenerate cases",
        description="Run every method on seeded random and degenerate cases, classify each answer against the "
        "certified verdict (agree, unknown, expected, real), shrink real disagreements into case files, and "
        "write OUT/summary.md, summary.json and plots. The log OUT/log.jsonl is appended per shard: a killed "
        "campaign continues with --resume and ends with the same summary. Without arguments: about a minute "
        "across all families and methods.",
    )
    z.add_argument("--n", type=int, default=None, help="cases in all (default: a one-minute campaign)")
    z.add_argument("--seed", type=int, default=0)
    z.add_argument("--families", nargs="*", metavar="NAME", help="generator families (default: all)")
    z.add_argument("--methods", nargs="*", metavar="NAME",
                   help="methods (default: all built-in); module:function adds a plug-in checker")
    z.add_argument("--method", action="append", metavar="MODULE:FUNCTION",
                   help="add one plug-in checker to the methods (repeatable)")
    z.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="worker processes (default: CPUs)")
    z.add_argument("--shard-size", type=int, default=25, help="cases per shard (default 25)")
    z.add_argument("--out", default="closure-fuzz", help="campaign directory (default ./closure-fuzz)")
    z.add_argument("--resume", action="store_true", help="continue the campaign in --out")
    z.add_argument("--scheduler", metavar="ADDRESS", help="run the shards on a dask.distributed cluster")
    z.add_argument("--quiet", action="store_true", help="no progress bar")
    z.set_defaults(func=_cmd_fuzz)
    r = sub.add_parser(
        "replay",
        help="re-run the methods of case files; exit 1 if any verdict changed",
        description="Re-run every method recorded in each case file and print what changed; exit status 1 if "
        "any verdict changed, 0 if all are the same, 2 on bad input.",
    )
    r.add_argument("cases", nargs="+", metavar="CASE", help="case files (closure-case/1 JSON)")
    r.set_defaults(func=_cmd_replay)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return args.func(args)
    except (_Fail, InvalidGrasp) as exc:
        print(f"closure: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        return 0


if __name__ == "__main__":
    sys.exit(main())
