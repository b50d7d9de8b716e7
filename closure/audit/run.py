"""Running an audit: verdicts per chunk, the report, and the output folder (docs/design.md,
section "Auditing").

Each chunk goes through `closure.check_batch(..., on_invalid="code", return_filter=True)`; a row it
marks INVALID gets its reason from `closure.check` (the InvalidGrasp message). A group of rows whose
shape check_batch does not take is decided row by row with `closure.check`, so the audit accepts
whatever `closure.check` accepts. Certificates (``certificates=True``) come from the float path
(`closure.batch.float_certificate`, with the batch verdicts) where it proves them, and from
``closure.check(row).certificate`` for the rest, checked to carry the batch verdict.
"""

from __future__ import annotations

import contextlib
import json
import os
from dataclasses import dataclass

import numpy as np

from closure.audit.cases import CaseWriter
from closure.audit.claims import NONE, check_threshold, claims_array
from closure.audit.readers import Chunk, open_grasps
from closure.audit.summary import Tally, markdown, miscall_masks, plot
from closure.errors import InvalidArgument, InvalidGrasp
from closure.testing.interrupt import SigintDeferred

__all__ = ["AuditReport", "audit", "audit_file", "decide_chunk", "Interrupted"]

INVALID = -2
NAMES = {2: "FORCE_CLOSURE", 1: "EQUILIBRIUM", 0: "NO_EQUILIBRIUM", INVALID: "INVALID"}
#: what audit_file writes in its folder (and cases/)
OUTPUTS = ("verdicts.npy", "verdicts.jsonl", "invalid.jsonl", "certificates.jsonl", "summary.json", "summary.md",
           "confusion.png")


def _mu_row(M, j):
    return M if np.ndim(M) == 0 else M[j]


def _reason(P, Nn, M):
    from closure.api import check

    try:
        check(P, Nn, M)
    except InvalidGrasp as exc:
        return str(exc)
    return "not a valid grasp"  # pragma: no cover (check_batch and check refuse the same rows)


def _mu_rows(M, n):
    """mu of a group as (n, 3) (it may be a scalar, (n,) or (n, 3))."""
    M = np.asarray(M)
    if M.ndim == 0:
        return np.broadcast_to(M, (n, 3))
    return np.broadcast_to(M[:, None], (n, 3)) if M.ndim == 1 else M


def _fast_certificates(P, Nn, M, codes):
    """Certificates of the valid rows of one group from `closure.batch.float_certificate` (None where it
    declines), or all None where the group's arrays are not (m, 3, d) numbers."""
    from closure.batch.float_certificate import certificates as float_certificates

    valid = np.flatnonzero(codes != INVALID)
    out = [None] * len(codes)
    try:
        P, Nn = np.asarray(P), np.asarray(Nn)
        if P.ndim != 3 or P.shape[1] != 3 or P.shape[2] not in (2, 3) or P.shape != Nn.shape:
            return out
        # valid rows hold float64 values exactly (check_batch marks any other row INVALID)
        got = float_certificates(P[valid].astype(np.float64), Nn[valid].astype(np.float64),
                                 _mu_rows(M, len(codes))[valid].astype(np.float64), codes[valid])
    except (TypeError, ValueError):  # pragma: no cover (arrays check_batch took are numbers)
        return out
    for j, c in zip(valid.tolist(), got):
        out[j] = c
    return out


def decide_chunk(chunk: Chunk, *, certificates=False, kernel="auto", counts=None):
    """(verdicts int8 (n,), filter-decided bool (n,), {local row: reason}, certificates or None).

    Certificates come from the float path (`closure.batch.float_certificate`) where it proves them,
    else from `closure.check`; counts (a dict, optional) gets "fast" and "scalar" added: how many
    rows each built.
    """
    from closure.api import check
    from closure.batch.driver import check_batch

    n = chunk.n
    verdicts = np.full(n, INVALID, dtype=np.int8)
    decided = np.zeros(n, dtype=bool)
    reasons = dict(chunk.rejected)
    certs = [None] * n if certificates else None
    for rows, P, Nn, M in chunk.groups:
        try:
            codes, ok = check_batch(P, Nn, M, on_invalid="code", return_filter=True, kernel=kernel)
        except InvalidGrasp:  # a shape check_batch does not take (yet): closure.check decides each row
            codes, ok = np.full(len(rows), INVALID, dtype=np.int8), np.zeros(len(rows), dtype=bool)
            for j in range(len(rows)):
                try:
                    codes[j] = int(check(P[j], Nn[j], _mu_row(M, j)).verdict)
                except InvalidGrasp as exc:
                    reasons[int(rows[j])] = str(exc)
                except Exception as exc:  # noqa: BLE001 (one row's failure is that row's, never the audit's)
                    reasons[int(rows[j])] = _failure(exc)
        except Exception:  # noqa: BLE001 (some row has no exact answer or fails: decide them one by one)
            codes, ok = _row_by_row(rows, P, Nn, M, kernel, reasons)
        verdicts[rows] = codes
        decided[rows] = ok
        for j in np.flatnonzero(codes == INVALID).tolist():
            if int(rows[j]) not in reasons:
                reasons[int(rows[j])] = _reason(P[j], Nn[j], _mu_row(M, j))
        if certificates:
            fast = _fast_certificates(P, Nn, M, codes)
            n_fast = 0
            for j in np.flatnonzero(codes != INVALID).tolist():
                if fast[j] is not None:
                    certs[int(rows[j])] = fast[j]
                    n_fast += 1
                    continue
                try:
                    r = check(P[j], Nn[j], _mu_row(M, j))
                except Exception as exc:  # noqa: BLE001 (no certificate for this row: say why)
                    codes[j] = verdicts[int(rows[j])] = INVALID
                    reasons[int(rows[j])] = _failure(exc)
                    continue
                if int(r.verdict) != int(codes[j]):  # pragma: no cover (check_batch equals check, row for row)
                    raise RuntimeError(f"row {chunk.start + int(rows[j])}: check gives {r.verdict.name}, "
                                       f"check_batch {NAMES[int(codes[j])]}")
                certs[int(rows[j])] = r.certificate
            if counts is not None:
                counts["fast"] = counts.get("fast", 0) + n_fast
                counts["scalar"] = counts.get("scalar", 0) + int(np.count_nonzero(codes != INVALID)) - n_fast
    return verdicts, decided, reasons, certs


def _failure(exc) -> str:
    """The reason recorded for a valid row that has no verdict (the row is INVALID in the outputs)."""
    from closure.errors import ExactnessLimit

    if isinstance(exc, ExactnessLimit):
        return f"no exact answer (closure.ExactnessLimit): {exc}"
    return f"internal error, please report it with this row: {type(exc).__name__}: {exc}"


def _row_by_row(rows, P, Nn, M, kernel, reasons):
    """check_batch on each row alone, after it failed on the group: the rows that fail are INVALID with
    their reason (`_failure`), every other row gets its verdict."""
    from closure.batch.driver import check_batch

    codes, ok = np.full(len(rows), INVALID, dtype=np.int8), np.zeros(len(rows), dtype=bool)
    for j in range(len(rows)):
        m = M if np.ndim(M) == 0 else M[j:j + 1]
        try:
            c, d = check_batch(P[j:j + 1], Nn[j:j + 1], m, on_invalid="code", return_filter=True, kernel=kernel)
            codes[j], ok[j] = c[0], d[0]
        except Exception as exc:  # noqa: BLE001
            reasons[int(rows[j])] = _failure(exc)
    return codes, ok


def row_arrays(chunk: Chunk, local: int):
    """(points, normals, mu) of one row of a chunk, or None if it was not readable as numbers."""
    for rows, P, Nn, M in chunk.groups:
        j = int(np.searchsorted(rows, local))
        if j < len(rows) and rows[j] == local:
            return P[j], Nn[j], _mu_row(M, j)
    return None


@dataclass(frozen=True)
class AuditReport:
    """An audit's result: the fields of summary.json, and the per-row arrays.

    verdicts   (N,) int8: Verdict codes, closure.INVALID (-2) for rows that are not valid grasps
    decided    (N,) bool: True where the float filter decided the row, False where the exact path did
    claimed    (N,) int8 claim codes (`closure.audit.claims`; -9 where there is no claim)
    counts     {FORCE_CLOSURE, EQUILIBRIUM, NO_EQUILIBRIUM, INVALID: rows}
    confusion  {"claimed": labels, "certified": labels, "counts": claimed x certified table}
    miscalled  {kind: {"count", "rows", "ids"}} for false_force_closure, missed_force_closure,
               equilibrium_claimed_force_closure, wrong_verdict, all
    invalid    [(row, id, reason)] of the invalid rows
    certificates  one certificate (dict) per row (None for invalid rows), or None if not asked
    """

    rows: int
    complete: bool
    counts: dict
    filter_decided: int
    exact_path: int
    claims: dict
    confusion: dict
    miscalled: dict
    verdicts: np.ndarray
    decided: np.ndarray
    claimed: np.ndarray
    invalid: tuple
    certificates: tuple | None = None

    def to_dict(self) -> dict:
        """summary.json's fields (without the per-row arrays)."""
        return {"rows": self.rows, "complete": self.complete, "counts": self.counts,
                "filter_decided": self.filter_decided, "exact_path": self.exact_path, "claims": self.claims,
                "confusion": self.confusion, "miscalled": self.miscalled, "invalid": len(self.invalid)}


def _array_chunks(points, normals, mu, claimed, ids, threshold, chunk):
    from closure.batch.driver import _as_batch

    P, Nn, M = _as_batch(points, normals, mu) if np.ndim(points) == 3 and np.shape(points)[1] == 3 else \
        (np.asarray(points), np.asarray(normals), np.asarray(mu))
    N = len(P)
    C = None if claimed is None else claims_array(claimed, threshold, error=InvalidArgument)
    if C is not None and len(C) != N:
        raise InvalidArgument(f"claimed has {len(C)} entries for {N} grasps")
    if ids is not None and len(ids) != N:
        raise InvalidArgument(f"ids has {len(ids)} entries for {N} grasps")
    for s in range(0, N, chunk):
        m = min(chunk, N - s)
        Ms = M if np.ndim(M) == 0 else M[s:s + m]
        yield Chunk(s, m, [(np.arange(m), P[s:s + m], Nn[s:s + m], Ms)], {},
                    None if C is None else C[s:s + m], None if ids is None else list(ids[s:s + m])), m


def audit(points, normals, mu, claimed=None, *, certificates=False, claimed_threshold=None, ids=None,
          chunk=65536, kernel="auto") -> AuditReport:
    """Audit N grasps against a planner's claims.

    points, normals: (N, k, d); mu: scalar, (N,) or (N, k), as for `closure.check_batch`.
    claimed: None, or (N,) bools (force closure or not), verdict codes or names, or quality scores
    with `claimed_threshold` (score > threshold means "claimed force closure"). ids: N names for the
    miscall lists (default: the row numbers). Bad rows are INVALID with a reason, never an error.
    certificates=True also returns one certificate per row that `closure.verify` accepts.
    """
    if isinstance(chunk, bool) or not isinstance(chunk, (int, np.integer)) or chunk < 1:
        raise InvalidArgument(f"chunk is {chunk!r}: give a positive integer")
    claimed_threshold = check_threshold(claimed_threshold, InvalidArgument)
    tally = Tally("claimed" if claimed is not None else None, claimed_threshold)
    V, D, C, bad, certs = [], [], [], [], [] if certificates else None
    for ch, _ in _array_chunks(points, normals, mu, claimed, ids, claimed_threshold, int(chunk)):
        v, d, reasons, cs = decide_chunk(ch, certificates=certificates, kernel=kernel)
        tally.add(ch.start, ch.claims, v, d, ch.ids)
        V.append(v)
        D.append(d)
        C.append(ch.claims if ch.claims is not None else np.full(ch.n, NONE, dtype=np.int8))
        bad += [(ch.start + k, ch.start + k if ch.ids is None else ch.ids[k], r) for k, r in sorted(reasons.items())]
        if certificates:
            certs += cs
    s = tally.to_dict()
    cat = (lambda xs, t: np.concatenate(xs) if xs else np.zeros(0, dtype=t))
    return AuditReport(s["rows"], True, s["counts"], s["filter_decided"], s["exact_path"], s["claims"],
                       s["confusion"], s["miscalled"], cat(V, np.int8), cat(D, bool), cat(C, np.int8), tuple(bad),
                       tuple(certs) if certificates else None)


# ---- the output folder -------------------------------------------------------------------------

class Interrupted(Exception):
    """Ctrl-C during audit_file: the folder holds the rows audited so far (summary: complete false)."""

    def __init__(self, summary):
        super().__init__(f"interrupted after {summary['rows']} rows")
        self.summary = summary


def _prepare(out):
    from closure.errors import FileError

    if not out:
        raise InvalidArgument("--out is empty: give the audit's folder")
    try:
        os.makedirs(os.path.join(out, "cases"), exist_ok=True)
    except OSError as exc:
        raise FileError(f"cannot make the folder {out} ({exc.strerror or exc})") from None
    for name in OUTPUTS + ("cases", ".verdicts.raw"):
        p = os.path.join(out, name)
        if os.path.islink(p):
            raise FileError(f"{p} is a symbolic link: closure never writes through links; remove it")
    for name in OUTPUTS:  # a former audit's files: none of them may pass for this one's
        p = os.path.join(out, name)
        if os.path.isfile(p):
            try:
                os.unlink(p)
            except OSError as exc:
                raise FileError(f"cannot replace {p} ({exc.strerror or exc})") from None
    cases = os.path.join(out, "cases")  # a former audit's case files would pass for this one's miscalls
    for entry in os.scandir(cases):
        if entry.name.endswith(".json") and (entry.is_symlink() or entry.is_file(follow_symlinks=False)):
            try:
                os.unlink(entry.path)  # a link itself, never its target
            except OSError as exc:
                raise FileError(f"cannot remove the former case file {entry.path} ({exc.strerror or exc})") from None


class _Out:
    """The streamed files of the folder: every chunk's lines are written whole, and Ctrl-C truncates each
    file back to the last whole chunk (`rollback`)."""

    def __init__(self, out, certificates):
        from closure.testing.fuzz.files import open_nofollow

        names = ["verdicts.jsonl", "invalid.jsonl", ".verdicts.raw"] + (["certificates.jsonl"] if certificates else [])
        self.fh = {n: open_nofollow(os.path.join(out, n), os.O_WRONLY | os.O_CREAT | os.O_TRUNC, "wb")
                   for n in names}
        self.mark = {n: 0 for n in names}

    def write(self, name, data):
        """data: str, bytes, or a list of byte views (written in order)."""
        if isinstance(data, list):
            for d in data:
                self.fh[name].write(d)
            return
        self.fh[name].write(data.encode("utf-8") if isinstance(data, str) else data)

    def commit(self):
        for n, fh in self.fh.items():
            fh.flush()
            self.mark[n] = fh.tell()

    def rollback(self):
        for n, fh in self.fh.items():
            fh.flush()
            fh.truncate(self.mark[n])

    def close(self):
        for fh in self.fh.values():
            fh.close()


def _dump(x):
    return json.dumps(x, ensure_ascii=True)


#: the tail of a verdicts.jsonl line, by (verdict + 2) * 2 + filter-decided
_TAILS = [None] * 10
for _c, _name in NAMES.items():
    for _f in (0, 1):
        _TAILS[(_c + 2) * 2 + _f] = f', "verdict": "{_name}", "filter": {("false", "true")[_f]}}}\n'


def _verdict_lines(start, v, d, ids, id_array=None):
    """verdicts.jsonl's lines of one chunk: {"row", "id", "verdict", "filter"}. Integer ids (`id_array`,
    int64) or none: `closure.audit.lines` writes the bytes (tens of ns a row); otherwise Python (about
    0.5 us a row), which also defines the bytes."""
    if ids is None or id_array is not None:
        from closure.audit.lines import integer_lines

        return integer_lines(start, v, d, None if ids is None else id_array, _TAILS)
    return _python_lines(start, (v.astype(np.int64) + 2) * 2 + d, ids)


def _python_lines(start, keys, ids):
    keys = np.asarray(keys).tolist()
    rows = range(start, start + len(keys))
    if ids is None:
        return "".join([f'{{"row": {r}, "id": {r}{_TAILS[k]}' for r, k in zip(rows, keys)])
    return "".join([f'{{"row": {r}, "id": {i if type(i) is int else _dump(i)}{_TAILS[k]}'
                    for r, i, k in zip(rows, ids, keys)])


def _write_npy(out, raw_path, n):
    """verdicts.npy from the raw verdict bytes: a .npy header, then the bytes copied in blocks, then an
    atomic rename. (Plain writes: a memory map's flush is an msync, 50 ms per million rows.)"""
    from closure.testing.fuzz.files import open_nofollow

    final = os.path.join(out, "verdicts.npy")
    tmp = os.path.join(out, ".verdicts.npy.tmp")
    if os.path.lexists(tmp):
        os.unlink(tmp)
    with open_nofollow(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, "wb") as fh:
        np.lib.format.write_array_header_1_0(fh, {"descr": np.lib.format.dtype_to_descr(np.dtype(np.int8)),
                                                  "fortran_order": False, "shape": (n,)})
        with open(raw_path, "rb") as raw:
            left = n
            while left > 0:
                data = raw.read(min(1 << 24, left))
                if not data:  # pragma: no cover (the raw file holds the rows committed)
                    raise OSError(f"{raw_path} ends early")
                fh.write(data)
                left -= len(data)
    os.replace(tmp, final)


def audit_file(path, out, *, claimed=None, threshold=None, certificates=False, max_cases=100, chunk=65536,
               progress=True, kernel="auto", figure=True) -> dict:
    """Audit the grasps in `path` (`closure.audit.readers`) into the folder `out`; returns summary.json's
    dictionary. Ctrl-C raises `Interrupted` after making the folder consistent with the rows done."""

    if isinstance(max_cases, bool) or not isinstance(max_cases, int) or max_cases < 0:
        raise InvalidArgument(f"--max-cases is {max_cases!r}: give an integer >= 0")
    if isinstance(chunk, bool) or not isinstance(chunk, int) or chunk < 1:
        raise InvalidArgument(f"--chunk is {chunk!r}: give a positive integer")
    with SigintDeferred() as guard:  # Ctrl-C: raised between two chunks' commits, never inside one
        return _audit_file(guard, path, out, claimed=claimed, threshold=threshold, certificates=certificates,
                           max_cases=max_cases, chunk=chunk, progress=progress, kernel=kernel, figure=figure)


def _audit_file(guard, path, out, *, claimed, threshold, certificates, max_cases, chunk, progress, kernel, figure):
    from closure.testing.fuzz.files import write_atomic

    src = open_grasps(path, claimed=claimed, threshold=threshold, chunk=chunk)
    with src:
        _prepare(out)
        tally = Tally(src.claim_name, threshold)
        files = _Out(out, certificates)
        cases, n_invalid, complete = [], 0, False
        cert_counts = {"fast": 0, "scalar": 0}  # which path built the certificates (`decide_chunk`)
        writer = CaseWriter(os.path.join(out, "cases"), os.path.basename(path), max_cases)
        bar = None
        if progress:
            from tqdm import tqdm

            # disable=None: no bar unless standard error is a terminal
            bar = tqdm(total=src.rows if src.unit == "row" else src.size, unit=src.unit, unit_scale=src.unit == "B",
                       dynamic_ncols=True, desc="closure audit", disable=None)
        try:
            for ch, step in src.chunks():
                made = {}
                v, d, reasons, certs = decide_chunk(ch, certificates=certificates, kernel=kernel, counts=made)
                masks = miscall_masks(ch.claims, v)
                mis = masks["all"]
                ident = _ident(ch)
                files.write(".verdicts.raw", v.tobytes())
                files.write("verdicts.jsonl", _verdict_lines(ch.start, v, d, ch.ids, ch.id_array))
                files.write("invalid.jsonl", "".join(_dump({"row": ch.start + k, "id": ident(k), "reason": r}) + "\n"
                                                     for k, r in sorted(reasons.items())))
                if certificates:
                    files.write("certificates.jsonl", "".join(
                        _dump({"row": ch.start + k, "id": ident(k), "verdict": NAMES[int(v[k])], "certificate": c})
                        + "\n" for k, c in enumerate(certs)))
                new = writer.rows(ch, v, mis, row_arrays)
                with guard.section():  # the files, the counts and the case list move on together
                    files.commit()
                    tally.add(ch.start, ch.claims, v, d, ch.ids, masks)
                    tally.sample_scores(ch.scores, v)
                    cases += new
                    n_invalid += len(reasons)
                    for k, m in made.items():
                        cert_counts[k] += m
                if bar is not None:
                    bar.update(step)
            complete = True
        except KeyboardInterrupt:
            files.rollback()
        except BaseException:  # a malformed line further on: no summary, no half-made verdicts.npy
            files.close()
            with contextlib.suppress(OSError):
                os.unlink(os.path.join(out, ".verdicts.raw"))
            raise
        finally:
            files.close()
            if bar is not None:
                bar.close()
    s = tally.to_dict(complete)
    rows_done = s["rows"]
    _write_npy(out, os.path.join(out, ".verdicts.raw"), rows_done)
    os.unlink(os.path.join(out, ".verdicts.raw"))
    s = {"format": "closure-audit/1", "source": os.path.basename(path), "input_format": src.kind, **s,
         "invalid": n_invalid, "cases": cases, "cases_written": writer.written, "max_cases": max_cases,
         "files": {"verdicts": "verdicts.npy", "verdicts_jsonl": "verdicts.jsonl", "invalid": "invalid.jsonl",
                   "certificates": "certificates.jsonl" if certificates else None},
         "certificates": cert_counts if certificates else None}
    if not figure:
        note = "No confusion.png: --no-figure."
    elif not complete:
        note = "No confusion.png: the audit was interrupted."
    else:
        note = plot(s, os.path.join(out, "confusion.png"), tally.score_sample())
    s["files"]["plot"] = None if note else "confusion.png"
    s["plot_note"] = note
    from closure import __version__

    s["closure"] = __version__
    # one line: its miscall lists hold a number per miscalled row (indenting millions costs seconds)
    write_atomic(os.path.join(out, "summary.json"), json.dumps(s) + "\n")
    write_atomic(os.path.join(out, "summary.md"), markdown(s))
    if not complete:
        raise Interrupted(s)
    return s


def _ident(ch):
    return (lambda k: ch.start + k) if ch.ids is None else (lambda k: ch.ids[k])
