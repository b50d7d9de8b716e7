"""`closure verify GRASPS CERTIFICATES`: an audit's certificates.jsonl re-checked against the grasps
file, line by line, by `closure.verify` alone (docs/design.md, section "Auditing").

Whoever trusts neither the planner nor closure's decision code can take the two files and this
command: a row is accepted only if `closure.verify` (integers and Fractions, importing nothing from
closure.core, closure.exact or closure.batch; tests/test_architecture.py checks that) accepts its
certificate for the grasp read from GRASPS, or if the grasp is not valid (`closure.contact.as_grasp`,
the validation verify itself runs, refuses it) and the line says INVALID without a certificate.
No verdict of check or check_batch is consulted.

Lines are ``{"row": R, "id": I, "verdict": V, "certificate": C}`` with R = 0, 1, ... in order, one
per row of GRASPS. A row fails when: the certificate is rejected; V is not the certificate's verdict;
its line is missing; a line repeats a row or comes out of order; I is not the grasps file's id of
row R; the grasp is INVALID but the line has a certificate (or the grasp is valid and the line has
none); the line is not such an object (not JSON, other keys, wrong types, nested deeper than
`MAX_DEPTH`, longer than `MAX_CERT_LINE`: such a line is skipped to the next newline, never read
whole); or R is beyond the grasps file's rows.

The certificates file is hostile input: every line is bounded before it is parsed, JSON nesting is
measured by a linear scan before `json.loads`, and nothing read is imported or executed. The grasps
file is read with the audit's readers, chunk by chunk. Lines are checked in batches by `jobs`
worker processes (spawned; they ignore SIGINT, and Ctrl-C in the parent cancels the queue and
terminates them); failures are reported in file order whatever the number of jobs.
"""

from __future__ import annotations

import os
import re
import signal
from collections import deque

from closure.checker.format import MAX_TOTAL_DIGITS
from closure.errors import FileError, InvalidArgument
from closure.testing.interrupt import SigintDeferred, stop_pool

__all__ = ["verify_file", "Interrupted", "MAX_CERT_LINE", "MAX_DEPTH"]

#: the longest line a certificate within `closure.checker.format.BOUNDS` can need: at most
#: MAX_TOTAL_DIGITS digits, and per number (at least one digit each) a few bytes of quotes, slash,
#: comma and space; the row, id and verdict around it are small
MAX_CERT_LINE = 8 * MAX_TOTAL_DIGITS + (1 << 20)
#: the deepest JSON nesting of a line (a certificate nests about 5 levels)
MAX_DEPTH = 16
#: lines per batch sent to a worker, and bytes of lines per batch, at most
BATCH_LINES = 64
BATCH_BYTES = 16 << 20
VERDICTS = ("FORCE_CLOSURE", "EQUILIBRIUM", "NO_EQUILIBRIUM", "INVALID")
KEYS = {"row", "id", "verdict", "certificate"}
# the row of a line as the audit writes it, first: lets the parent place the line without parsing it
# (the worker parses it whole and checks that the row is the same)
_HEAD = re.compile(rb'[ \t]*\{[ \t]*"row"[ \t]*:[ \t]*(0|[1-9][0-9]{0,18})[ \t]*[,}]')


class Interrupted(KeyboardInterrupt):
    """Ctrl-C: the report of the lines checked so far."""

    def __init__(self, report):
        super().__init__(f"interrupted after {report['rows']} rows")
        self.report = report


class _Long(bytes):
    """The first bytes of a line longer than MAX_CERT_LINE (the rest was skipped)."""


def _lines(fh, max_line):
    ln = 0
    while True:
        line = fh.readline(max_line + 1)
        if not line:
            return
        ln += 1
        if len(line) > max_line:
            tail = line
            while tail and not tail.endswith(b"\n"):  # to the next newline, a block at a time
                tail = fh.readline(1 << 20)
            line = _Long(line[:200])
        yield ln, line


# ---- one line (in a worker) ------------------------------------------------------------------------

def _describe(x):
    s = repr(x)
    return s if len(s) <= 60 else s[:57] + "..."


def check_line(row, grasp, gid, ln, line):
    """Why line `ln` (bytes) fails as the line of `row`, or None if it is accepted. `grasp` is
    (points, normals, mu) as read from the grasps file, or None for a row that could not be read as
    numbers; `gid` is the grasps file's id of the row."""
    from closure.contact import as_grasp
    from closure.errors import InvalidGrasp
    from closure.testing.case import parse_json
    from closure.verify import verify

    try:
        obj = parse_json(line, what="line", name=str(ln), max_depth=MAX_DEPTH)
    except FileError as exc:
        return f"malformed line: {exc}"
    if not isinstance(obj, dict) or set(obj) != KEYS:
        what = f"keys {', '.join(sorted(map(str, obj)))[:80]}" if isinstance(obj, dict) else type(obj).__name__
        return f"malformed line: line {ln} holds {what}, not exactly row, id, verdict, certificate"
    if type(obj["row"]) is not int or obj["row"] != row:
        return f"malformed line: line {ln} names row {_describe(obj['row'])} twice or differently"
    i = obj["id"]
    if type(i) is not type(gid) or i != gid:
        return f"id mismatch: the line has id {_describe(i)}, the grasps file's row {row} has id {_describe(gid)}"
    verdict, cert = obj["verdict"], obj["certificate"]
    if verdict not in VERDICTS:
        return f"malformed line: verdict {_describe(verdict)} is none of {', '.join(VERDICTS)}"
    reason = "the grasps file could not read it as numbers" if grasp is None else None
    if grasp is not None:
        try:
            as_grasp(*grasp)
        except InvalidGrasp as exc:
            reason = str(exc)
    if reason is not None:
        if verdict == "INVALID" and cert is None:
            return None
        return (f"INVALID grasp with a certificate: row {row} is not a valid grasp ({reason[:200]}), "
                f"the line says {verdict}")
    if verdict == "INVALID" or cert is None:
        return f"no certificate: row {row} is a valid grasp, the line says {verdict} with certificate {_describe(cert)}"
    if not isinstance(cert, dict) or cert.get("verdict") != verdict:
        got = cert.get("verdict") if isinstance(cert, dict) else type(cert).__name__
        return f"verdict disagrees: the line says {verdict}, its certificate {_describe(got)}"
    try:
        ok = verify(*grasp, certificate=cert)
    except Exception as exc:  # pragma: no cover (verify gives False for any certificate; as_grasp passed)
        return f"certificate rejected: closure.verify raised {type(exc).__name__}"
    return None if ok is True else f"certificate rejected by closure.verify ({verdict})"


def check_batch_of_lines(items):
    """One batch: items are ("check", row, grasp, gid, ln, line) or ("fail", row, gid, ln, why)
    (decided by the parent). Returns the failures [(row, id, line number, why)] in order and how
    many rows were accepted."""
    out, accepted = [], 0
    for it in items:
        if it[0] == "fail":
            _, row, gid, ln, why = it
            out.append((row, gid, ln, why))
            continue
        _, row, grasp, gid, ln, line = it
        why = check_line(row, grasp, gid, ln, line)
        if why is None:
            accepted += 1
        else:
            out.append((row, gid, ln, why))
    return out, accepted


def _worker_init():
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent stops the workers


# ---- the grasps, row by row ------------------------------------------------------------------------

class _Rows:
    """The grasps file's rows in order: `get(r)` for r increasing, holding one chunk at a time."""

    def __init__(self, src):
        from closure.audit.readers import row_table

        self.chunks, self.row_table = src.chunks(), row_table
        self.start, self.n, self.table, self.ids, self.done = 0, 0, {}, None, False
        self.total = None  # rows in all, once the end is reached

    def get(self, r):
        """(grasp or None, id) of row r, or None if the file has no row r."""
        while r >= self.start + self.n:
            if self.done:
                return None
            try:
                ch, _ = next(self.chunks)
            except StopIteration:
                self.done, self.total = True, self.start + self.n
                return None
            self.start, self.n, self.table, self.ids = ch.start, ch.n, self.row_table(ch), ch.ids
        k = r - self.start
        return self.table.get(k), (r if self.ids is None else self.ids[k])

    def rest(self, r):
        """Rows r, r + 1, ... to the end: (row, id)."""
        while True:
            got = self.get(r)
            if got is None:
                return
            yield r, got[1]
            r += 1


# ---- the run ----------------------------------------------------------------------------------------

def _batches(src, fh, stats):
    """Batches of items (see check_batch_of_lines), in file order; stats gets "lines" and "rows"."""
    rows = _Rows(src)
    batch, size, expected = [], 0, 0
    for ln, line in _lines(fh, MAX_CERT_LINE):
        if not line.strip():
            continue
        stats["lines"] += 1
        m = _HEAD.match(line[:200])
        if m is None:
            r = None
            why = (f"malformed line: line {ln} is longer than {MAX_CERT_LINE} bytes" if isinstance(line, _Long)
                   else f"malformed line: line {ln} does not begin with {{\"row\": N, as certificates.jsonl lines do")
            batch.append(("fail", r, None, ln, why))
        else:
            r = int(m.group(1))
            if r < expected:
                batch.append(("fail", r, None, ln, f"duplicate or out-of-order row: line {ln} is for row {r}, "
                              f"after row {expected - 1}"))
            else:
                for missing, gid in _take(rows, expected, r):
                    batch.append(("fail", missing, gid, None, f"line missing: no line for row {missing}"))
                got = rows.get(r)
                if got is None:
                    batch.append(("fail", r, None, ln, f"row {r} is beyond the grasps file's "
                                  f"{rows.total} rows"))
                elif isinstance(line, _Long):
                    batch.append(("fail", r, got[1], ln, f"malformed line: line {ln} is longer than "
                                  f"{MAX_CERT_LINE} bytes (a certificate within the format's bounds is shorter)"))
                else:
                    batch.append(("check", r, got[0], got[1], ln, bytes(line)))
                    size += len(line)
                expected = max(expected, r + 1) if got is not None else expected
        if len(batch) >= BATCH_LINES or size >= BATCH_BYTES:
            yield batch
            batch, size = [], 0
    for missing, gid in rows.rest(expected):
        batch.append(("fail", missing, gid, None, f"line missing: no line for row {missing}"))
        if len(batch) >= 4096:
            yield batch
            batch = []
    if batch:
        yield batch
    stats["rows"] = rows.total if rows.total is not None else rows.start + rows.n


def _take(rows, a, b):
    """(row, id) of rows a .. b - 1 (those the file has)."""
    for r in range(a, b):
        got = rows.get(r)
        if got is None:
            return
        yield r, got[1]


def _run(batches, jobs):
    """Results of the batches in order: in this process (jobs 1) or in worker processes."""
    if jobs == 1:
        for b in batches:
            yield check_batch_of_lines(b)
        return
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    ex = ProcessPoolExecutor(max_workers=jobs, mp_context=multiprocessing.get_context("spawn"),
                             initializer=_worker_init)
    from concurrent.futures.process import BrokenProcessPool

    from closure.errors import ClosureError

    window, finished = deque(), False
    try:
        try:
            for b in batches:
                window.append(ex.submit(check_batch_of_lines, b))
                if len(window) >= 4 * jobs:  # a bounded queue: memory follows the batches in flight
                    yield window.popleft().result()
            while window:
                yield window.popleft().result()
        except BrokenProcessPool:  # killed from outside, or out of memory
            raise ClosureError("a worker process ended abruptly (killed, or out of memory?): run again, "
                               "or with --jobs 1") from None
        finished = True
    finally:
        stop_pool(ex, window, finished)


def verify_file(grasps, certificates, *, jobs=None, chunk=4096, on_failure=None) -> dict:
    """Check every line of `certificates` against the rows of `grasps` (module docstring).
    `on_failure(row, id, line, why)` is called for each failing row in file order (row None: a line
    whose row cannot be told). Returns {"rows", "lines", "checked", "accepted", "failed"}; Ctrl-C
    raises `Interrupted` with that report so far."""
    from closure.audit.readers import NO_CLAIMS, _regular, open_grasps

    if jobs is None:
        jobs = os.cpu_count() or 1
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise InvalidArgument(f"--jobs is {jobs!r}: give a positive integer")
    _regular(certificates, "certificates file")
    report = {"rows": 0, "lines": 0, "accepted": 0, "failed": 0}
    src = open_grasps(grasps, claimed=NO_CLAIMS, chunk=chunk)
    with src:
        try:
            fh = open(certificates, "rb")
        except OSError as exc:
            raise FileError(f"certificates file {certificates}: cannot read it ({exc.strerror or exc})") from None
        with fh:
            _first_line_is_text(fh, certificates)
            stats = {"lines": 0, "rows": None}
            # SigintDeferred: after the first Ctrl-C further ones are ignored while the workers stop
            try:
                with SigintDeferred():
                    for failures, accepted in _run(_batches(src, fh, stats), jobs):
                        report["accepted"] += accepted
                        for row, gid, ln, why in failures:
                            report["failed"] += 1
                            if on_failure is not None:
                                on_failure(row, gid, ln, why)
            except KeyboardInterrupt:
                report["lines"], report["rows"] = stats["lines"], report["accepted"] + report["failed"]
                raise Interrupted(report) from None
    report["lines"], report["rows"] = stats["lines"], stats["rows"]
    return report


def _first_line_is_text(fh, path):
    head = fh.read(4096)
    fh.seek(0)
    first = head.split(b"\n", 1)[0]
    try:
        first.decode("utf-8")
    except UnicodeDecodeError as exc:
        if exc.reason != "unexpected end of data" or len(first) < 4096:
            raise FileError(f"certificates file {path}: line 1 is not UTF-8 text: not a certificates.jsonl "
                            "(binary data?)") from None
    if b"\0" in first:
        raise FileError(f"certificates file {path}: line 1 holds NUL bytes: not a certificates.jsonl")
