"""A planner's claims, read into one int8 code per row (docs/design.md, section "Auditing").

A claim is a bool (force closure or not), a verdict name or code (`closure.Verdict`), or, with a
threshold T, a quality score (score > T means "claimed force closure"). Codes:

    2, 1, 0, -1   the verdict claimed (FORCE_CLOSURE, EQUILIBRIUM, NO_EQUILIBRIUM, UNKNOWN)
    FC (10)       claimed force closure (a true bool, or a score above T)
    NOT_FC (11)   claimed not force closure (a false bool, or a score at most T)
    NONE (-9)     no claim (the row has none, a null, an empty CSV field, a NaN score)

Without a threshold, integer arrays are verdict codes and bool arrays bools; a non-integral number
is a score and needs the threshold. In CSV text, ``true``/``false`` are bools, integers codes and
names verdicts; a 0/1 column meaning "force closure or not" is read with ``--claimed-threshold 0.5``.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["FC", "NOT_FC", "NONE", "LABELS", "claims_array", "claim_value", "claim_text", "check_threshold",
           "claimed_fc", "claimed_not_fc"]

FC, NOT_FC, NONE = 10, 11, -9
LABELS = {2: "FORCE_CLOSURE", 1: "EQUILIBRIUM", 0: "NO_EQUILIBRIUM", -1: "UNKNOWN", FC: "FC", NOT_FC: "not FC",
          NONE: "none"}
NAMES = {"FORCE_CLOSURE": 2, "EQUILIBRIUM": 1, "NO_EQUILIBRIUM": 0, "UNKNOWN": -1}
CODES = (2, 1, 0, -1)
BOOLS = {"true": FC, "false": NOT_FC}


def check_threshold(threshold, error=ValueError):
    """--claimed-threshold must be a finite number (NaN compares false with every score: every claim
    would read "not force closure")."""
    if threshold is None:
        return None
    if isinstance(threshold, bool) or not isinstance(threshold, (int, float)) or not math.isfinite(threshold):
        raise error(f"--claimed-threshold is {threshold!r}: give a finite number")
    return float(threshold)


def claimed_fc(codes):
    return (codes == 2) | (codes == FC)


def claimed_not_fc(codes):
    return (codes == 1) | (codes == 0) | (codes == NOT_FC)


def _score(x, threshold):
    return NONE if math.isnan(x) else (FC if x > threshold else NOT_FC)


def claims_array(a, threshold=None, *, where="claimed", error=ValueError) -> np.ndarray:
    """int8 claim codes of an array (bools, codes, names, or scores with `threshold`); a value
    that is none of these raises `error` naming `where`, the row and the value."""
    a = np.asarray(a)
    if a.ndim != 1:
        raise error(f"{where} has shape {a.shape}: give one claim per row, shape (N,)")
    if a.dtype.kind == "b":
        if threshold is not None:
            raise error(f"{where} holds booleans: --claimed-threshold is for quality scores")
        return np.where(a, np.int8(FC), np.int8(NOT_FC)).astype(np.int8)
    if a.dtype.kind in "iuf":
        if threshold is not None:
            with np.errstate(invalid="ignore"):
                out = np.where(a > threshold, np.int8(FC), np.int8(NOT_FC)).astype(np.int8)
            if a.dtype.kind == "f":
                out[np.isnan(a)] = NONE
            return out
        ok = np.isin(a, CODES)
        if not ok.all():
            k = int(np.flatnonzero(~ok)[0])
            raise error(f"{where}[{k}] is {a[k].item()!r}: not a verdict code (2, 1, 0, -1); for quality scores "
                        "give --claimed-threshold")
        return a.astype(np.int8)
    if a.dtype.kind in "US":
        if threshold is not None:
            raise error(f"{where} holds strings: --claimed-threshold is for quality scores")
        values, inverse = np.unique(a, return_inverse=True)
        codes = []
        for i, v in enumerate(values):
            s = v.decode("utf-8", "replace") if isinstance(v, bytes) else str(v)
            code = _name(s)
            if code is None:
                k = int(np.flatnonzero(inverse == i)[0])
                raise error(f"{where}[{k}] is {s!r:.60}: not a verdict name nor true/false")
            codes.append(code)
        return np.asarray(codes, dtype=np.int8)[inverse.reshape(-1)]
    raise error(f"{where} has dtype {a.dtype}: give bools, verdict codes or names, or scores")


def _name(s):
    if s in NAMES:
        return NAMES[s]
    if s.strip().lower() in BOOLS:
        return BOOLS[s.strip().lower()]
    if s == "":
        return NONE
    return None


def claim_value(v, threshold, where, error=ValueError) -> int:
    """The claim code of one JSON value (null: no claim)."""
    if v is None:
        return NONE
    if isinstance(v, bool):
        if threshold is not None:
            raise error(f"{where} is {str(v).lower()}: --claimed-threshold is for quality scores")
        return FC if v else NOT_FC
    if isinstance(v, (int, float)):
        if threshold is not None:
            return _score(float(v), threshold)
        if v in CODES:
            return int(v)
        raise error(f"{where} is {v!r:.40}: not a verdict code (2, 1, 0, -1); for quality scores give "
                    "--claimed-threshold")
    if isinstance(v, str) and threshold is None:
        code = _name(v)
        if code is not None:
            return code
    raise error(f"{where} is {str(v)!r:.60}: give a bool, a verdict name or code, or a score with "
                "--claimed-threshold")


def claim_text(s, threshold, where, error=ValueError) -> int:
    """The claim code of one CSV field (text; empty: no claim)."""
    s = s.strip()
    if s == "":
        return NONE
    if threshold is not None:
        try:
            return _score(float(s), threshold)
        except ValueError:
            raise error(f"{where} is {s!r:.60}: not a number (a quality score)") from None
    code = _name(s)
    if code is not None:
        return code
    try:
        v = int(s)
    except ValueError:
        v = None
    if v in CODES:
        return v
    raise error(f"{where} is {s!r:.60}: give true/false, a verdict name or code, or a score with "
                "--claimed-threshold")
