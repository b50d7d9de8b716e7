"""Contacts: validation of the user's input into a `Grasp`.

A grasp is k point contacts with Coulomb friction, 2 <= k <= 16 (the paper's
algorithm is the three-contact case): points ``c_i`` (shape (k, d), d = 2 or
3), inward normals ``n_i`` (shape (k, d): the direction a finger pushes; any
nonzero length) and friction coefficients ``mu_i >= 0`` (one, or k).
Every value must be a finite float (or an int that a float holds exactly):
the geometric check is exact for the floats given, so nothing is rounded
silently on the way in.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

import numpy as np

from closure.errors import InvalidGrasp

__all__ = ["Grasp", "as_grasp"]

#: The contact counts accepted (docs/design.md, section "The model").
MIN_CONTACTS = 2
MAX_CONTACTS = 16


@dataclass(frozen=True, eq=False)
class Grasp:
    """Validated input. Arrays are float64 and read-only.

    ``Grasp(points, normals, mu)`` validates like `closure.check` (it raises
    InvalidGrasp for anything check rejects) and stores read-only float64
    copies: points and normals (k, d), mu (k,) (one coefficient is broadcast),
    2 <= k <= 16.
    """

    points: np.ndarray  # (k, d)
    normals: np.ndarray  # (k, d)
    mu: np.ndarray  # (k,)

    def __post_init__(self):
        p, n, m = _validate(self.points, self.normals, self.mu)
        object.__setattr__(self, "points", p)
        object.__setattr__(self, "normals", n)
        object.__setattr__(self, "mu", m)

    @property
    def dim(self) -> int:
        return self.points.shape[1]

    @property
    def k(self) -> int:
        """The number of contacts."""
        return self.points.shape[0]

    def to_dict(self) -> dict:
        """JSON-ready input; floats written with repr, which round-trips."""
        return {
            "points": self.points.tolist(),
            "normals": self.normals.tolist(),
            "mu": self.mu.tolist(),
        }


def _describe(value) -> str:
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


def _scalar(value, where: str) -> float:
    """One number, exactly as a float, or InvalidGrasp naming `where`."""
    if isinstance(value, (bool, np.bool_)):
        raise InvalidGrasp(f"{where} is {value!r}, a boolean: give a number")
    if isinstance(value, (float, np.floating)):
        x = float(value)
        if x != value and not np.isnan(value):  # np.longdouble: rounding would be silent
            raise InvalidGrasp(
                f"{where} is {_describe(value)} of type {type(value).__name__}, which no "
                "float64 holds exactly: closure decides exactly for float64 inputs, give a float"
            )
        return x
    if isinstance(value, (np.timedelta64, np.datetime64)):
        raise InvalidGrasp(f"{where} is {_describe(value)} of type {type(value).__name__}: give a number")
    if isinstance(value, (int, np.integer)):
        try:
            x = float(value)
        except OverflowError:  # an int beyond the float range
            x = math.inf
        if not np.isfinite(x) or int(x) != int(value):
            raise InvalidGrasp(
                f"{where} is {_describe(value)}, an integer that no float holds "
                "exactly: closure decides exactly for float inputs, give a float"
            )
        return x
    if isinstance(value, numbers.Real):
        raise InvalidGrasp(
            f"{where} is {_describe(value)} of type {type(value).__name__}: "
            "give a float (closure decides exactly for the float given, so it "
            "does not round other number types silently)"
        )
    raise InvalidGrasp(
        f"{where} is {_describe(value)} of type {type(value).__name__}: give a number"
    )


def _array(value, name: str) -> np.ndarray:
    """A nested list or array of numbers, converted exactly to float64."""
    if isinstance(value, np.ndarray):
        if np.ma.isMaskedArray(value):
            # a masked entry has no value to decide from (and may hide a NaN)
            raise InvalidGrasp(f"{name} is a masked array: give a plain array with every entry set")
        value = np.asarray(value)  # subclasses such as np.matrix as plain arrays
        if value.dtype.kind == "b":
            raise InvalidGrasp(f"{name} has boolean dtype: give numbers")
        if value.dtype.kind in "fiu":
            out = value.astype(np.float64)
            if value.dtype.kind in "iu" and not np.array_equal(out.astype(value.dtype), value):
                raise InvalidGrasp(f"{name} holds integers that no float holds exactly")
            if value.dtype.kind == "f" and not np.array_equal(out.astype(value.dtype), value, equal_nan=True):
                raise InvalidGrasp(
                    f"{name} has dtype {value.dtype} with values no float64 holds exactly: "
                    "closure decides exactly for float64 inputs, give float64"
                )
            return out
        if value.dtype.kind != "O":
            raise InvalidGrasp(f"{name} has dtype {value.dtype}: give real numbers")
        value = value.tolist()
    if isinstance(value, (str, bytes, dict, set)) or value is None:
        raise InvalidGrasp(
            f"{name} is {_describe(value)}: give a list of {MIN_CONTACTS} to "
            f"{MAX_CONTACTS} rows, one per contact"
        )
    if isinstance(value, (bool, np.bool_, numbers.Number)):
        raise InvalidGrasp(
            f"{name} is the scalar {_describe(value)}: give a list of {MIN_CONTACTS} to "
            f"{MAX_CONTACTS} rows, one per contact"
        )
    try:
        rows = list(value)
    except TypeError:
        raise InvalidGrasp(f"{name} is {_describe(value)}: give a list of rows") from None
    out = []
    width = None
    for i, row in enumerate(rows):
        if isinstance(row, np.ndarray):
            row = row.tolist()
        if isinstance(row, (str, bytes, dict, set, frozenset)) or not hasattr(row, "__iter__"):
            raise InvalidGrasp(
                f"{name}[{i}] is {_describe(row)}: each contact needs a row of coordinates"
            )
        vals = [_scalar(x, f"{name}[{i}][{j}]") for j, x in enumerate(row)]
        if width is None:
            width = len(vals)
        elif len(vals) != width:
            raise InvalidGrasp(
                f"{name} is ragged: row 0 has {width} coordinates, row {i} has {len(vals)}"
            )
        out.append(vals)
    return np.array(out, dtype=np.float64).reshape(len(out), width or 0)


def _check_rows(arr: np.ndarray, name: str) -> None:
    if (arr.ndim != 2 or not MIN_CONTACTS <= arr.shape[0] <= MAX_CONTACTS
            or arr.shape[1] not in (2, 3)):
        raise InvalidGrasp(
            f"{name} has shape {arr.shape}: expected (k, 2) or (k, 3), one row per "
            f"contact, with {MIN_CONTACTS} <= k <= {MAX_CONTACTS} contacts"
        )
    bad = ~np.isfinite(arr)
    if bad.any():
        i, j = map(int, np.argwhere(bad)[0])
        raise InvalidGrasp(
            f"{name}[{i}] is {tuple(arr[i].tolist())}: coordinate {j} is {arr[i, j]!r}; "
            "every coordinate must be finite"
        )


def _mu(value, k: int) -> np.ndarray:
    """mu for k contacts: one number (broadcast) or k, as a float64 (k,) array."""
    if isinstance(value, np.ndarray) and value.ndim == 0:
        value = value[()]
    if isinstance(value, (list, tuple, np.ndarray)):
        if isinstance(value, np.ndarray) and value.dtype.kind == "b":
            raise InvalidGrasp("mu has boolean dtype: give numbers")
        if isinstance(value, np.ndarray) and value.ndim != 1:
            raise InvalidGrasp(
                f"mu has shape {value.shape}: give one friction coefficient, or {k} "
                "(one per contact)"
            )
        flat = list(value.tolist() if isinstance(value, np.ndarray) else value)
        if len(flat) != k:
            raise InvalidGrasp(
                f"mu has {len(flat)} entries: give one friction coefficient, or "
                f"{k} (one per contact)"
            )
        vals = [_scalar(x, f"mu[{i}]") for i, x in enumerate(flat)]
    else:
        vals = [_scalar(value, "mu")] * k
    mu = np.array(vals, dtype=np.float64)
    for i, m in enumerate(vals):
        if not np.isfinite(m) or m < 0:
            where = f"mu[{i}]" if isinstance(value, (list, tuple, np.ndarray)) else "mu"
            raise InvalidGrasp(
                f"{where} is {m!r} (contact {i}): a friction coefficient must be finite and >= 0"
            )
    return mu + 0.0  # -0.0 becomes 0.0


def _validate(points, normals, mu):
    """(points, normals, mu) as read-only float64 arrays, or InvalidGrasp naming
    argument, contact and value."""
    p = _array(points, "points")
    _check_rows(p, "points")
    n = _array(normals, "normals")
    _check_rows(n, "normals")
    if n.shape != p.shape:
        raise InvalidGrasp(
            f"normals has shape {n.shape} but points has shape {p.shape}: "
            "give one normal per contact, in the same dimension"
        )
    for i in range(n.shape[0]):
        if not np.any(n[i]):
            raise InvalidGrasp(
                f"normals[{i}] is {tuple(n[i].tolist())}: a contact normal must be "
                "nonzero (it is the direction the finger pushes)"
            )
    m = _mu(mu, p.shape[0])
    for a in (p, n, m):
        a.setflags(write=False)
    return p, n, m


def as_grasp(points, normals=None, mu=None) -> Grasp:
    """Validate and convert; raises InvalidGrasp naming argument, contact and value.

    Either points, normals and mu, or one `Grasp` alone (it is validated
    already; giving normals or mu beside it is an error, not ignored).
    """
    if isinstance(points, Grasp):
        if normals is not None or mu is not None:
            raise InvalidGrasp(
                "a Grasp holds its own normals and mu: pass the Grasp alone "
                "(check(grasp)), or points, normals and mu"
            )
        # validated again from its arrays: they can have been made writeable and changed
        # since (setflags, copy.deepcopy, pickle), and check must never decide an invalid grasp
        return Grasp(points.points, points.normals, points.mu)
    if normals is None or mu is None:
        missing = "normals" if normals is None else "mu"
        raise InvalidGrasp(f"{missing} is missing: give points, normals and mu (or one Grasp)")
    return Grasp(points, normals, mu)
