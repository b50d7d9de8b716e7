"""The `closure` command."""

from __future__ import annotations

import argparse
import contextlib
import errno
import json
import os
import shlex
import sys

from closure.api import METHODS, check_once
from closure.errors import ClosureError, ExactnessLimit

#: the names of closure.testing.fuzz.FAIL_ON (kept here so that `closure check` does not import the harness)
FAIL_ON = ("never", "certified", "oracle", "plugin", "baseline", "peer", "real", "any")

CONVENTION = """\
Input convention: a JSON object {"points": P, "normals": N, "mu": M} with
P and N lists of k rows (one per contact, k = 2 to 16) of 2 or 3 coordinates,
and M one friction coefficient or a list of k. Normals point INTO the
object: the direction the finger pushes; any nonzero length. Numbers are
JSON numbers or float.hex strings ("0x1.8p+1", with the 0x, denoting a float
exactly); other strings, "0.5" included, are refused: write decimals as JSON
numbers. closure decides exactly for the floats given, so write floats with
repr or float.hex to keep them exact. Grasp files are at most 1 MB.
"""


class _Fail(Exception):
    pass


#: a grasp file holds nine coordinates and three friction coefficients: a few hundred bytes
MAX_GRASP_BYTES = 1 << 20
#: integers above 2^53 are not all floats; closure decides for floats (float.hex strings are exact)
MAX_EXACT_INT = 2 ** 53


def _numbers(obj, where):
    """Lists of numbers as floats: JSON numbers as they are, float.hex strings exactly; anything
    else (other strings, booleans, null, objects, integers beyond 2^53) is a one-line error."""
    from closure.testing.case import hexfloat

    if isinstance(obj, list):
        return [_numbers(x, f"{where}[{i}]") for i, x in enumerate(obj)]
    if isinstance(obj, str):
        return hexfloat(obj, where)
    if isinstance(obj, bool) or obj is None or isinstance(obj, dict):
        raise _Fail(f"{where} is {json.dumps(obj)[:40]}: give a number or a float.hex string")
    if isinstance(obj, int) and abs(obj) > MAX_EXACT_INT:
        raise _Fail(f"{where} is an integer of {len(str(abs(obj)))} digits, beyond 2^53: it is not exactly "
                    "a float; write the float you mean (repr or float.hex)")
    return float(obj)


def _load(path: str) -> dict:
    from closure.testing.case import parse_json, read_bytes

    name = "standard input" if path == "-" else path
    data = parse_json(read_bytes(path, what="grasp file", max_bytes=MAX_GRASP_BYTES), what="grasp file",
                      name=name, constants=True)  # NaN and Infinity: rejected below, naming the contact
    if not isinstance(data, dict):
        raise _Fail(f"{name} holds a JSON {type(data).__name__}: expected an object with points, normals and mu")
    missing = [k for k in ("points", "normals", "mu") if k not in data]
    if missing:
        raise _Fail(f"{name} lacks {', '.join(missing)}: expected keys points, normals and mu")
    return {k: _numbers(data[k], k) for k in ("points", "normals", "mu")}


def _cmd_check(args) -> int:
    grasp = _load(args.file)
    result = check_once(grasp["points"], grasp["normals"], grasp["mu"], method=args.method)
    out = result.to_dict()
    out["input"] = grasp
    json.dump(out, sys.stdout, indent=None if args.compact else 2)
    sys.stdout.write("\n")
    return 0


def _cmd_bench(args) -> int:
    from closure.studies.bench import WORKLOADS, run, table

    if args.n < 1 or args.sample < 1:
        raise _Fail("--n and --sample must be >= 1")
    if args.scaling:
        from closure.studies import scaling

        if not 1e3 <= args.scaling_top <= 1e9:
            raise _Fail("--scaling-top must be between 1e3 and 1e9")
        res = scaling.run(top=args.scaling_top, seed=args.seed, campaign_n=0 if args.no_campaigns else 400)
        print(scaling.table(res))
        if args.json:
            with open(args.json, "w", encoding="utf-8") as fh:
                json.dump(res, fh, indent=1)
        return 0
    if args.audit:
        from closure.audit.bench import audit_bench, audit_table

        res = audit_bench(n=args.n, seed=args.seed)
        print(audit_table(res))
        if args.json:
            with open(args.json, "w", encoding="utf-8") as fh:
                json.dump(res, fh, indent=1)
        return 0
    wls = args.workloads or list(WORKLOADS)
    for w in wls:
        if w not in WORKLOADS:
            raise _Fail(f"workload {w!r}: choose from {', '.join(WORKLOADS)}")
    res = run(n=args.n, sample=args.sample, seed=args.seed, workloads=wls, oracles_too=not args.no_oracles,
              first_compile=not args.no_compile)
    print(table(res))
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump(res, fh, indent=1)
    return 0


def _cmd_paper(args) -> int:
    from closure.studies import reproduce as R

    if args.n < 1 or args.oracle_n < 0:
        raise _Fail("--n must be >= 1 and --oracle-n >= 0")
    names = [e[0] for e in R.EXPERIMENTS]
    for e in args.experiments or []:
        if e not in names:
            raise _Fail(f"experiment {e!r}: choose from {', '.join(names)}")
    if args.figures:  # before the run (minutes), not after it
        from closure.errors import import_extra

        import_extra("matplotlib", "closure paper --figures")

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
    from closure.studies.plot import grasp_figure, save

    grasp = _load(args.file)
    result = check_once(grasp["points"], grasp["normals"], grasp["mu"])
    out = args.output or (args.file.rsplit(".", 1)[0] + ".png" if args.file != "-" else "grasp.png")
    fig = grasp_figure(grasp["points"], grasp["normals"], grasp["mu"],
                       title=f"{result.verdict.name} (certified)" if result.certified else result.verdict.name)
    print(save(fig, out))
    return 0


def _paragraphs(text):
    import textwrap

    return "\n\n".join(textwrap.fill(p, 79, break_on_hyphens=False) for p in text.split("\n\n"))


def _prog():
    """How this command was started, for messages that give a command to run next."""
    if os.path.basename(sys.argv[0] or "") == "__main__.py":
        return f"{shlex.quote(sys.executable)} -m closure"
    return "closure"


def _have_trimesh() -> bool:
    try:
        import trimesh  # noqa: F401
    except ImportError:
        return False
    return True


def _families(args, families) -> list:
    """The families of a new campaign: --families, else every family less those whose optional
    library is missing (said on stderr). A resumed campaign keeps its own; one that needs the
    missing library stops before any work, naming the extra to install."""
    if args.resume:
        from closure.testing.fuzz import read_params

        try:
            old = read_params(args.out)["families"]
        except (OSError, ClosureError):
            old = []  # no readable campaign: campaign() says what is wrong
        if any(_is_mesh(f) for f in old) and not _have_trimesh():
            from closure.errors import MissingExtra

            raise MissingExtra("the campaign being resumed has the mesh family, which needs trimesh: "
                               "pip install 'closure[mesh]'")
        return args.families or list(families)
    if args.families or _have_trimesh():
        return args.families or list(families)
    print("closure fuzz: the mesh family needs trimesh, which is not installed (pip install "
          "'closure[mesh]'): this campaign leaves it out", file=sys.stderr)
    return [f for f in families if not _is_mesh(f)]


def _is_mesh(family) -> bool:
    """The families that sample trimesh's icosphere: mesh, and mesh-k<k> for other contact counts."""
    return family == "mesh" or family.startswith("mesh-k")


def _contacts(text):
    """--contacts 2,3,4: the contact counts of a campaign's default families."""
    try:
        ks = tuple(int(x) for x in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: give contact counts separated by commas, e.g. 2,3,4") from None
    if not ks or len(set(ks)) != len(ks):
        raise argparse.ArgumentTypeError(f"{text!r}: give distinct contact counts, e.g. 2,3,4")
    return ks


def _cmd_fuzz(args) -> int:
    from closure.testing import fuzz as F
    from closure.testing import harness as H
    from closure.testing.fuzz.files import LOG
    from closure.testing.generators import family_names

    if not args.out:
        raise _Fail("--out is empty: give the campaign's folder, e.g. --out closure-fuzz")
    if "never" in args.fail_on and len(set(args.fail_on)) > 1:
        raise _Fail(f"--fail-on {' '.join(args.fail_on)}: 'never' contradicts the other classes; give never "
                    "alone, or only the classes that should fail the run")
    names = family_names(args.contacts)
    if not names:
        raise _Fail(f"--contacts {','.join(map(str, args.contacts))}: no family has that many contacts")
    families = _families(args, names)
    methods = args.methods or list(H.DEFAULT_METHODS)
    if args.method:
        methods = methods + [m for m in args.method if m not in methods]
    try:
        s = F.campaign(args.out, n=F.DEFAULT_N if args.n is None else args.n, seed=args.seed, families=families,
                       methods=methods, shard_size=args.shard_size, jobs=args.jobs, resume=args.resume,
                       scheduler=args.scheduler, progress=not args.quiet)
    except F.Interrupted as stop:
        again = " ".join([_prog(), "fuzz", "--out", shlex.quote(args.out), "--resume"]
                         + [f"--method {shlex.quote(m)}" for m in stop.plugins])
        print(f"closure fuzz: interrupted after {stop.done} of {stop.total} cases; every finished shard is in "
              f"{os.path.join(args.out, LOG)}. Resume with: {again}", file=sys.stderr)
        return 130
    f = s["findings"]
    total = sum(d["count"] for d in s["disagreements"])
    k = f["no_truth"]
    no_truth = f" ({k} case{'s' if k != 1 else ''} without a certified verdict)" if k else ""
    print(f"closure fuzz: {s['cases']} cases; real disagreements: {f['certified']} certified{no_truth}, "
          f"{f['oracle']} oracle, {f['plugin']} plug-in; {f['baseline']} baseline and {f['peer']} peer convention "
          f"(documented behaviour); {total} in {len(s['disagreements'])} signatures; "
          f"report: {os.path.join(args.out, 'summary.md')}")
    bad = F.failing(s, args.fail_on)
    if bad:
        print("closure fuzz: failing (--fail-on " + " ".join(args.fail_on) + "): "
              + ", ".join(f"{k} {c}" for c, k in bad.items()) + " real disagreements", file=sys.stderr)
        return 1
    return 0


def _cmd_replay(args) -> int:
    from closure.testing.case import load_case, replay_report
    from closure.testing.harness import load_plugins

    plugins = load_plugins(args.method or [])
    changed_any = False
    for path in args.cases:
        case = load_case(path)
        rep = replay_report(case, plugins=plugins)
        for m, (was, now) in rep["changed"].items():
            changed_any = True
            print(f"CHANGED {case['id']} ({path}): {m}: {was} -> {now}")
        if not rep["changed"]:
            print(f"same    {case['id']} ({path}): {len(rep['same'])} methods")
        for m in rep["skipped"]:
            print(f"skipped {case['id']} ({path}): {m} is a plug-in: pass --method {m} to replay it "
                  "(a case file never makes closure import code)")
    return 1 if changed_any else 0


def _cmd_audit(args) -> int:
    from closure.audit import Interrupted, audit_file

    try:
        s = audit_file(args.grasps, args.out, claimed=args.claimed, threshold=args.claimed_threshold,
                       certificates=args.certificates, max_cases=args.max_cases, chunk=args.chunk,
                       progress=not args.quiet, figure=not args.no_figure)
    except Interrupted as stop:
        print(f"closure audit: interrupted after {stop.summary['rows']} rows; {args.out} holds exactly those "
              "(summary.json: complete false)", file=sys.stderr)
        return 130
    c, m = s["counts"], s["miscalled"]
    claims = ""
    if s["claims"]["rows_with_claim"]:
        claims = (f"; miscalled {m['all']['count']} (claimed FC but not: {m['false_force_closure']['count']}, "
                  f"of which EQUILIBRIUM: {m['equilibrium_claimed_force_closure']['count']}; claimed not FC but FC: "
                  f"{m['missed_force_closure']['count']}); {s['cases_written']} case files")
    print(f"closure audit: {s['rows']} grasps: {c['FORCE_CLOSURE']} FORCE_CLOSURE, {c['EQUILIBRIUM']} EQUILIBRIUM, "
          f"{c['NO_EQUILIBRIUM']} NO_EQUILIBRIUM, {c['INVALID']} INVALID{claims}; report: "
          f"{os.path.join(args.out, 'summary.md')}")
    if args.fail_on_miscall and m["all"]["count"]:
        return 1
    return 0


def _cmd_verify(args) -> int:
    from closure.audit.verify_file import Interrupted, verify_file

    out = None
    if args.out is not None:
        if not args.out:
            raise _Fail("--out is empty: give a file for the failures (jsonl)")
        from closure.testing.fuzz.files import open_nofollow

        try:
            out = open_nofollow(args.out, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, "w")
        except OSError as exc:
            raise _Fail(f"cannot write {args.out} ({exc.strerror or exc})") from None

    def failure(row, ident, line, why):
        where = f"row {row}" if row is not None else "row ?"
        print(f"FAIL {where} (id {json.dumps(ident) if ident is not None else '?'}): {why}")
        if out is not None:
            out.write(json.dumps({"row": row, "id": ident, "line": line, "why": why}, ensure_ascii=True) + "\n")

    try:
        rep = verify_file(args.grasps, args.certificates, jobs=args.jobs, on_failure=failure)
    except Interrupted as stop:
        print(f"closure verify: interrupted after {stop.report['rows']} rows ({stop.report['accepted']} accepted, "
              f"{stop.report['failed']} failing so far)", file=sys.stderr)
        return 130
    finally:
        if out is not None:
            out.close()
    ok = rep["failed"] == 0 and rep["accepted"] == rep["rows"]
    # failures are counted per line (a repeated or stray line fails without its row failing): say both
    print(f"closure verify: {rep['rows']} rows, {rep['lines']} certificate lines: {rep['accepted']} rows accepted, "
          f"{rep['failed']} failures (missing, rejected or stray lines)"
          + ("" if ok else f": {args.certificates} does not certify {args.grasps}"))
    return 0 if ok else 1


class _Parser(argparse.ArgumentParser):
    def _print_message(self, message, file=None):
        # argparse ignores a failed write (help into a full disk would exit 0): let main report it
        if message:
            (file or sys.stderr).write(message)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="closure",
        description="Certified three-finger force-closure checks in 2-D and 3-D.",
        epilog=CONVENTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    from closure import __version__
    # printed by main, not by argparse's version action, which ignores a failed write
    parser.add_argument("--version", action="store_true", help=f"print the version (closure {__version__}) and exit")
    parser.set_defaults(func=None)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    p = sub.add_parser(
        "check",
        help="decide one grasp and print the certified result as JSON",
        description="Decide one grasp (FORCE_CLOSURE, EQUILIBRIUM or NO_EQUILIBRIUM) "
        "and print the result with its certificate as JSON.",
        epilog=CONVENTION + "\nExit status: 0 decided, 2 bad input, 3 no exact answer (ExactnessLimit).\n",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("file", metavar="FILE", help="grasp JSON file, or - for standard input")
    p.add_argument("--method", choices=list(METHODS), default="exact",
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
    b.add_argument("--no-compile", action="store_true",
                   help="skip timing the first call from an empty numba cache (two fresh processes per dimension)")
    b.add_argument("--json", metavar="FILE", help="also write the numbers as JSON")
    b.add_argument("--audit", action="store_true",
                   help="instead: check_batch on N 3d-random rows in memory beside `closure audit` of the same rows "
                   "in an .npz (warm, and cold in a fresh process with its peak memory)")
    b.add_argument("--scaling", action="store_true",
                   help="instead: check_batch against N (chunked, with peak memory) and threads, a degenerate mix of "
                   "generator families with the share each stage decides, campaign cases/s against --jobs and dask")
    b.add_argument("--scaling-top", type=float, default=1e7, metavar="N",
                   help="--scaling: the largest N, a power of ten (default 1e7; up to 1e8)")
    b.add_argument("--no-campaigns", action="store_true", help="--scaling: skip the campaigns")
    b.set_defaults(func=_cmd_bench)
    q = sub.add_parser(
        "paper",
        help="reproduce the paper's Section IV examples (cube, cone) with intervals and oracle agreement",
        description="Sample contact triples on the paper's cube (side 3, 10 degrees) and cone (radius 1, slant "
        "sqrt(10), and the literal slant 10; 10 and 20 degrees), decide them, and report force-closure counts "
        "with 95% intervals beside the paper's published counts (284, 33, 217) and a two-sided test against "
        "each, verdict splits, configuration classes, CPU time per grasp and agreement with the "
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
        "campaign continues with --resume and ends with the same summary; Ctrl-C stops it within seconds "
        "(exit status 130) and prints the command that resumes it. Without arguments: about a minute "
        "across all families and methods.",
        epilog=_paragraphs("Real disagreements are reported per class of method: certified (check, batch-numpy: "
        "any is a bug), "
        "oracle (socp, socp-cvxpy, hull-inner, hull-outer, lp), plugin (module:function), baseline (paper, "
        "plain-float: documented to fail on degenerate grasps) and peer (graspit, dexnet: documented "
        "conventions). --fail-on makes some classes fail the run: 'real' is certified, oracle and plugin; "
        "cases without a certified verdict count as certified findings.\n\n"
        "Exit status: 0 done; 1 a class named by --fail-on has real disagreements; 2 bad input or a file "
        "that cannot be read or written; 130 interrupted.\n\n"
        "A campaign folder is data: --resume never imports the plug-ins named in it; give them again with "
        "--method. --out must be a new or empty folder, or a campaign folder."),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    z.add_argument("--n", type=int, default=None, help="cases in all (default: a one-minute campaign)")
    z.add_argument("--seed", type=int, default=0)
    z.add_argument("--families", nargs="*", metavar="NAME", help="generator families (default: all those of "
                   "the --contacts counts)")
    z.add_argument("--contacts", type=_contacts, default=(3,), metavar="K[,K...]",
                   help="contact counts of the default families, e.g. 2,3,4 (default 3: the paper's three-contact "
                   "families; 2, 4, 5 and 6 add families named ...-k2, ...-k4, ...)")
    z.add_argument("--methods", nargs="*", metavar="NAME",
                   help="methods (default: all built-in but the opt-in peer conventions of "
                        "oracles/conventions/); module:function adds a plug-in checker")
    z.add_argument("--method", action="append", metavar="MODULE:FUNCTION",
                   help="add one plug-in checker to the methods (repeatable)")
    z.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="worker processes (default: CPUs)")
    z.add_argument("--shard-size", type=int, default=25, help="cases per shard (default 25)")
    z.add_argument("--out", default="closure-fuzz", help="campaign directory (default ./closure-fuzz)")
    z.add_argument("--resume", action="store_true", help="continue the campaign in --out")
    z.add_argument("--scheduler", metavar="ADDRESS", help="run the shards on a dask.distributed cluster")
    z.add_argument("--quiet", action="store_true", help="no progress bar (there is none unless standard error "
                   "is a terminal)")
    z.add_argument("--fail-on", nargs="+", default=["never"], choices=list(FAIL_ON), metavar="CLASS",
                   help="exit 1 if a method of these classes has a real disagreement: never (default), certified, "
                   "oracle, plugin, baseline, peer, real (= certified oracle plugin), any")
    z.set_defaults(func=_cmd_fuzz)
    r = sub.add_parser(
        "replay",
        help="re-run the methods of case files; exit 1 if any verdict changed",
        description="Re-run every method recorded in each case file and print what changed; exit status 1 if "
        "any verdict changed, 0 if all are the same, 2 on bad input. A case file is data: plug-in methods "
        "recorded in it (module:function) are never imported from it; they are skipped and named unless "
        "given with --method.",
    )
    r.add_argument("cases", nargs="+", metavar="CASE", help="case files (closure-case/1 JSON)")
    r.add_argument("--method", action="append", metavar="MODULE:FUNCTION",
                   help="a plug-in checker recorded in the cases to run again (repeatable)")
    r.set_defaults(func=_cmd_replay)
    a = sub.add_parser(
        "audit",
        help="certified verdicts, a claimed x certified table and miscall case files for a file of grasps",
        description="Decide every grasp of GRASPS (.npz, .npy, .jsonl or .csv) with check_batch, compare the "
        "planner's claims with the certified verdicts, and write OUT/verdicts.npy, verdicts.jsonl, invalid.jsonl, "
        "summary.json, summary.md, confusion.png and case files of the miscalled grasps under OUT/cases/ "
        "(closure replay re-checks them).",
        epilog=_paragraphs("Formats: .npz members points (N, k, d), normals (N, k, d), mu (scalar, (N,) or "
        "(N, k)), optional claimed (N,) and ids (N,); .npy one structured array with those fields; .jsonl one "
        "object {\"points\", \"normals\", \"mu\"[, \"claimed\", \"id\"]} per line (rows of several k are "
        "decided group by group); .csv columns p0x, p0y[, p0z], ..., n0x, ..., mu or mu0 .. mu{k-1}, optional "
        "claimed and id. A claim is a bool, a verdict name or code, "
        "or a quality score with --claimed-threshold (score > T: claimed force closure). A row that is not a "
        "valid grasp is INVALID with its reason in invalid.jsonl; a file that is not what its name says is "
        "a one-line error.\n\n"
        "Exit status: 0 done; 1 --fail-on-miscall and some claim is wrong; 2 bad input or a file that cannot "
        "be read or written; 130 interrupted (the folder then holds exactly the rows audited)."),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    a.add_argument("grasps", metavar="GRASPS", help="file of grasps: .npz, .npy, .jsonl or .csv")
    a.add_argument("--out", required=True, metavar="DIR", help="folder for the report (made if missing)")
    a.add_argument("--claimed", metavar="FIELD", help="the claims' member, field, key or column (default: claimed, "
                   "if present)")
    a.add_argument("--claimed-threshold", type=float, metavar="T",
                   help="claims are quality scores: score > T means claimed force closure")
    a.add_argument("--certificates", action="store_true",
                   help="also write OUT/certificates.jsonl, one certificate per row (closure.verify accepts each)")
    a.add_argument("--max-cases", type=int, default=100, help="case files for miscalled grasps, at most (default 100)")
    a.add_argument("--fail-on-miscall", action="store_true", help="exit 1 if any claim is wrong")
    a.add_argument("--no-figure", action="store_true",
                   help="no confusion.png (it needs matplotlib and costs about half a second; e.g. in a planner's CI)")
    a.add_argument("--chunk", type=int, default=65536, help="rows per chunk: memory is bounded by it (default 65536)")
    a.add_argument("--quiet", action="store_true", help="no progress bar (there is none unless standard error is "
                   "a terminal)")
    a.set_defaults(func=_cmd_audit)
    v = sub.add_parser(
        "verify",
        help="re-check an audit's certificates.jsonl against its grasps file with closure.verify alone",
        description="Check every line of CERTIFICATES (the certificates.jsonl of `closure audit --certificates`) "
        "against the row of GRASPS it names, with closure.verify: the independent checker (integers and "
        "fractions only), which imports nothing from closure's decision code (closure.core, closure.exact, "
        "closure.batch; tests/test_architecture.py checks that). No verdict of check or check_batch is "
        "consulted, so someone who trusts neither the planner nor closure's decision code can check an audit "
        "from the two files. Prints each failing row and a one-line total.",
        epilog=_paragraphs("A row fails when its certificate is rejected, the line's verdict is not the "
        "certificate's, its line is missing, a line repeats a row or is out of order, the line's id is not the "
        "grasps file's, an INVALID grasp has a certificate (or a valid one has none), or the line is malformed "
        "(not JSON, other keys, nested too deep, longer than any certificate within the format's bounds: such a "
        "line is skipped unread). GRASPS is read as `closure audit` reads it (.npz, .npy, .jsonl, .csv), chunk "
        "by chunk; the certificates file is data: bounded, never imported or executed.\n\n"
        "Exit status: 0 every row accepted; 1 some row fails; 2 bad arguments, or a file that cannot be read "
        "or is not what its name says; 130 interrupted."),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    v.add_argument("grasps", metavar="GRASPS", help="the audited file of grasps: .npz, .npy, .jsonl or .csv")
    v.add_argument("certificates", metavar="CERTIFICATES", help="certificates.jsonl of `closure audit --certificates`")
    v.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="worker processes (default: CPUs)")
    v.add_argument("--out", metavar="FILE", help="also write the failures as jsonl {row, id, line, why}")
    v.set_defaults(func=_cmd_verify)
    return parser


def _silence_stdout():
    # what is still buffered for a closed pipe or a full disk cannot be written: send it nowhere,
    # so the interpreter does not report the same failure again at exit
    try:
        fd = os.open(os.devnull, os.O_WRONLY)
        os.dup2(fd, sys.stdout.fileno())
        os.close(fd)
    except (OSError, ValueError, AttributeError):
        pass


def _oserror(exc, where=None):
    where = where or exc.filename
    return f"cannot write or read {where}: {exc.strerror or exc}" if where else f"input/output error: {exc}"


def _flush_stdout():
    """Flush standard output here, not at exit, so a full disk or a closed pipe is reported
    like any error (None: flushed)."""
    try:
        sys.stdout.flush()
    except BrokenPipeError:
        _silence_stdout()
        return 0
    except OSError as exc:
        _silence_stdout()
        print(f"closure: error: {_oserror(exc, 'standard output')}", file=sys.stderr)
        return 2
    return None


def main(argv=None) -> int:
    """Exit status: 0 done, 1 a finding (replay: a verdict changed; fuzz: --fail-on; verify: a row
    fails), 2 bad input or
    an I/O error (one line on standard error, never a traceback), 3 no exact answer
    (ExactnessLimit, one line), 130 interrupted."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit:  # --help or a usage error: their output must reach its file too
        rc = _flush_stdout()
        if rc:
            return rc
        raise
    except OSError as exc:  # the help text itself could not be written
        _silence_stdout()
        print(f"closure: error: {_oserror(exc, 'standard output')}", file=sys.stderr)
        return 2
    if args.version:
        from closure import __version__
        args.func = lambda _: print(f"closure {__version__}") or 0
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        rc = args.func(args)
    except ExactnessLimit as exc:  # not bad input: closure found exact evidence for neither answer
        rc = 3
        print(f"closure: no exact answer: {exc}", file=sys.stderr)
    except (_Fail, ClosureError) as exc:  # bad input, bad options, a missing extra: one line
        rc = 2
        print(f"closure: error: {exc}", file=sys.stderr)
    except BrokenPipeError:
        _silence_stdout()
        return 0
    except OSError as exc:
        rc = 2
        if exc.filename is None and exc.errno in (errno.ENOSPC, errno.EIO):  # print() into a full stdout
            _silence_stdout()
            print(f"closure: error: {_oserror(exc, 'standard output')}", file=sys.stderr)
        else:
            print(f"closure: error: {_oserror(exc)}", file=sys.stderr)
    except KeyboardInterrupt:
        rc = 130
        print("closure: interrupted", file=sys.stderr)
    except MemoryError:
        rc = 2
        print("closure: error: out of memory: give smaller sizes (--n, --shard-size, --sample)", file=sys.stderr)
    if rc == 130 and argv is None:
        # the command is ending after a Ctrl-C: a second one during the exit (concurrent.futures'
        # exit hook, flushing) must not print a traceback or change the status
        import signal

        with contextlib.suppress(ValueError):
            signal.signal(signal.SIGINT, signal.SIG_IGN)
    flushed = _flush_stdout()
    return rc if flushed is None or rc else flushed


if __name__ == "__main__":
    sys.exit(main())
