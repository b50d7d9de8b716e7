"""Fuzzing campaigns: seeded shards, an append-only log, resume, summary, case files.

A campaign is ``n`` cases spread over families; family f's cases are
split into shards ``(f, seed, shard)`` of ``shard_size`` consecutive indices.
Each shard runs every method (`closure.testing.harness`) and appends one JSON line
to ``OUT/log.jsonl``, flushed and fsynced, so a campaign killed at any
moment (``kill -9`` included) loses at most the shards in flight; ``resume``
sets a torn last line aside, skips the shards already logged and runs the
rest. Ctrl-C stops a campaign within seconds (`Interrupted`). The summary
is computed from the log alone, in shard order, so a resumed campaign ends
with exactly the summary of an uninterrupted one (timings, kept apart under
``"speed"``, excepted). Findings are counted per class of method
(`closure.testing.harness.method_class`) for the report and ``--fail-on``.

A campaign folder is data (see the section "the campaign folder" below):
reading it imports nothing, every file is read with a bound, and a log line
counts only if it carries the campaign's id and the exact shape
`run_shard` writes.

Real disagreements are counted per signature (method, truth, answer,
family); the first ``KEEP`` examples of each, in shard order, are shrunk
(`shrink`) and written as case files under ``OUT/cases/``, named by their
id (a hash of the inputs), so repeats of one small case are one file.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import math
import os
import platform
import signal
import stat
import sys
import tempfile
import threading
import time
from collections import Counter

import numpy as np

from closure.testing import harness as H
from closure.testing.generators import FAMILIES, cases

__all__ = ["plan", "run_shard", "campaign", "summarize", "shrink", "write_case", "read_params", "findings",
           "failing", "Interrupted", "DEFAULT_N", "FAIL_ON"]

#: examples of each disagreement signature kept in a shard line and in the summary
KEEP = 3
#: of those, how many are shrunk into case files (shrinking costs about a second a case)
SHRINK = 1
#: about a minute on the 2-core reference machine across all families and methods
DEFAULT_N = 900
#: signed bins of the margin histograms ("near zero" in decades)
MARGIN_EDGES = [-math.inf, -1e-1, -1e-2, -1e-3, -1e-4, -1e-6, -1e-9, 0.0, 1e-9, 1e-6, 1e-4, 1e-3, 1e-2, 1e-1,
                math.inf]
LOG, PARAMS = "log.jsonl", "campaign.json"


def _hex(a):
    return np.vectorize(float.hex, otypes=[object])(np.asarray(a, dtype=float)).tolist()


def _unhex(a):
    return np.vectorize(float.fromhex, otypes=[float])(np.asarray(a, dtype=object))


def plan(n, seed, families, shard_size):
    """Shard specs (dicts) of a campaign, in their canonical order."""
    per = [n // len(families) + (1 if i < n % len(families) else 0) for i in range(len(families))]
    specs = []
    for fam, count in zip(families, per):
        for s in range(0, count, shard_size):
            specs.append({"family": fam, "seed": seed, "shard": s // shard_size, "start": s,
                          "count": min(shard_size, count - s)})
    return specs


def _key(spec):
    return f"{spec['family']}/{spec['seed']}/{spec['shard']}"


def run_shard(spec, methods, threads=None, *, plugins=()):
    """Run one shard; returns its log line (a JSON-ready dict). Deterministic but for 'speed'.

    `plugins`: the plug-in names among `methods` that the caller allows to be imported (the
    campaign passes those given on its command line)."""
    if threads:
        try:
            import numba

            numba.set_num_threads(threads)
        except (ImportError, ValueError):
            pass
    if "socp-cvxpy" in methods:
        # the compiled cvxpy model carries state between solves (margins move by ~1e-13 with the order
        # of earlier problems), so each shard starts from a fresh one: answers independent of scheduling
        from oracles import socp

        socp._CVXPY_CACHE.clear()
    fam, dim = spec["family"], FAMILIES[spec["family"]].dim
    t0 = time.perf_counter()
    P, N, M = cases(fam, spec["seed"], spec["start"], spec["count"])
    timer = H.Timer()
    timer.add("generate", time.perf_counter() - t0)
    loaded = H.load_plugins(plugins)
    true, decided, answers = H.run_cases(fam, P, N, M, methods, timer, plugins=loaded)
    verdicts = {"truth": dict(Counter(true))}
    relations, margins, real_counts, examples = {}, {}, Counter(), {}
    for m in methods:
        verdicts[m] = dict(Counter(v for v, _ in answers[m]))
        rel = Counter()
        hist = [0] * (len(MARGIN_EDGES) - 1)
        for k, ((v, mg), t) in enumerate(zip(answers[m], true)):
            r = H.relation(m, v, t, dim)
            rel[r or "no-truth"] += 1
            if mg is not None and math.isfinite(mg):
                hist[int(np.searchsorted(MARGIN_EDGES, mg, side="right")) - 1] += 1
            if r == "real":
                sig = H.signature(m, t, v, fam)
                real_counts[sig] += 1
                ex = examples.setdefault(sig, [])
                if len(ex) < KEEP:
                    ex.append({"index": spec["start"] + k, "method": m, "truth": t, "verdict": v,
                               "inputs": {"points": _hex(P[k]), "normals": _hex(N[k]), "mu": _hex(M[k])}})
        relations[m] = dict(rel)
        margins[m] = hist
    names = ["truth"] + list(methods)
    cols = [true] + [[v for v, _ in answers[m]] for m in methods]
    pairs = {}
    for i in range(len(names)):
        for j in range(i + 1, len(names)):
            both = eq = 0
            binary = H.is_binary(names[i]) or H.is_binary(names[j])
            for a, b in zip(cols[i], cols[j]):
                if a in _DECIDED and b in _DECIDED:
                    both += 1
                    eq += (a == b) if not binary else ((a == "FORCE_CLOSURE") == (b == "FORCE_CLOSURE"))
            pairs[f"{names[i]}|{names[j]}"] = [both, eq]
    return {"key": _key(spec), "spec": spec, "dim": dim, "n": spec["count"], "filter_decided": decided,
            "verdicts": verdicts, "relations": relations, "margins": margins, "pairs": pairs,
            "real": dict(real_counts), "examples": examples, "speed": {k: round(v, 6) for k, v in timer.t.items()}}


_DECIDED = ("FORCE_CLOSURE", "EQUILIBRIUM", "NO_EQUILIBRIUM")
#: every answer a method or the truth can have in a log line
_ANSWERS = _DECIDED + ("UNKNOWN", H.ERROR, H.UNVERIFIED, H.LIMIT, "INVALID")


# ---- the campaign folder: settings, log -------------------------------------------------
#
# A campaign folder is data someone may send: reading it never imports anything (plug-in names in
# campaign.json must be given again with --method), every file is read with a size bound, and every
# log line is checked against the campaign's settings before it counts. campaign.json carries the
# campaign id (a hash of the settings) and every log line the same id, so a line of another campaign
# with the same shard key is recognised by content. Lines that fail (torn by a kill, valid JSON of the
# wrong shape, another campaign's, longer than MAX_LINE) never count: they are skipped and counted, and
# when the campaign runs again they are moved to OUT/log.rejected (nothing is deleted).

FORMAT, LEGACY = "closure-campaign/2", "closure-campaign/1"
SETTINGS = ("n", "seed", "families", "methods", "shard_size")
REJECTED = "log.rejected"
#: campaign.json is a few hundred bytes; a shard line a few kilobytes (examples of at most KEEP cases
#: per signature)
MAX_PARAMS_BYTES, MAX_LINE = 1 << 16, 1 << 22
#: a plan is held in memory: at most this many shards
MAX_SHARDS = 1_000_000
#: a shard's arrays are allocated whole (about 450 bytes a case per method): at most this many cases
MAX_SHARD_SIZE = 100_000
#: cases in a campaign (about 3 CPU-years at 100 cases per second)
MAX_N = 10 ** 10
REJECT_KINDS = ("torn", "not-json", "oversized", "wrong-shape", "other-campaign", "duplicate")
#: what closure writes in a campaign folder (and "cases/"): never through a symbolic link
OURS = (PARAMS, LOG, REJECTED, "summary.json", "summary.md", "agreement.png", "margins.png", "throughput.png")
_NOFOLLOW = getattr(os, "O_NOFOLLOW", 0)


def campaign_id(settings):
    """16 hex digits: the hash of a campaign's settings (n, seed, families, methods, shard_size)."""
    canon = json.dumps({k: settings[k] for k in SETTINGS}, sort_keys=True)
    return hashlib.sha256(canon.encode()).hexdigest()[:16]


def _params(n, seed, families, methods, shard_size):
    s = {"n": n, "seed": seed, "families": list(families), "methods": list(methods), "shard_size": shard_size}
    return {"format": FORMAT, "id": campaign_id(s), **s}


def _is_int(x, lo=None):
    return isinstance(x, int) and not isinstance(x, bool) and (lo is None or x >= lo)


def _check_settings(s, where):
    """FileError unless `s` holds valid settings (also bounds the plan's size)."""
    from closure.testing.case import FileError

    def bad(msg):
        raise FileError(f"{where}: {msg}")

    if not _is_int(s.get("n"), 1) or s["n"] > MAX_N:
        bad(f"n is {s.get('n')!r:.40}: a positive integer, at most {MAX_N:.0e}")
    if not _is_int(s.get("seed")) or abs(s["seed"]) > 2 ** 63:
        bad(f"seed is {s.get('seed')!r:.40}: an integer")
    if not _is_int(s.get("shard_size"), 1) or s["shard_size"] > MAX_SHARD_SIZE:
        # a shard is computed in memory at once: 10^9 cases would allocate tens of GiB
        bad(f"shard_size is {s.get('shard_size')!r:.40}: a positive integer, at most {MAX_SHARD_SIZE}")
    fams = s.get("families")
    if not (isinstance(fams, list) and fams and all(isinstance(f, str) and f in FAMILIES for f in fams)
            and len(set(fams)) == len(fams)):
        bad(f"families is {fams!r:.80}: distinct names among {', '.join(FAMILIES)}")
    ms = s.get("methods")
    if not (isinstance(ms, list) and ms and len(set(map(str, ms))) == len(ms)
            and all(isinstance(m, str) and (m in H.METHODS or H._PLUGIN_NAME.fullmatch(m)) for m in ms)):
        bad(f"methods is {ms!r:.80}: distinct names among {', '.join(H.METHODS)} or module:function")
    if s["n"] // s["shard_size"] + len(fams) > MAX_SHARDS:
        bad(f"n={s['n']} in shards of {s['shard_size']} is more than {MAX_SHARDS} shards: use a larger shard_size")


def read_params(out):
    """The checked settings of the campaign in folder `out` (with its id; a campaign.json of
    format closure-campaign/1, written before ids, gets the id of its settings)."""
    from closure.testing.case import FileError, parse_json, read_bytes

    path = os.path.join(out, PARAMS)
    data = parse_json(read_bytes(path, what="campaign settings", max_bytes=MAX_PARAMS_BYTES),
                      what="campaign settings", name=path)
    if not isinstance(data, dict) or data.get("format") not in (FORMAT, LEGACY):
        raise FileError(f"{path} is not the settings of a closure campaign (format {FORMAT!r})")
    _check_settings(data, path)
    cid = campaign_id(data)
    if data["format"] == FORMAT and data.get("id") != cid:
        raise FileError(f"{path}: id is {data.get('id')!r:.40} but the settings hash to {cid}: an edited file")
    return {**{k: data[k] for k in SETTINGS}, "format": data["format"], "id": cid}


def _write_atomic(path, data):
    """Write a whole file (str or bytes) or nothing: a fresh temporary file in the same folder
    (created with O_EXCL, so never through a link someone left there), fsynced, renamed over `path`
    (a rename replaces a link at `path` itself, never its target)."""
    folder = os.path.dirname(os.path.abspath(path))
    with _naming(path):
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=f".{os.path.basename(path)}.", suffix=".tmp")
        try:
            os.fchmod(fd, 0o644)
            with os.fdopen(fd, "wb") as fh:
                fh.write(data.encode("utf-8") if isinstance(data, str) else data)
                fh.flush()
                os.fsync(fh.fileno())
            os.replace(tmp, path)
        except BaseException:
            with contextlib.suppress(OSError):
                os.unlink(tmp)
            raise
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _check_folder(out):
    """FileError unless every name closure writes in `out` is absent or a regular file (cases/: a
    folder); a symbolic link there would make closure write or append wherever it points."""
    from closure.testing.case import FileError

    for name in OURS + ("cases",):
        p = os.path.join(out, name)
        try:
            mode = os.lstat(p).st_mode
        except FileNotFoundError:
            continue
        except OSError as exc:
            raise FileError(f"{p}: cannot read it ({exc.strerror or exc})") from None
        if stat.S_ISLNK(mode):
            raise FileError(f"{p} is a symbolic link: closure never follows links in a campaign folder "
                            "(it would write where the link points); remove it")
        if not (stat.S_ISDIR(mode) if name == "cases" else stat.S_ISREG(mode)):
            raise FileError(f"{p} is not a regular {'folder' if name == 'cases' else 'file'}: "
                            "not part of a closure campaign; remove it")


def _open_nofollow(path, flags, mode="rb"):
    """A file object for `path`, refusing a symbolic link (O_NOFOLLOW) and anything but a regular
    file (a FIFO is opened without blocking, then refused)."""
    from closure.testing.case import FileError

    fd = os.open(path, flags | _NOFOLLOW | os.O_NONBLOCK, 0o644)
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            raise FileError(f"{path} is not a regular file: not part of a closure campaign")
        os.set_blocking(fd, True)
        return os.fdopen(fd, mode) if "b" in mode else os.fdopen(fd, mode, encoding="utf-8")
    except BaseException:
        os.close(fd)
        raise


class _Aside:
    """Rejected log lines appended to log.rejected as they are found (streaming, bounded memory;
    opened on first use, never through a link)."""

    def __init__(self, path):
        self.path, self.fh, self.last = path, None, b"\n"

    def write(self, data):
        if self.path is None or not data:
            return
        with _naming(self.path):
            if self.fh is None:
                self.fh = _open_nofollow(self.path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, "ab")
            self.fh.write(data)
        self.last = data

    def end_line(self):
        if not self.last.endswith(b"\n"):
            self.write(b"\n")

    def close(self):
        if self.fh is not None:
            with _naming(self.path):
                self.fh.flush()
                os.fsync(self.fh.fileno())
                self.fh.close()
            self.fh = None


def _raw_lines(fh, aside):
    """(bytes of a line, or None if longer than MAX_LINE, whether it ended with a newline); an
    oversized line is copied to `aside` (an `_Aside`) chunk by chunk as it is skipped."""
    while True:
        raw = fh.readline(MAX_LINE + 1)
        if not raw:
            return
        if len(raw) > MAX_LINE:
            while raw:
                aside.write(raw)
                if raw.endswith(b"\n"):
                    break
                raw = fh.readline(1 << 20)
            aside.end_line()
            yield None, True
            continue
        yield raw, raw.endswith(b"\n")


def _counts(d, total, keys=None):
    """A dict of non-negative int counts summing to `total` (keys within `keys`)."""
    return (isinstance(d, dict) and all(isinstance(k, str) and _is_int(v, 0) for k, v in d.items())
            and (keys is None or set(d) <= set(keys)) and (total is None or sum(d.values()) == total))


def _hex_rows(x):
    from closure.testing.case import hexfloat

    try:
        a = np.array([[hexfloat(v, "x") for v in r] for r in x] if isinstance(x[0], list)
                     else [hexfloat(v, "x") for v in x], dtype=float)
    except Exception:  # any shape or value problem: not a line we wrote
        return None
    return a


def _shape_ok(line, spec, methods):
    """Whether a log line has exactly the content run_shard writes for `spec` and `methods`."""
    n = spec["count"]
    fam = spec["family"]
    dim = FAMILIES[fam].dim
    if line.get("spec") != spec or line.get("dim") != dim or line.get("n") != n:
        return False
    if not _is_int(line.get("filter_decided"), 0) or line["filter_decided"] > n:
        return False
    v = line.get("verdicts")
    if not (isinstance(v, dict) and set(v) == {"truth", *methods}
            and all(_counts(c, n, _ANSWERS) for c in v.values())):
        return False
    r = line.get("relations")
    if not (isinstance(r, dict) and set(r) == set(methods)
            and all(_counts(c, n, H.RELATIONS + ("no-truth",)) for c in r.values())):
        return False
    mg = line.get("margins")
    if not (isinstance(mg, dict) and set(mg) == set(methods)
            and all(isinstance(h, list) and len(h) == len(MARGIN_EDGES) - 1 and all(_is_int(x, 0) for x in h)
                    and sum(h) <= n for h in mg.values())):
        return False
    names = ["truth"] + list(methods)
    want = {f"{names[i]}|{names[j]}" for i in range(len(names)) for j in range(i + 1, len(names))}
    p = line.get("pairs")
    if not (isinstance(p, dict) and set(p) == want
            and all(isinstance(x, list) and len(x) == 2 and _is_int(x[0], 0) and _is_int(x[1], 0)
                    and x[1] <= x[0] <= n for x in p.values())):
        return False
    real = line.get("real")
    sigs = {H.signature(m, t, a, fam) for m in methods for t in _DECIDED for a in _ANSWERS}
    if not (_counts(real, None, sigs) and sum(real.values()) <= n * len(methods)):
        return False  # the signatures are those run_shard can write (they reach summary.md)
    ex = line.get("examples")
    if not (isinstance(ex, dict) and set(ex) <= set(real)):
        return False
    for lst in ex.values():
        if not (isinstance(lst, list) and len(lst) <= KEEP):
            return False
        for x in lst:
            if not (isinstance(x, dict) and _is_int(x.get("index"), spec["start"])
                    and x["index"] < spec["start"] + n and x.get("method") in methods
                    and x.get("truth") in _DECIDED and x.get("verdict") in _ANSWERS
                    and isinstance(x.get("inputs"), dict)):
                return False
            P, N, M = (_hex_rows(x["inputs"].get(k) or [None]) for k in ("points", "normals", "mu"))
            if P is None or N is None or M is None or P.shape != (3, dim) or N.shape != (3, dim) or M.shape != (3,):
                return False
    if not _consistent(line, methods, fam):
        return False
    sp = line.get("speed")
    return isinstance(sp, dict) and set(sp) <= {"generate", "truth", *methods} and all(isinstance(t, (int, float))
                                        and not isinstance(t, bool) and math.isfinite(t) for k, t in sp.items())


def _consistent(line, methods, fam):
    """Whether a line's counts agree with each other as run_shard's do (a line is not authenticated:
    this catches edits that leave one count behind, not a careful forgery)."""
    v, rel, real, ex = line["verdicts"], line["relations"], line["real"], line["examples"]
    truth = v["truth"]
    undecided = sum(c for a, c in truth.items() if a not in _DECIDED)
    for m in methods:
        if rel[m].get("no-truth", 0) != undecided:
            return False
        mine = {sig: c for sig, c in real.items() if _sig_method(sig) == m}
        if rel[m].get("real", 0) != sum(mine.values()):
            return False
        for a in _ANSWERS:  # real disagreements answering `a` are answers `a` of m
            if sum(c for sig, c in mine.items() if sig.endswith(f" -> {a} [{fam}]")) > v[m].get(a, 0):
                return False
        for t in _DECIDED:
            if sum(c for sig, c in mine.items() if sig.startswith(f"{m}: {t} -> ")) > truth.get(t, 0):
                return False
        # agreeing cases are at most the answers both gave (the forged move of "real" into "agree")
        if H.is_binary(m):
            most = min(v[m].get("FORCE_CLOSURE", 0), truth.get("FORCE_CLOSURE", 0)) + min(
                v[m].get("EQUILIBRIUM", 0) + v[m].get("NO_EQUILIBRIUM", 0),
                truth.get("EQUILIBRIUM", 0) + truth.get("NO_EQUILIBRIUM", 0))
        else:
            most = sum(min(v[m].get(a, 0), truth.get(a, 0)) for a in _DECIDED)
        if rel[m].get("agree", 0) > most:
            return False
        if line["pairs"][f"truth|{m}"][0] > min(sum(truth.get(a, 0) for a in _DECIDED),
                                                sum(v[m].get(a, 0) for a in _DECIDED)):
            return False
    for sig, c in real.items():
        lst = ex.get(sig, [])
        if c < 1 or len(lst) != min(KEEP, c):
            return False
        if any(H.signature(x["method"], x["truth"], x["verdict"], fam) != sig for x in lst):
            return False
    return True


_NOT_JSON = object()


def _read_log(path, params=None, aside=None):
    """(good lines, in file order; Counter of rejected lines by kind; whether any was set aside).
    Without `params`: only torn, oversized and duplicate lines are rejected. With `aside` (a path):
    rejected lines are appended there as they are found. Memory: the good lines only (a log of
    millions of rejected lines is streamed, never held)."""
    from closure.testing.case import FileError

    good, rejected, seen = [], Counter(), set()
    try:
        mode = os.lstat(path).st_mode
    except FileNotFoundError:
        return good, rejected, False
    if stat.S_ISLNK(mode):
        raise FileError(f"{path} is a symbolic link: closure never follows links in a campaign folder; remove it")
    if not stat.S_ISREG(mode):  # a device or a pipe would never end (and cannot take appends)
        raise FileError(f"{path} is not a regular file: not the log of a closure campaign")
    specs = methods = cid = None
    if params is not None:
        specs = {_key(s): s for s in plan(params["n"], params["seed"], params["families"], params["shard_size"])}
        methods, cid, legacy = params["methods"], params["id"], params.get("format") == LEGACY
    out = _Aside(aside)
    try:
        with _naming(path), _open_nofollow(path, os.O_RDONLY) as fh:
            for raw, complete in _raw_lines(fh, out):
                if raw is None:
                    rejected["oversized"] += 1
                    continue
                if not raw.strip():
                    continue
                try:
                    line = json.loads(raw)
                except (ValueError, RecursionError):  # cut by a kill (or not JSON at all): its shard runs again
                    line = _NOT_JSON
                kind = None
                if not complete:
                    kind = "torn"  # a line without its newline was never completely written
                elif line is _NOT_JSON:
                    kind = "not-json"
                elif params is not None:
                    if not isinstance(line, dict):
                        kind = "wrong-shape"
                    elif not (line["campaign"] == cid if "campaign" in line else legacy):
                        kind = "other-campaign"  # the id of another campaign (or none, in a campaign with ids)
                    elif not isinstance(line.get("key"), str) or line["key"] not in specs:
                        kind = "other-campaign" if legacy else "wrong-shape"
                    elif not _shape_ok(line, specs[line["key"]], methods):
                        kind = "wrong-shape"
                if kind is None and (not isinstance(line, dict) or not isinstance(line.get("key"), str)):
                    kind = "wrong-shape"
                if kind is None and line["key"] in seen:
                    # run_shard logs a shard once and a resume skips logged shards: a second line for one
                    # key is not ours (two lines that disagree cannot both be right), so it never counts
                    kind = "duplicate"
                if kind:
                    rejected[kind] += 1
                    out.write(raw)
                    out.end_line()
                else:
                    seen.add(line["key"])
                    good.append(line)
    finally:
        out.close()
    return good, rejected, out.path is not None and bool(rejected)


class _SigintDeferred:
    """While installed, SIGINT raises KeyboardInterrupt as usual, except inside `section()`,
    where it is held until the section ends: a log line is written whole or not at all."""

    def __init__(self):
        self.critical = self.pending = False
        self.old = None

    def __enter__(self):
        if threading.current_thread() is threading.main_thread() and \
                signal.getsignal(signal.SIGINT) is signal.default_int_handler:
            self.old = signal.signal(signal.SIGINT, self._handler)
        return self

    def __exit__(self, *exc):
        if self.old is not None:
            signal.signal(signal.SIGINT, self.old)

    def _handler(self, signum, frame):
        if self.critical:
            self.pending = True
        else:
            self._stop()

    def _stop(self):
        # from the first Ctrl-C on, further ones are ignored while the workers are stopped and the log
        # closed (a second one during that cleanup used to hang or print a traceback); restored at exit
        with contextlib.suppress(ValueError):
            signal.signal(signal.SIGINT, signal.SIG_IGN)
        raise KeyboardInterrupt

    @contextlib.contextmanager
    def section(self):
        self.critical = True
        try:
            yield
        finally:
            self.critical = False
            if self.pending:
                self.pending = False
                self._stop()


@contextlib.contextmanager
def _naming(path):
    """OSErrors inside name `path` (a failed write or fsync does not say which file it was)."""
    try:
        yield
    except OSError as exc:
        if exc.filename is None:
            raise OSError(exc.errno, exc.strerror or str(exc), path) from None
        raise


def _append(fh, line, guard=None):
    data = json.dumps(line, sort_keys=True) + "\n"
    with guard.section() if guard else contextlib.nullcontext():
        fh.write(data)
        fh.flush()
        os.fsync(fh.fileno())


class Interrupted(KeyboardInterrupt):
    """A campaign stopped by Ctrl-C: every finished shard is in the log; resume with --resume."""

    def __init__(self, out, done, total, plugins):
        super().__init__(f"campaign {out} interrupted after {done} of {total} cases")
        self.out, self.done, self.total, self.plugins = out, done, total, list(plugins)


def _prepare_folder(out, resume):
    """Settings already in `out` (None for a new campaign); refuses folders that are not ours."""
    from closure.testing.case import FileError

    if os.path.lexists(out) and not os.path.isdir(out):
        raise FileError(f"out {out!r} is a file, not a folder: give a new folder (or a campaign folder) for --out")
    if not os.path.isdir(out):
        if resume:
            raise FileError(f"out {out!r} holds no campaign to resume (no such folder)")
        return None
    _check_folder(out)
    if not os.path.lexists(os.path.join(out, PARAMS)):
        if resume:
            raise FileError(f"out {out!r} holds no campaign to resume (no {PARAMS})")
        if os.listdir(out):
            raise FileError(f"out {out!r} is a folder that is not a closure campaign (no {PARAMS}) and not empty: "
                            "nothing was touched; give a new or empty folder for --out")
        return None
    return read_params(out)


def campaign(out, *, n=DEFAULT_N, seed=0, families=None, methods=None, shard_size=25, jobs=1, resume=False,
             scheduler=None, progress=True):
    """Run (or resume) a campaign into directory `out`; returns the summary dict.

    Plug-ins (module:function) are imported only from `methods`, the
    caller's list: a resumed campaign that used one needs it there again.
    Ctrl-C stops it within seconds (workers ignore SIGINT and are
    terminated) and raises `Interrupted` (a KeyboardInterrupt).
    """
    from closure.testing.case import FileError
    from closure.errors import InvalidGrasp

    families = list(families or FAMILIES)
    given = list(methods or H.METHODS)
    for f in families:
        if f not in FAMILIES:
            raise InvalidGrasp(f"family {f!r}: choose from {', '.join(FAMILIES)}")
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise InvalidGrasp(f"n is {n!r}: give a positive integer")
    if not _is_int(shard_size, 1) or not _is_int(jobs, 1):
        raise InvalidGrasp("shard_size and jobs must be >= 1")
    for m in given:
        if not H.is_plugin(m):
            H.resolve(m)  # unknown names fail here, before any work
    old = _prepare_folder(out, resume)
    params = _params(n, seed, families, given, shard_size)
    if old is not None and resume:
        params = old  # --resume continues the campaign as it was started
        missing = [m for m in old["methods"] if H.is_plugin(m) and m not in given]
        if missing:
            raise FileError(f"the campaign in {out!r} used the plug-in {', '.join(missing)}: resume it with "
                            + " ".join(f"--method {m}" for m in missing)
                            + " (method names read from campaign.json are never imported)")
    elif old is not None and old["id"] != params["id"]:
        raise InvalidGrasp(f"out {out!r} holds a campaign with other settings (n={old['n']}, "
                           f"seed={old['seed']}, ...): continue it with --resume, or choose a new --out")
    _check_settings(params, "campaign settings")
    n, seed, families, methods, shard_size = (params[k] for k in SETTINGS)
    plugins = H.load_plugins(methods)  # only names the caller gave (checked above for a resume)
    ppath, lpath = os.path.join(out, PARAMS), os.path.join(out, LOG)
    os.makedirs(out, exist_ok=True)
    if old is None:
        _write_atomic(ppath, json.dumps(params, indent=1) + "\n")
    # rejected lines are appended to log.rejected as they are read; the log is then rewritten atomically
    lines, rejected, _ = _read_log(lpath, params, aside=os.path.join(out, REJECTED))
    if rejected:
        _write_atomic(lpath, "".join(json.dumps(ln, sort_keys=True) + "\n" for ln in lines))
        kinds = ", ".join(f"{rejected[k]} {k}" for k in REJECT_KINDS if rejected[k])
        print(f"closure fuzz: {sum(rejected.values())} log lines did not belong to this campaign or were "
              f"incomplete ({kinds}): not counted, moved to {os.path.join(out, REJECTED)}", file=sys.stderr)
    done = {line["key"] for line in lines}
    specs = [s for s in plan(n, seed, families, shard_size) if _key(s) not in done]
    cases_done = n - sum(s["count"] for s in specs)
    bar = None
    if progress:
        from tqdm import tqdm

        # disable=None: no bar unless standard error is a terminal (no bar text in logs or CI output)
        bar = tqdm(total=n, initial=cases_done, unit="case", dynamic_ncols=True, desc="closure fuzz",
                   disable=None)
    real_so_far = sum(sum(line["real"].values()) for line in lines)
    t_start = time.perf_counter()
    try:
        with _naming(lpath), _SigintDeferred() as guard, \
                _open_nofollow(lpath, os.O_WRONLY | os.O_APPEND | os.O_CREAT, "a") as fh:
            gen = _execute(specs, methods, jobs, scheduler, list(plugins))
            try:
                for line in gen:
                    _append(fh, {**line, "campaign": params["id"]}, guard)
                    cases_done += line["n"]
                    real_so_far += sum(line["real"].values())
                    if bar is not None:
                        bar.update(line["n"])
                        bar.set_postfix(disagreements=real_so_far)
            finally:
                gen.close()  # on Ctrl-C: cancels the queued shards and terminates the workers
    except KeyboardInterrupt:
        if bar is not None:
            bar.close()
        raise Interrupted(out, cases_done, n, list(plugins)) from None
    if bar is not None:
        bar.close()
    try:
        return summarize(out, wall_seconds=time.perf_counter() - t_start, plugins=plugins)
    except KeyboardInterrupt:  # while shrinking: the log is complete, a resume writes the summary
        raise Interrupted(out, cases_done, n, list(plugins)) from None


def _worker_init():
    # Ctrl-C in a terminal signals the whole process group: the workers leave it to the parent,
    # which cancels the queue and terminates them (no half-finished work, no tracebacks)
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _execute(specs, methods, jobs, scheduler, plugins=()):
    """Yield shard lines as they complete (in any order). Closing the generator early (Ctrl-C)
    cancels what is queued and stops the workers."""
    if not specs:
        return
    if scheduler is not None:
        try:
            from distributed import Client, as_completed
        except ImportError:
            from closure.errors import InvalidGrasp

            raise InvalidGrasp("--scheduler needs dask.distributed: pip install 'closure[dask]'") from None

        from closure.errors import InvalidGrasp

        try:
            client = scheduler if isinstance(scheduler, Client) else Client(scheduler)
        except (OSError, ValueError, TypeError) as exc:  # TimeoutError is an OSError
            raise InvalidGrasp(f"--scheduler {scheduler!r:.80}: cannot connect ({exc})") from None
        futures = []
        try:
            futures = client.map(run_shard, specs, methods=methods, plugins=plugins, pure=False)
            for fut in as_completed(futures):
                yield fut.result()
        finally:
            client.cancel(futures)
            if client is not scheduler:
                client.close()
        return
    if jobs == 1:
        for s in specs:
            yield run_shard(s, methods, plugins=plugins)
        return
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed

    ex = ProcessPoolExecutor(max_workers=jobs, mp_context=multiprocessing.get_context("spawn"),
                             initializer=_worker_init)
    finished = False
    futs = []
    try:
        threads = max(1, (os.cpu_count() or 1) // jobs)
        futs = [ex.submit(run_shard, s, methods, threads, plugins=plugins) for s in specs]
        for f in as_completed(futs):
            yield f.result()
        finished = True
    finally:
        if finished:
            ex.shutdown(wait=True)
        else:
            for f in futs:
                f.cancel()
            procs = list((getattr(ex, "_processes", None) or {}).values())
            ex.shutdown(wait=False, cancel_futures=True)
            for p in procs:
                p.terminate()
            for p in procs:
                p.join(5)
            # the executor's management thread notices the dead workers and ends; joined here so that
            # concurrent.futures' exit hook has nothing left to wait for
            t = getattr(ex, "_executor_manager_thread", None)
            if t is not None:
                t.join(5)


# ---- shrinking and case files --------------------------------------------------------

def _bits(x):
    if x == 0:
        return 0
    num, den = abs(float(x)).as_integer_ratio()
    return num.bit_length() + den.bit_length() + (1 if x < 0 else 0)


def _complexity(P, N, M):
    return sum(_bits(x) for x in np.concatenate([np.ravel(P), np.ravel(N), np.ravel(M)]))


def _candidates(P, N, M):
    """Simpler variants of a case, simplest first."""
    for simple in (0.0, 0.25, 0.5, 1.0):
        for i in range(3):
            if M[i] != simple:
                M2 = M.copy()
                M2[i] = simple
                yield P, N, M2
    if np.any(P[0] != 0):
        yield P - P[0], N, M
    for k in range(0, 9):
        g = 2.0 ** k
        yield np.round(P * g) / g, N, M
        scale = 2.0 ** np.ceil(np.log2(np.max(np.abs(N), axis=1, keepdims=True)))
        Nn = np.round(N / scale * g) / g
        if np.all(np.any(Nn != 0, axis=1)):
            yield P, Nn, M
        yield P, N, np.round(M * g) / g
    for A_idx in (0, 1):
        for i in range(3):
            for t in range(P.shape[1]):
                A = (P, N)[A_idx]
                if A[i, t] != 0:
                    B = A.copy()
                    B[i, t] = 0.0
                    if A_idx == 1 and not B[i].any():
                        continue
                    yield (B, N, M) if A_idx == 0 else (P, B, M)


#: cases simpler than this (bits of all their numbers) are kept as they are: the exact families
#: already build small dyadic cases, and each shrinking step costs an exact check
SMALL = 256


def shrink(method, P, N, M, true, verdict, *, budget=40, fn=None, plugins=None):
    """A simpler case with the same disagreement (method answers `verdict`, truth is `true`).

    Greedy: try the candidates of `_candidates` (simpler mu, a translation to
    the origin, coordinates rounded to coarser dyadic grids, zeroed
    coordinates), keep the first that shows the same disagreement, repeat;
    at most `budget` checks, so the result is deterministic.
    """
    from closure.api import check

    fn = fn or H.resolve(method, plugins)
    dim = P.shape[1]

    def same(p, q, m):
        try:
            t = check(p, q, m).verdict.name
        except Exception:  # invalid or beyond exactness: not the same disagreement
            return False
        if t != true:
            return False
        v = H.run_method(method, p, q, m, fn)[0]
        return v == verdict and H.relation(method, v, t, dim) == "real"

    P, N, M = (np.array(a, dtype=float) for a in (P, N, M))
    best = _complexity(P, N, M)
    if best <= SMALL:
        return P, N, M
    improved = True
    while improved and budget > 0:
        improved = False
        for cand in _candidates(P, N, M):
            c = _complexity(*cand)
            if c >= best:
                continue
            budget -= 1
            if same(*cand):
                (P, N, M), best, improved = (np.array(a, dtype=float) for a in cand), c, True
                break
            if budget <= 0:
                break
    return P, N, M


def versions():
    import importlib.metadata as md

    from closure import __version__
    out = {"closure": __version__, "python": platform.python_version()}
    for pkg in ("numpy", "scipy", "cvxpy", "clarabel", "numba"):
        try:
            out[pkg] = md.version(pkg)
        except md.PackageNotFoundError:
            out[pkg] = None
    out["qhull"] = "from scipy " + str(out["scipy"])
    return out


def write_case(directory, P, N, M, methods, *, generator, signature=None, original=None, note=None, plugins=None):
    """Run every method on one case and write its case file; returns (id, path). Plug-ins run
    from `plugins` ({name: callable}) only."""
    from closure.testing.case import FORMAT, case_id
    from closure.contact import as_grasp

    g = as_grasp(P, N, M)
    results = {}
    for m in methods:
        v, margin, raw = H.run_method(m, g.points, g.normals, g.mu, plugins=plugins)
        margin = margin if margin is not None and math.isfinite(margin) else None
        results[m] = {"verdict": v, "margin": margin, "raw": _jsonable(raw)}
    t = H.run_method("check", g.points, g.normals, g.mu)
    cid = case_id(g)
    data = {"format": FORMAT, "id": cid,
            "inputs": {"points": _hex(g.points), "normals": _hex(g.normals), "mu": _hex(g.mu)},
            "generator": generator, "signature": signature, "original_inputs": original, "note": note,
            "truth": t[0], "results": results, "versions": versions()}
    os.makedirs(directory, exist_ok=True)
    if os.path.islink(directory) or not os.path.isdir(directory):
        from closure.testing.case import FileError

        raise FileError(f"{directory} is a symbolic link or not a folder: closure never writes through links; "
                        "remove it")
    path = os.path.join(directory, f"{cid}.json")
    _write_atomic(path, json.dumps(data, indent=1))
    return cid, path


def _jsonable(x):
    # NaN and infinities become the strings "NaN", "Infinity": a case file is strict JSON (load_case
    # refuses those tokens)
    return json.loads(json.dumps(x, default=lambda o: o.item() if hasattr(o, "item") else str(o)),
                      parse_constant=str)


# ---- summary ----------------------------------------------------------------------------

def summarize(out, wall_seconds=None, write=True, plugins=None):
    """Aggregate the log of `out` (in shard order) into summary.json / summary.md, plots and cases.

    Only log lines that belong to the campaign count (see `_read_log`); the
    rejected ones are counted under "rejected_lines". Writing runs every
    method on the shrunk cases, so a campaign with plug-ins needs them in
    `plugins` ({name: callable}, `closure.testing.harness.load_plugins`); reading
    (`write=False`) runs nothing.
    """
    from closure.testing.case import FileError

    if write:
        _check_folder(out)
    params = read_params(out)
    lines, rejected, _ = _read_log(os.path.join(out, LOG), params)
    order = {_key(s): i for i, s in enumerate(plan(params["n"], params["seed"], params["families"],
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
        "agreement": {p: {"both_decided": b, "equal": e, "rate": (e / b if b else None)} for p, (b, e) in pairs.items()},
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
            ids = []
            for x in examples.get(sig, [])[:SHRINK]:
                P, N, M = (_unhex(x["inputs"][k]) for k in ("points", "normals", "mu"))
                Ps, Ns, Ms = shrink(x["method"], P, N, M, x["truth"], x["verdict"], plugins=plugins)
                cid, _ = write_case(cdir, Ps, Ns, Ms, methods, signature=sig, original=x["inputs"],
                                    generator={"family": x["family"], "seed": x["seed"], "index": x["index"]},
                                    plugins=plugins)
                if cid not in ids:
                    ids.append(cid)
            summary["disagreements"].append({"signature": sig, "count": real[sig], "cases": ids,
                                             "class": H.method_class(_sig_method(sig))})
        from closure.testing.report import markdown, plots

        summary["plots"] = plots(summary, out)
        _write_atomic(os.path.join(out, "summary.json"), json.dumps(summary, indent=1, sort_keys=True))
        _write_atomic(os.path.join(out, "summary.md"), markdown(summary))
    else:
        summary["disagreements"] = [{"signature": s, "count": real[s], "class": H.method_class(_sig_method(s))}
                                    for s in sorted(real)]
    return summary


def _sig_method(sig):
    return sig.split(": ", 1)[0]  # method names hold no ": " (a plug-in is module:function)


def findings(methods, relations, verdicts):
    """Real disagreements per class of method (`closure.testing.harness.CLASSES`), and "no_truth": cases
    where the certified check gave no certified verdict (a finding against the certified methods)."""
    out = {c: 0 for c in H.CLASSES}
    for m in methods:
        out[H.method_class(m)] += relations.get(m, {}).get("real", 0)
    out["no_truth"] = sum(c for fam in verdicts.get("truth", {}).values() for v, c in fam.items()
                          if v not in _DECIDED)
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
