"""The campaign log, ``OUT/log.jsonl``: one JSON line per shard, appended whole and fsynced.

A campaign folder is data someone may send: reading it never imports anything (plug-in names in
campaign.json must be given again with --method), every file is read with a size bound, and every
log line is checked against the campaign's settings before it counts. campaign.json carries the
campaign id (a hash of the settings) and every log line the same id, so a line of another campaign
with the same shard key is recognised by content. Lines that fail (torn by a kill, valid JSON of the
wrong shape, another campaign's, longer than MAX_LINE) never count: they are skipped and counted, and
when the campaign runs again they are moved to OUT/log.rejected (nothing is deleted).
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import stat
from collections import Counter

import numpy as np

from closure.testing import harness as H
from closure.testing.fuzz.files import naming, open_nofollow
from closure.testing.fuzz.settings import LEGACY, is_int, plan, shard_key
from closure.testing.fuzz.shard import ANSWERS, DECIDED, KEEP, MARGIN_EDGES, sig_method
from closure.testing.generators import FAMILIES

#: a shard line is a few kilobytes (examples of at most KEEP cases per signature)
MAX_LINE = 1 << 22
REJECT_KINDS = ("torn", "not-json", "oversized", "wrong-shape", "other-campaign", "duplicate")


class _Aside:
    """Rejected log lines appended to log.rejected as they are found (streaming, bounded memory;
    opened on first use, never through a link)."""

    def __init__(self, path):
        self.path, self.fh, self.last = path, None, b"\n"

    def write(self, data):
        if self.path is None or not data:
            return
        with naming(self.path):
            if self.fh is None:
                self.fh = open_nofollow(self.path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, "ab")
            self.fh.write(data)
        self.last = data

    def end_line(self):
        if not self.last.endswith(b"\n"):
            self.write(b"\n")

    def close(self):
        if self.fh is not None:
            with naming(self.path):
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
    return (isinstance(d, dict) and all(isinstance(k, str) and is_int(v, 0) for k, v in d.items())
            and (keys is None or set(d) <= set(keys)) and (total is None or sum(d.values()) == total))


def _hex_rows(x):
    from closure.testing.case import hexfloat

    try:
        a = np.array([[hexfloat(v, "x") for v in r] for r in x] if isinstance(x[0], list)
                     else [hexfloat(v, "x") for v in x], dtype=float)
    except Exception:  # any shape or value problem: not a line we wrote
        return None
    return a


def shape_ok(line, spec, methods):
    """Whether a log line has exactly the content run_shard writes for `spec` and `methods`."""
    n = spec["count"]
    fam = spec["family"]
    dim = FAMILIES[fam].dim
    if line.get("spec") != spec or line.get("dim") != dim or line.get("n") != n:
        return False
    if not is_int(line.get("filter_decided"), 0) or line["filter_decided"] > n:
        return False
    v = line.get("verdicts")
    if not (isinstance(v, dict) and set(v) == {"truth", *methods}
            and all(_counts(c, n, ANSWERS) for c in v.values())):
        return False
    r = line.get("relations")
    if not (isinstance(r, dict) and set(r) == set(methods)
            and all(_counts(c, n, H.RELATIONS + ("no-truth",)) for c in r.values())):
        return False
    mg = line.get("margins")
    if not (isinstance(mg, dict) and set(mg) == set(methods)
            and all(isinstance(h, list) and len(h) == len(MARGIN_EDGES) - 1 and all(is_int(x, 0) for x in h)
                    and sum(h) <= n for h in mg.values())):
        return False
    names = ["truth"] + list(methods)
    want = {f"{names[i]}|{names[j]}" for i in range(len(names)) for j in range(i + 1, len(names))}
    p = line.get("pairs")
    if not (isinstance(p, dict) and set(p) == want
            and all(isinstance(x, list) and len(x) == 2 and is_int(x[0], 0) and is_int(x[1], 0)
                    and x[1] <= x[0] <= n for x in p.values())):
        return False
    real = line.get("real")
    sigs = {H.signature(m, t, a, fam) for m in methods for t in DECIDED for a in ANSWERS}
    if not (_counts(real, None, sigs) and sum(real.values()) <= n * len(methods)):
        return False  # the signatures are those run_shard can write (they reach summary.md)
    ex = line.get("examples")
    if not (isinstance(ex, dict) and set(ex) <= set(real)):
        return False
    for lst in ex.values():
        if not (isinstance(lst, list) and len(lst) <= KEEP):
            return False
        for x in lst:
            if not (isinstance(x, dict) and is_int(x.get("index"), spec["start"])
                    and x["index"] < spec["start"] + n and x.get("method") in methods
                    and x.get("truth") in DECIDED and x.get("verdict") in ANSWERS
                    and isinstance(x.get("inputs"), dict)):
                return False
            P, N, M = (_hex_rows(x["inputs"].get(k) or [None]) for k in ("points", "normals", "mu"))
            k = FAMILIES[fam].contacts
            if P is None or N is None or M is None or P.shape != (k, dim) or N.shape != (k, dim) or M.shape != (k,):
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
    undecided = sum(c for a, c in truth.items() if a not in DECIDED)
    for m in methods:
        if rel[m].get("no-truth", 0) != undecided:
            return False
        mine = {sig: c for sig, c in real.items() if sig_method(sig) == m}
        if rel[m].get("real", 0) != sum(mine.values()):
            return False
        for a in ANSWERS:  # real disagreements answering `a` are answers `a` of m
            if sum(c for sig, c in mine.items() if sig.endswith(f" -> {a} [{fam}]")) > v[m].get(a, 0):
                return False
        for t in DECIDED:
            if sum(c for sig, c in mine.items() if sig.startswith(f"{m}: {t} -> ")) > truth.get(t, 0):
                return False
        # agreeing cases are at most the answers both gave (the forged move of "real" into "agree")
        if H.is_binary(m):
            most = min(v[m].get("FORCE_CLOSURE", 0), truth.get("FORCE_CLOSURE", 0)) + min(
                v[m].get("EQUILIBRIUM", 0) + v[m].get("NO_EQUILIBRIUM", 0),
                truth.get("EQUILIBRIUM", 0) + truth.get("NO_EQUILIBRIUM", 0))
        else:
            most = sum(min(v[m].get(a, 0), truth.get(a, 0)) for a in DECIDED)
        if rel[m].get("agree", 0) > most:
            return False
        if line["pairs"][f"truth|{m}"][0] > min(sum(truth.get(a, 0) for a in DECIDED),
                                                sum(v[m].get(a, 0) for a in DECIDED)):
            return False
    for sig, c in real.items():
        lst = ex.get(sig, [])
        if c < 1 or len(lst) != min(KEEP, c):
            return False
        if any(H.signature(x["method"], x["truth"], x["verdict"], fam) != sig for x in lst):
            return False
    return True


_NOT_JSON = object()


def read_log(path, params=None, aside=None):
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
        specs = {shard_key(s): s for s in plan(params["n"], params["seed"], params["families"], params["shard_size"])}
        methods, cid, legacy = params["methods"], params["id"], params.get("format") == LEGACY
    out = _Aside(aside)
    try:
        with naming(path), open_nofollow(path, os.O_RDONLY) as fh:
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
                    elif not shape_ok(line, specs[line["key"]], methods):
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


def append(fh, line, guard=None):
    data = json.dumps(line, sort_keys=True) + "\n"
    with guard.section() if guard else contextlib.nullcontext():
        fh.write(data)
        fh.flush()
        os.fsync(fh.fileno())
