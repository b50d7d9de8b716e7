"""Files of grasps, read chunk by chunk into arrays (docs/design.md, section "Auditing").

Formats (k contacts, d = 2 or 3 coordinates; the k that `closure.check` accepts are decided, others
are INVALID rows with check's reason). An .npz or .npy holds one k (the shape of its arrays); a .jsonl
may mix k and d, its rows grouped by shape (`Chunk.groups`); a .csv has one k (its p0 .. p{k-1}
columns):

* ``.npz``: members ``points`` (N, k, d), ``normals`` (N, k, d), ``mu`` (scalar, (N,) or (N, k)),
  optional ``claimed`` (N,) and ``ids`` (N,) (integers or strings). Each member is read row by
  row (stored: from the file into two reused buffers; deflated: streamed out of the zip), so
  memory is bounded by the chunk, not by N.
* ``.npy``: one structured array of shape (N,) with the fields ``points`` ((k, d) sub-arrays),
  ``normals``, ``mu`` (scalar or (k,)), optional ``claimed`` and ``ids``; read chunk by chunk
  into two reused buffers.
* ``.jsonl``: one object per line, ``{"points": [[...], ...], "normals": ..., "mu": ...}`` plus
  optional ``"claimed"`` and ``"id"``; numbers are JSON numbers or float.hex strings.
* ``.csv``: a header line, then one grasp per line; columns ``p0x, p0y[, p0z], p1x, ...`` for the
  points, ``n0x, ...`` for the normals, ``mu`` or ``mu0, mu1, ...``, optional ``claimed`` and
  ``id``; other columns are ignored. Numbers are decimal or float.hex; no newline inside a field.

``--claimed FIELD`` names the claim member, field, key or column when it is not ``claimed``.
Arrays are never unpickled (object arrays are refused), sizes are checked against the headers
before any data is read, and nothing read is imported or executed. A file that is not what its
name says, or lacks a column, is one `closure.FileError` line; a row whose values are bad (NaN, a
zero normal, mu < 0, a word where a number belongs) is only that row's problem: it is INVALID,
with its reason. So is a bad line: not JSON, not an object, keys missing, an id of the wrong type,
the wrong number of CSV fields, or longer than MAX_LINE_BYTES (its first MAX_LINE_BYTES are read,
the rest skipped to the next newline, never held whole).
"""

from __future__ import annotations

import csv
import math
import os
import re
import stat
from dataclasses import dataclass, field

import numpy as np

from closure.audit.claims import NONE, check_threshold, claim_text, claim_value, claims_array
from closure.errors import FileError

__all__ = ["Chunk", "open_grasps", "FORMATS", "MAX_LINE_BYTES", "MAX_ID_CHARS", "NO_CLAIMS", "row_table"]

FORMATS = ("npz", "npy", "jsonl", "csv")
#: give as `claimed` to read no claims (no member, field, key or column has this name)
NO_CLAIMS = "\0no claims"
#: a three-contact grasp is a few hundred bytes of JSON or CSV
MAX_LINE_BYTES = 1 << 16
#: ids are names, not data
MAX_ID_CHARS = 1000
MAX_EXACT_INT = 2 ** 53
_INT = re.compile(r"[+-]?[0-9]+")


@dataclass
class Chunk:
    """Rows start .. start + n - 1 of a file.

    groups    [(rows, P, N, M)]: local row indices (int ndarray) and their arrays, one group per
              shape (k, d); P, N (m, k, d), M (m, k) or (m,)
    rejected  {local row: reason} for rows whose values could not even be read as numbers
    claims    (n,) int8 claim codes (`closure.audit.claims`)
    scores    (n,) float64 quality scores when the claims are scores (--claimed-threshold; NaN where a
              row has none), else None: the audit's figure shows where the miscalls lie by score
    ids       n ids (int or str), or None: the row numbers are the ids
    id_array  the ids as an int64 array when they are all integers that fit, else None

    The arrays may be views of a reader's buffers, valid until it has made two more chunks.
    """

    start: int
    n: int
    groups: list
    rejected: dict = field(default_factory=dict)
    claims: np.ndarray | None = None
    ids: list | None = None
    id_array: np.ndarray | None = None
    scores: np.ndarray | None = None


class _Long(bytes):
    """The first MAX_LINE_BYTES bytes of a line that is longer (the rest was skipped)."""

    @property
    def head(self):
        return bytes(self)


class _Bad(Exception):
    """A value of one row that is not a number (the row is INVALID, the audit goes on)."""


def _regular(path, what):
    try:
        st = os.stat(path)
    except OSError as exc:
        raise FileError(f"{what} {path}: cannot read it ({exc.strerror or exc})") from None
    if not stat.S_ISREG(st.st_mode):
        raise FileError(f"{what} {path} is not a regular file (a pipe, device or folder): give a file")
    return st.st_size


def open_grasps(path, *, claimed=None, threshold=None, chunk=65536):
    """The reader of `path` by its extension: an object with ``kind``, ``rows`` (N, or None for text
    files), ``size`` (bytes), ``unit`` ("row" or "B") and ``chunks()``, which yields
    (Chunk, progress) pairs; a context manager."""
    ext = os.path.splitext(path)[1].lower().lstrip(".")
    if ext not in FORMATS:
        raise FileError(f"grasps file {path}: unknown format {('.' + ext) if ext else '(no extension)'}: "
                        f"give .npz, .npy, .jsonl or .csv")
    from closure.errors import InvalidArgument

    threshold = check_threshold(threshold, InvalidArgument)
    if isinstance(claimed, str) and claimed in ("points", "normals", "mu", "ids", "id"):
        raise InvalidArgument(f"--claimed {claimed}: that is the grasps' {claimed}, not a claim; name the claims' "
                              "member, field, key or column")
    size = _regular(path, "grasps file")
    cls = {"npz": _Npz, "npy": _Npy, "jsonl": _Jsonl, "csv": _Csv}[ext]
    return cls(path, size, claimed, threshold, chunk)


def row_table(chunk):
    """{local row: (points, normals, mu)} of the rows of a chunk that were read as numbers, copied
    (a reader may reuse a chunk's memory two chunks later)."""
    out = {}
    for rows, P, Nn, M in chunk.groups:
        scalar = np.ndim(M) == 0
        for j, local in enumerate(rows.tolist()):
            out[local] = (np.array(P[j]), np.array(Nn[j]), np.array(M) if scalar else np.array(M[j]))
    return out


class _Reader:
    unit = "row"
    rows = None

    def __init__(self, path, size, claimed, threshold, chunk):
        self.path, self.size, self.threshold, self.chunk = path, size, threshold, int(chunk)
        # NO_CLAIMS: the claims are not read at all (`closure verify` needs only the grasps)
        self.claim_name = claimed or "claimed"
        self.claim_required = claimed is not None and claimed is not NO_CLAIMS
        self.kind = type(self).__name__[1:].lower()
        self._open()

    def _open(self):
        pass

    def close(self):
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def fail(self, msg):
        raise FileError(f"grasps file {self.path}: {msg}")


# ---- binary arrays -----------------------------------------------------------------------------

def _header(fh, fail):
    """(shape, fortran_order, dtype, header bytes) of a .npy stream; refuses object dtypes."""
    from numpy.lib import format as npf

    try:
        version = npf.read_magic(fh)
        if version == (1, 0):
            shape, fortran, dtype = npf.read_array_header_1_0(fh)
        elif version == (2, 0):
            shape, fortran, dtype = npf.read_array_header_2_0(fh)
        else:
            fail(f"npy format version {version} is not supported (1.0 or 2.0)")
    except FileError:
        raise
    except Exception as exc:  # numpy's own ValueError on a bad magic string or header
        fail(f"not a valid .npy array ({str(exc).splitlines()[0][:120]})")
    if dtype.hasobject:
        fail("holds Python objects (an object dtype): closure never unpickles; give numbers or strings")
    return tuple(shape), fortran, dtype


def _check_shapes(P, Nn, M, fail, k_d=None):
    if len(P) != 3 or P[1] < 1 or P[2] < 1:
        fail(f"points has shape {P}: expected (N, k, d), k contacts of d coordinates")
    if Nn != P:
        fail(f"normals has shape {Nn} but points has shape {P}")
    if M not in ((), (P[0],), (P[0], P[1])):
        fail(f"mu has shape {M}: give a scalar, (N,) or (N, k) for points of shape {P}")


class _Member:
    """One array of an .npz, read sequentially in rows (never whole). A stored (uncompressed)
    member is read straight from the file into one of two buffers used in turn (the chunk before
    stays intact while the next is read): aligned, writable, C-ordered memory that check_batch takes
    without a copy, no zip CRC pass, no page faults of fresh memory. A deflated member is streamed
    through zipfile (its CRC checked)."""

    def __init__(self, zf, name, fail, raw=None, size=0):
        self.name, self.fail = name, fail
        try:
            info = zf.getinfo(name)
            self.fh = zf.open(info)
        except Exception as exc:
            fail(f"cannot open member {name} ({exc})")
        self.shape, fortran, self.dtype = _header(self.fh, lambda m: fail(f"member {name}: {m}"))
        if fortran and len(self.shape) > 1:
            fail(f"member {name} is in Fortran order: save a C-ordered array (np.ascontiguousarray)")
        self.row_bytes = self.dtype.itemsize * math.prod(self.shape[1:])
        self.row_items = math.prod(self.shape[1:])
        need = self.fh.tell() + self.row_bytes * (self.shape[0] if self.shape else 1)
        if self.shape == ():
            need = self.fh.tell() + self.dtype.itemsize
        if info.file_size != need:
            fail(f"member {name} holds {info.file_size} bytes but its header promises {need}: truncated or "
                 "not written by numpy")
        self.raw, self.pos = None, None
        if raw is not None and info.compress_type == 0 and not info.flag_bits & 1 and self.shape != ():
            # stored: the member's bytes are the file's, after its local header (30 bytes, the name
            # and an extra field whose lengths the local header gives, which may differ from the
            # central directory's)
            raw.seek(info.header_offset)
            local = raw.read(30)
            if len(local) == 30 and local[:4] == b"PK\x03\x04":
                start = info.header_offset + 30 + int.from_bytes(local[26:28], "little") \
                    + int.from_bytes(local[28:30], "little")
                if start + info.file_size <= size:
                    self.raw, self.pos = raw, start + self.fh.tell()
                    self.bufs, self.flip = [np.zeros(0, dtype=np.uint8)] * 2, 0

    def whole_scalar(self):
        data = self.fh.read(self.dtype.itemsize)
        return np.frombuffer(data, dtype=self.dtype).reshape(())

    def rows(self, m):
        nbytes = m * self.row_bytes
        if self.raw is not None:
            buf = self.bufs[self.flip]
            if len(buf) < nbytes:
                buf = self.bufs[self.flip] = np.empty(nbytes, dtype=np.uint8)
            self.flip ^= 1
            self.raw.seek(self.pos)
            got = self.raw.readinto(memoryview(buf)[:nbytes])
            if got != nbytes:
                self.fail(f"member {self.name} ends early: truncated")
            self.pos += nbytes
            return buf[:nbytes].view(self.dtype).reshape((m,) + self.shape[1:])
        data = self.fh.read(nbytes)
        if len(data) != nbytes:
            self.fail(f"member {self.name} ends early: truncated")
        return np.frombuffer(data, dtype=self.dtype).reshape((m,) + self.shape[1:])

    def close(self):
        self.fh.close()


def _ids_list(a, fail):
    if a.dtype.kind in "iu":
        return a.tolist()
    if a.dtype.kind == "U":
        return [s[:MAX_ID_CHARS] for s in a.tolist()]
    if a.dtype.kind == "S":
        return [s.decode("utf-8", "replace")[:MAX_ID_CHARS] for s in a.tolist()]
    fail(f"ids has dtype {a.dtype}: give integers or strings")


def _int64_ids(a):
    if a is None or a.dtype.kind not in "iu" or a.size == 0:
        return None
    if a.dtype.kind == "u" and a.dtype.itemsize == 8 and int(a.max()) >= 2 ** 63:
        return None
    return a.astype(np.int64)


class _Arrays(_Reader):
    """Shared by .npz and .npy: per chunk, slices of points, normals, mu, claims, ids."""

    def _setup(self, P, Nn, M, C, Ids):
        _check_shapes(P, Nn, M, self.fail)
        self.rows = P[0]
        for name, s in (("claimed", C), ("ids", Ids)):
            if s is not None and s != (self.rows,):
                self.fail(f"{name if name == 'ids' else self.claim_name} has shape {s}: expected ({self.rows},)")
        if C is None and self.claim_required:
            self.fail(f"has no claims named {self.claim_name!r} (--claimed)")

    def chunks(self):
        for s in range(0, self.rows, self.chunk):
            m = min(self.chunk, self.rows - s)
            P, Nn, M, C, Ids = self._slice(s, m)
            claims = None if C is None else claims_array(
                C, self.threshold, where=self.claim_name, error=self._claim_error(s))
            ids = None if Ids is None else _ids_list(Ids, self.fail)
            scores = None if C is None or self.threshold is None else np.asarray(C, dtype=np.float64)
            yield Chunk(s, m, [(np.arange(m), P, Nn, M)], {}, claims, ids, _int64_ids(Ids), scores), m

    def _claim_error(self, s):
        path = self.path

        def err(msg):
            # claims_array names the row inside the chunk: give the file's row
            m = re.match(r"(\w+)\[(\d+)\](.*)", msg, re.S)
            if m:
                msg = f"{m.group(1)}[{int(m.group(2)) + s}]{m.group(3)}"
            return FileError(f"grasps file {path}: {msg}")

        return err


class _Npz(_Arrays):
    def _open(self):
        import zipfile

        try:
            self.zf = zipfile.ZipFile(self.path)
        except Exception as exc:
            self.fail(f"not a valid .npz (zip) file ({exc})")
        names = set(self.zf.namelist())
        self.members = {}
        try:
            self.raw = open(self.path, "rb", buffering=0)
            for key in ("points", "normals", "mu", self.claim_name, "ids"):
                if key + ".npy" in names:
                    self.members[key] = _Member(self.zf, key + ".npy", self.fail, self.raw, self.size)
                elif key in ("points", "normals", "mu"):
                    self.fail(f"has no array {key!r} (members: {', '.join(sorted(names))[:200]})")
        except BaseException:
            self.close()
            raise
        g = self.members.get
        self._setup(g("points").shape, g("normals").shape, g("mu").shape,
                    g(self.claim_name).shape if g(self.claim_name) else None, g("ids").shape if g("ids") else None)
        for key in ("points", "normals", "mu"):
            if self.members[key].dtype.kind not in "iuf":
                self.fail(f"{key} has dtype {self.members[key].dtype}: give real numbers")
        self.mu_scalar = self.members["mu"].whole_scalar() if self.members["mu"].shape == () else None

    def _slice(self, s, m):
        mem = self.members
        M = self.mu_scalar if self.mu_scalar is not None else mem["mu"].rows(m)
        C = mem[self.claim_name].rows(m) if self.claim_name in mem else None
        Ids = mem["ids"].rows(m) if "ids" in mem else None
        return mem["points"].rows(m), mem["normals"].rows(m), M, C, Ids

    def close(self):
        for m in getattr(self, "members", {}).values():
            m.close()
        if hasattr(self, "zf"):
            self.zf.close()
        if hasattr(self, "raw"):
            self.raw.close()


class _Npy(_Arrays):
    def _open(self):
        with open(self.path, "rb") as fh:
            shape, fortran, dtype = _header(fh, self.fail)
            start = fh.tell()
        if dtype.names is None:
            self.fail(f"holds a plain {dtype} array of shape {shape}: a .npy of grasps is one structured array "
                      "with fields points, normals and mu (or use .npz)")
        if len(shape) != 1:
            self.fail(f"holds a structured array of shape {shape}: expected (N,)")
        need = start + dtype.itemsize * shape[0]
        if self.size != need:
            self.fail(f"holds {self.size} bytes but its header promises {need}: truncated or not written by numpy")
        for key in ("points", "normals", "mu"):
            if key not in dtype.names:
                self.fail(f"has no field {key!r} (fields: {', '.join(dtype.names)[:200]})")
            if dtype[key].base.kind not in "iuf":
                self.fail(f"{key} has dtype {dtype[key].base}: give real numbers")
        self.start, n, self.dtype = start, shape[0], dtype
        # rows are read into two buffers used in turn (the chunk before stays intact while the next
        # is read): no page faults of a memory map, and memory bounded by the chunk
        self.raw = open(self.path, "rb", buffering=0)
        self.bufs, self.flip = [np.zeros(0, dtype=np.uint8)] * 2, 0
        sub = {k: dtype[k].shape for k in dtype.names}
        self._setup((n,) + sub["points"], (n,) + sub["normals"], (n,) + sub["mu"],
                    (n,) + sub[self.claim_name] if self.claim_name in sub else None,
                    (n,) + sub["ids"] if "ids" in sub else None)

    def _slice(self, s, m):
        nbytes = m * self.dtype.itemsize
        buf = self.bufs[self.flip]
        if len(buf) < nbytes:
            buf = self.bufs[self.flip] = np.empty(nbytes, dtype=np.uint8)
        self.flip ^= 1
        self.raw.seek(self.start + s * self.dtype.itemsize)
        if self.raw.readinto(memoryview(buf)[:nbytes]) != nbytes:
            self.fail("ends early: truncated")
        a = buf[:nbytes].view(self.dtype)
        names = a.dtype.names
        return (a["points"], a["normals"], a["mu"], a[self.claim_name] if self.claim_name in names else None,
                a["ids"] if "ids" in names else None)

    def close(self):
        if hasattr(self, "raw"):
            self.raw.close()


# ---- text, one grasp per line ------------------------------------------------------------------

def _number(x, where):
    """A JSON value as a float, exactly: numbers, integers up to 2^53, float.hex strings."""
    from closure.errors import InvalidGrasp
    from closure.testing.case import hexfloat

    if isinstance(x, bool) or x is None or isinstance(x, (dict, list)):
        raise _Bad(f"{where} is {str(x)[:40]}: not a number")
    if isinstance(x, str):
        try:
            return hexfloat(x, where)
        except InvalidGrasp as exc:
            raise _Bad(str(exc)) from None
    if isinstance(x, int) and abs(x) > MAX_EXACT_INT:
        raise _Bad(f"{where} is an integer of {len(str(abs(x)))} digits, beyond 2^53: not exactly a float")
    return float(x)


def _numbers(obj, where):
    if isinstance(obj, list):
        return [_numbers(x, f"{where}[{i}]") for i, x in enumerate(obj)]
    return _number(obj, where)


def _text_number(s, where):
    from closure.errors import InvalidGrasp
    from closure.testing.case import hexfloat

    s = s.strip()
    if not s:
        raise _Bad(f"{where} is empty")
    if "0x" in s.lower():
        try:
            return hexfloat(s, where)
        except InvalidGrasp as exc:
            raise _Bad(str(exc)) from None
    if _INT.fullmatch(s) and abs(int(s)) > MAX_EXACT_INT:
        raise _Bad(f"{where} is an integer of {len(s.lstrip('+-'))} digits, beyond 2^53: not exactly a float")
    try:
        return float(s)
    except ValueError:
        raise _Bad(f"{where} is {s!r:.40}: not a number") from None


def _reason(P, Nn, M):
    """Why closure.check refuses this row (its InvalidGrasp message: check validates with as_grasp
    before anything else, and so does closure.verify; no decision code runs here)."""
    from closure.contact import as_grasp
    from closure.errors import InvalidGrasp

    try:
        as_grasp(P, Nn, M)
    except InvalidGrasp as exc:
        return str(exc)
    except Exception as exc:  # pragma: no cover
        return f"{type(exc).__name__}: {exc}"
    return None


def _group(rows, start):
    """Rows [(P, N, M)] (or a reason string) -> Chunk.groups and .rejected."""
    groups, rejected = {}, {}
    for i, r in enumerate(rows):
        if isinstance(r, str):
            rejected[i] = r
            continue
        P, Nn, M = r
        try:
            Pa, Na = np.array(P, dtype=np.float64), np.array(Nn, dtype=np.float64)
            Ma = np.array(M, dtype=np.float64)
            ok = Pa.ndim == 2 and Na.shape == Pa.shape and Ma.shape in ((), (Pa.shape[0],))
        except (ValueError, TypeError):
            ok = False
        if not ok:
            rejected[i] = _reason(P, Nn, M) or "points, normals and mu do not form one grasp"
            continue
        if Ma.shape == ():
            Ma = np.full(Pa.shape[0], float(Ma))
        groups.setdefault(Pa.shape, []).append((i, Pa, Na, Ma))
    out = []
    for rs in groups.values():
        out.append((np.array([r[0] for r in rs]), np.stack([r[1] for r in rs]), np.stack([r[2] for r in rs]),
                    np.stack([r[3] for r in rs])))
    return out, rejected


class _Lines(_Reader):
    unit = "B"

    def _open(self):
        self.fh = open(self.path, "rb")
        self.ln = 0  # lines read so far (the CSV header included)

    def close(self):
        self.fh.close()

    def lines(self):
        """(line number, bytes) of every line; a line longer than MAX_LINE_BYTES is given as a
        `_Long` (its first MAX_LINE_BYTES bytes) and the rest of it is skipped, never held whole."""
        while True:
            line = self.fh.readline(MAX_LINE_BYTES + 1)
            if not line:
                return
            self.ln += 1
            ln = self.ln
            if len(line) > MAX_LINE_BYTES:
                head, tail = line[:MAX_LINE_BYTES], line
                while tail and not tail.endswith(b"\n"):  # to the next newline, a block at a time
                    tail = self.fh.readline(1 << 20)
                line = _Long(head)
            yield ln, line

    def chunks(self):
        start, rows, claims, ids, scores, done = 0, [], [], [], [], 0
        any_id = False
        for ln, line in self.lines():
            self.score = math.nan  # row() sets it when the line has a quality score
            if isinstance(line, _Long):
                self.first_line(ln, line.head)
                parsed = (f"line {ln} is longer than {MAX_LINE_BYTES} bytes (one grasp is a few hundred): "
                          "not read", NONE, None)
            else:
                if not line.strip():
                    continue
                self.first_line(ln, line)
                parsed = self.row(ln, line)
            r, c, i = parsed
            rows.append(r)
            claims.append(c)
            ids.append(i)
            scores.append(self.score)
            any_id |= i is not None
            if len(rows) == self.chunk:
                yield self._make(start, rows, claims, ids if any_id else None, scores), self.fh.tell() - done
                done = self.fh.tell()
                start, rows, claims, ids, scores = start + len(rows), [], [], [], []
        self.at_end()
        if rows:
            yield self._make(start, rows, claims, ids if any_id else None, scores), self.fh.tell() - done

    seen_first = False

    def first_line(self, ln, data):
        """The first line that is not blank must be text: binary data is not a file of lines. (A line
        cut at MAX_LINE_BYTES may end inside a character: up to 3 bytes are let go.)"""
        if self.seen_first:
            return
        self.seen_first = True
        try:
            data.decode("utf-8")
        except UnicodeDecodeError as exc:
            if exc.reason != "unexpected end of data":
                self.fail(f"line {ln} is not UTF-8 text: not a file of grasps (binary data?)")
        if b"\0" in data:
            self.fail(f"line {ln} holds NUL bytes: not a file of grasps (binary data?)")

    def at_end(self):
        pass

    def _make(self, start, rows, claims, ids, scores):
        groups, rejected = _group(rows, start)
        if ids is not None:
            ids = [start + k if x is None else x for k, x in enumerate(ids)]
        sc = np.asarray(scores, dtype=np.float64) if self.threshold is not None else None
        return Chunk(start, len(rows), groups, rejected, np.asarray(claims, dtype=np.int8), ids, scores=sc)

    def _err(self, ln):
        path = self.path
        return lambda msg: FileError(f"grasps file {path} line {ln}: {msg}")


class _Jsonl(_Lines):
    """A line that is not a grasp (not JSON, not an object, keys missing, values of the wrong type,
    too long) is an INVALID row with its reason. The file as a whole is malformed (a FileError) if
    its first line is not UTF-8 text, or if not one of its lines is a JSON object: it is then not
    JSON lines at all (an empty file included)."""

    objects = 0

    def row(self, ln, line):
        from closure.testing.case import parse_json

        try:
            obj = parse_json(line, what="line", name=str(ln), constants=True)
        except FileError as exc:
            return str(exc), NONE, None
        if not isinstance(obj, dict):
            return (f"line {ln} holds a JSON {type(obj).__name__}: expected an object with points, normals, mu",
                    NONE, None)
        self.objects += 1
        i = obj.get("id")
        if not (i is None or (isinstance(i, str) and len(i) <= MAX_ID_CHARS)
                or (isinstance(i, int) and not isinstance(i, bool))):
            return (f"line {ln}: id must be a string of at most {MAX_ID_CHARS} characters or an integer",
                    NONE, None)
        missing = [k for k in ("points", "normals", "mu") if k not in obj]
        if self.claim_required and self.claim_name not in obj:
            self.fail(f"line {ln} has no claim {self.claim_name!r} (--claimed)")
        # a claim the convention does not read (a score without --claimed-threshold) is about every
        # row's claim, not this row's grasp: it stays an error of the file
        c = claim_value(obj.get(self.claim_name), self.threshold, f"line {ln} {self.claim_name}", self._err(ln))
        if self.threshold is not None and c != NONE:
            self.score = float(obj[self.claim_name])
        if missing:
            return f"line {ln} lacks {', '.join(missing)}", c, i
        try:
            r = tuple(_numbers(obj[k], k) for k in ("points", "normals", "mu"))
        except _Bad as exc:
            r = str(exc)
        return r, c, i

    def at_end(self):
        if not self.objects:
            self.fail("has no line that is a JSON object: not a file of JSON lines"
                      + (" (it is empty)" if not self.seen_first else ""))


class _Csv(_Lines):
    def _open(self):
        super()._open()
        it = self.lines()
        try:
            ln, line = next(it)
        except StopIteration:
            self.close()
            self.fail("is empty: expected a header line (p0x, p0y, ..., n0x, ..., mu)")
        if isinstance(line, _Long):
            self.fail(f"line {ln} (the header) is longer than {MAX_LINE_BYTES} bytes: not a CSV of grasps")
        self.first_line(ln, line)
        fields = self._fields(line, ln)
        if isinstance(fields, str):
            self.fail(fields)
        cols = [c.strip() for c in fields]
        self.cols = {c: j for j, c in enumerate(cols)}
        k = 0
        while f"p{k}x" in self.cols:
            k += 1
        if k == 0:
            self.fail("has no column p0x: the header names p0x, p0y[, p0z], ..., n0x, ..., mu")
        axes = "xyz" if "p0z" in self.cols else "xy"
        self.p = [[f"p{i}{a}" for a in axes] for i in range(k)]
        self.n = [[f"n{i}{a}" for a in axes] for i in range(k)]
        self.mu = ["mu"] if "mu" in self.cols else [f"mu{i}" for i in range(k)]
        for name in [c for row in self.p + self.n for c in row] + self.mu:
            if name not in self.cols:
                self.fail(f"has no column {name} (a grasp of {k} contacts in {len(axes)}-D needs it)")
        if self.claim_required and self.claim_name not in self.cols:
            self.fail(f"has no column {self.claim_name!r} (--claimed)")
        self.width = len(cols)
        self.first = ln

    def _fields(self, line, ln):
        """The fields of a line, or why it has none (a string)."""
        try:
            text = line.decode("utf-8")
        except UnicodeDecodeError:
            return f"line {ln} is not UTF-8 text"
        try:
            return next(csv.reader([text.rstrip("\r\n")]), [])
        except csv.Error as exc:
            return f"line {ln} is not CSV ({exc})"

    def row(self, ln, line):
        f = self._fields(line, ln)
        if isinstance(f, str):
            return f, NONE, None
        if len(f) != self.width:
            return f"line {ln} has {len(f)} fields but the header has {self.width}: a truncated line?", NONE, None
        cols = self.cols
        c = NONE
        if self.claim_name in cols:
            c = claim_text(f[cols[self.claim_name]], self.threshold, f"line {ln} {self.claim_name}", self._err(ln))
            if self.threshold is not None and c != NONE:
                self.score = float(f[cols[self.claim_name]])
        i = (f[cols["id"]].strip()[:MAX_ID_CHARS] or None) if "id" in cols else None
        try:
            P = [[_text_number(f[cols[n]], n) for n in row] for row in self.p]
            Nn = [[_text_number(f[cols[n]], n) for n in row] for row in self.n]
            M = [_text_number(f[cols[n]], n) for n in self.mu]
            r = (P, Nn, M[0] if len(M) == 1 else M)
        except _Bad as exc:
            r = str(exc)
        return r, c, i
