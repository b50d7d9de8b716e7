"""Case files: a grasp, how it arose, and every method's verdict (docs/design.md, section "The harness and campaigns").

JSON with ``"format": "closure-case/1"``. Inputs are written as float.hex
strings so they round-trip bit for bit; the id is a hash of the inputs.
`replay` re-runs the recorded methods and reports any verdict that changed.

A case file is data: `load_case` reads at most MAX_CASE_BYTES, bounds the
JSON nesting, checks the type of every field it uses and that the id is
the hash of the inputs; method names in it are never imported (a plug-in
runs only when the caller passes it).
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import re
from fractions import Fraction

import numpy as np

from closure.api import METHODS, check
from closure.contact import as_grasp
from closure.errors import FileError, InvalidGrasp
from closure.testing.versions import ARRAYS, versions

__all__ = ["make_case", "load_case", "replay", "replay_report", "hexfloat", "FORMAT"]

FORMAT = "closure-case/1"


def _hex(a) -> list:
    return [[float(x).hex() for x in row] for row in a]


def case_id(grasp) -> str:
    canon = json.dumps({"points": _hex(grasp.points), "normals": _hex(grasp.normals),
                        "mu": [float(x).hex() for x in grasp.mu]}, sort_keys=True)
    return hashlib.sha256(canon.encode()).hexdigest()[:16]


def make_case(points, normals, mu, *, methods=METHODS, generator=None, note=None) -> dict:
    grasp = as_grasp(points, normals, mu)
    results = {}
    for m in methods:
        r = check(grasp.points, grasp.normals, grasp.mu, method=m)
        results[m] = {"verdict": r.verdict.name, "certified": r.certified, "details": r.details}
    return {
        "format": FORMAT,
        "id": case_id(grasp),
        "inputs": {"points": _hex(grasp.points), "normals": _hex(grasp.normals),
                   "mu": [float(x).hex() for x in grasp.mu]},
        "generator": generator or {"family": "hand-made", "seed": None, "index": None},
        "note": note,
        "results": results,
        "versions": versions(ARRAYS, qhull=False),  # closure.check needs only numpy and scipy
    }


# ---- reading files that are data: bounded, typed, never executed -------------------------

#: a case file of a three-contact grasp is a few kilobytes (the largest committed one: 40 KB)
MAX_CASE_BYTES = 1 << 20
#: deepest JSON nesting any file of closure has (a case's oracle details: about 6)
MAX_DEPTH = 32
#: digits of a JSON integer literal: above 2^53 an int is not exactly a float anyway
MAX_INT_DIGITS = 20

# one string literal, matched in a single forward pass: the possessive loop never backtracks and an
# unterminated string (even one ending in a lone backslash) runs to the end of the text, so the
# substitution never restarts inside it (the plain pattern was quadratic on '"\\"\\"\\"...')
_STRINGS = re.compile(r'"(?:[^"\\]|\\.)*+(?:"|\\?\Z)', re.S)
_HEX = re.compile(r"([+-]?)0[xX]([0-9a-fA-F]*)(?:\.([0-9a-fA-F]*))?(?:[pP]([+-]?[0-9]{1,6}))?")
VERDICTS = ("FORCE_CLOSURE", "EQUILIBRIUM", "NO_EQUILIBRIUM", "UNKNOWN", "ERROR", "UNVERIFIED",
            "EXACTNESS_LIMIT", "INVALID")




def read_bytes(path, *, what, max_bytes, too_big="not a file closure wrote"):
    """At most `max_bytes` of a regular file (``-``: standard input); longer is an error (`too_big`
    says what to do), refused by its size before reading where the size is known. A FIFO, device or
    socket is refused before it is read (it could block forever or never end): stat first, open
    without blocking, and check the opened file again."""
    import stat
    import sys

    try:
        if path == "-":
            data = sys.stdin.buffer.read(max_bytes + 1)
        else:
            st = os.stat(path)
            if not stat.S_ISREG(st.st_mode):
                raise FileError(f"{what} {path} is not a regular file (a pipe, device or folder): give a file")
            if st.st_size > max_bytes:
                raise FileError(f"{what} {path} is larger than {max_bytes} bytes: {too_big}")
            fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_NOCTTY", 0))
            with open(fd, "rb", closefd=True) as fh:
                if not stat.S_ISREG(os.fstat(fd).st_mode):  # replaced between the stat and the open
                    raise FileError(f"{what} {path} is not a regular file (a pipe, device or folder): give a file")
                data = fh.read(max_bytes + 1)
    except OSError as exc:
        raise FileError(f"{what} {path}: cannot read it ({exc.strerror or exc})") from None
    if len(data) > max_bytes:
        raise FileError(f"{what} {path} is larger than {max_bytes} bytes: {too_big}")
    return data


def _depth(text):
    """Deepest nesting of [ and { outside strings (no recursion: any depth is measured safely)."""
    b = np.frombuffer(_STRINGS.sub("", text).encode("utf-8"), dtype=np.uint8)
    step = np.isin(b, (0x5B, 0x7B)).astype(np.int64) - np.isin(b, (0x5D, 0x7D))
    return int(np.cumsum(step).max()) if step.size else 0


def _no_constant(name):
    raise ValueError(f"{name} is not a JSON number")


def _int(text):
    if len(text.lstrip("-")) > MAX_INT_DIGITS:
        raise ValueError(f"an integer literal of {len(text.lstrip('-'))} digits (at most {MAX_INT_DIGITS}; "
                         "write large numbers as floats)")
    return int(text)


def _unique_keys(pairs):
    """An object whose keys are all different: a repeated key is ambiguous (json keeps the last,
    other readers the first), so the object is refused rather than read one way."""
    out = dict(pairs)
    if len(out) != len(pairs):
        seen = set()
        dup = next(k for k, _ in pairs if k in seen or seen.add(k))
        raise ValueError(f"key {dup[:40]!r} appears twice in one object (ambiguous)")
    return out


def parse_json(data, *, what, name, max_depth=MAX_DEPTH, constants=False):
    """JSON from bytes, bounded: UTF-8, nesting at most `max_depth`, integer literals of at most
    MAX_INT_DIGITS digits, NaN/Infinity only if `constants`, no key twice in one object. Any failure
    is a one-line FileError."""
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        raise FileError(f"{what} {name} is not UTF-8 text") from None
    if not text.strip():
        raise FileError(f"{what} {name} is empty: expected a JSON object")
    if _depth(text) > max_depth:
        raise FileError(f"{what} {name} nests JSON deeper than {max_depth} levels: not a file closure wrote")
    try:
        return json.loads(text, parse_constant=None if constants else _no_constant, parse_int=_int,
                          object_pairs_hook=_unique_keys)
    except json.JSONDecodeError as exc:
        raise FileError(f"{what} {name} is not valid JSON ({exc.msg} at line {exc.lineno} column {exc.colno}); "
                        "a truncated file?") from None
    except (ValueError, RecursionError) as exc:
        raise FileError(f"{what} {name}: {exc}") from None


def hexfloat(s, where):
    """The float that the float.hex string `s` denotes, exactly.

    Only that form is accepted (sign, ``0x``, hex digits, optional binary
    exponent: ``"0x1.8p+1"``), and only when it denotes a finite float
    exactly; anything else (a decimal string such as ``"0.5"``, which
    float.fromhex would read as hex 0.3125; too many digits; beyond the
    float range) raises InvalidGrasp naming `where`.
    """
    m = _HEX.fullmatch(s) if isinstance(s, str) and len(s) <= 64 else None
    if m is None or not (m.group(2) or m.group(3)):
        raise InvalidGrasp(f"{where} is {s!r:.70}: a string must be a float.hex number such as '0x1.8p+1' "
                           "(write decimal numbers as JSON numbers, not strings)")
    try:
        x = float.fromhex(s)
    except OverflowError:
        raise InvalidGrasp(f"{where} is {s!r}: beyond the float range (largest 0x1.fffffffffffffp+1023)") from None
    frac = m.group(3) or ""
    mant = int((m.group(2) or "0") + frac, 16)
    exact = x == 0 if mant == 0 else (x != 0 and Fraction(x) == Fraction(-mant if m.group(1) == "-" else mant)
                                      * Fraction(2) ** (int(m.group(4) or 0) - 4 * len(frac)))
    if not exact:
        raise InvalidGrasp(f"{where} is {s!r}: not exactly a float (rounded it is {x.hex()}); write that instead")
    return x


def _fail(path, msg):
    raise FileError(f"case file {path}: {msg}")


def _str(v, limit=1000):
    return isinstance(v, str) and len(v) <= limit


#: the contact counts a case file may hold (`closure.contact.as_grasp` then decides whether it is a grasp)
CASE_CONTACTS = (2, 16)


def _rows(v, path, key, dims=(2, 3), count=None):
    lo, hi = CASE_CONTACTS
    if not (isinstance(v, list) and lo <= len(v) <= hi and all(isinstance(r, list) for r in v)
            and (count is None or len(v) == count)
            and len({len(r) for r in v}) == 1 and len(v[0]) in dims):
        rows = f"{count}" if count is not None else f"{lo} to {hi}"
        _fail(path, f"{key} must be {rows} rows (one per contact) of 2 or 3 float.hex strings")
    return [[hexfloat(x, f"{key}[{i}][{j}]") for j, x in enumerate(r)] for i, r in enumerate(v)]


def _check_case(data, path):
    """Type-check every field replay reads or reports; the id must be the hash of the inputs."""
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        _fail(path, f"format is not {FORMAT!r}")
    inp = data.get("inputs")
    if not isinstance(inp, dict):
        _fail(path, "inputs must be an object with points, normals and mu")
    try:
        pts = _rows(inp.get("points"), path, "inputs.points")
        nrm = _rows(inp.get("normals"), path, "inputs.normals", dims=(len(pts[0]),), count=len(pts))
        mu = inp.get("mu")
        if not (isinstance(mu, list) and len(mu) == len(pts)):
            _fail(path, f"inputs.mu must be {len(pts)} float.hex strings (one per contact)")
        mu = [hexfloat(x, f"inputs.mu[{i}]") for i, x in enumerate(mu)]
        grasp = as_grasp(pts, nrm, mu)
    except FileError:
        raise
    except InvalidGrasp as exc:
        _fail(path, str(exc))
    if data.get("id") != case_id(grasp):
        _fail(path, f"id is {data.get('id')!r:.40} but the inputs hash to {case_id(grasp)}: an edited or forged file")
    res = data.get("results")
    if not isinstance(res, dict) or not res or len(res) > 64:
        _fail(path, "results must be an object of 1 to 64 methods")
    from closure.testing.harness import is_method_name

    for m, r in res.items():
        # names are printed by replay: only the harness's names, module:function or a registered plug-in
        # (no control characters); checking a name imports nothing
        if not (_str(m, 200) and (m == "exact" or is_method_name(m))):
            _fail(path, f"results has the method name {m!r:.40}: not a method of closure nor module:function")
        if not isinstance(r, dict) or r.get("verdict") not in VERDICTS:
            _fail(path, f"results[{m!r:.80}].verdict must be one of {', '.join(VERDICTS)}")
        mg = r.get("margin")
        if mg is not None and (isinstance(mg, bool) or not isinstance(mg, (int, float)) or not math.isfinite(mg)):
            _fail(path, f"results[{m!r:.80}].margin must be a finite number or null")
        if "certified" in r and not isinstance(r["certified"], bool):
            _fail(path, f"results[{m!r:.80}].certified must be true or false")
    if data.get("truth") is not None and data["truth"] not in VERDICTS:
        _fail(path, f"truth must be one of {', '.join(VERDICTS)} or null")
    for key in ("id", "signature", "note"):
        if data.get(key) is not None and not _str(data[key], 2000):
            _fail(path, f"{key} must be a string (or null)")
    for key in ("generator", "versions", "original_inputs"):
        if data.get(key) is not None and not isinstance(data[key], dict):
            _fail(path, f"{key} must be an object (or null)")
    return data


def load_case(path) -> dict:
    """Read and check a case file: at most MAX_CASE_BYTES, JSON nested at most MAX_DEPTH deep,
    every field replay uses type-checked, the id equal to the inputs' hash. Never imports or
    runs anything; any problem is a one-line FileError (an InvalidGrasp)."""
    data = parse_json(read_bytes(path, what="case file", max_bytes=MAX_CASE_BYTES), what="case file", name=path)
    return _check_case(data, path)


def inputs(case: dict):
    try:
        raw = case["inputs"]
        pts = [[hexfloat(x, "inputs.points") for x in row] for row in raw["points"]]
        nrm = [[hexfloat(x, "inputs.normals") for x in row] for row in raw["normals"]]
        mu = [hexfloat(x, "inputs.mu") for x in raw["mu"]]
    except (KeyError, TypeError) as exc:
        raise InvalidGrasp(f"case {case.get('id')!r:.40}: bad inputs ({exc})") from None
    return pts, nrm, mu


def replay_report(case: dict, *, plugins=None) -> dict:
    """Re-run the recorded methods of a case: ``{"changed": {method: (recorded, now)},
    "same": [methods], "skipped": [plug-in names]}``.

    Methods are those of the harness (`closure.testing.harness`: check, paper, the
    oracles); "exact" is the older name of check. A plug-in (module:function)
    is run only if it is in `plugins` ({name: callable}, from
    `closure.testing.harness.load_plugins` of names the user gave); otherwise it is
    skipped and listed: a case file never makes closure import anything.
    """
    from closure.testing.harness import is_plugin, run_method

    pts, nrm, mu = inputs(case)
    results = case.get("results")
    if not isinstance(results, dict) or not results:
        raise InvalidGrasp(f"case {case.get('id')!r:.40}: no recorded results to replay")
    out = {"changed": {}, "same": [], "skipped": []}
    for m, rec in results.items():
        name = "check" if m == "exact" else m
        if is_plugin(name) and not (plugins and name in plugins):
            out["skipped"].append(m)
            continue
        now = run_method(name, np.array(pts), np.array(nrm), np.array(mu), plugins=plugins)[0]
        if now != rec.get("verdict"):
            out["changed"][m] = (rec.get("verdict"), now)
        else:
            out["same"].append(m)
    return out


def replay(case: dict, *, plugins=None) -> dict:
    """{method: (recorded, now)} for every recorded method whose verdict changed (see
    `replay_report`; skipped plug-ins are named in a warning)."""
    rep = replay_report(case, plugins=plugins)
    if rep["skipped"]:
        import warnings

        warnings.warn(f"case {case.get('id')}: plug-in results not replayed: {', '.join(rep['skipped'])} "
                      "(pass them with plugins=, or --method on the command line)", stacklevel=2)
    return rep["changed"]
