"""Pass 1 of `closure.verify`: a certificate's shape, with no arithmetic.

Exact keys and types for its verdict, list lengths before any list is read, every number a
canonical rational string (``0``, ``-p``, ``p/q``; an algebraic number a list of 2^R of them over
R radicands) within `closure.checker.format.BOUNDS`; the digits are counted for the work
budget of pass 2 (`closure.checker.arith`). Anything else raises `Reject`.
"""

from __future__ import annotations

import re

# the certificate format's constants, imported here only (verify's one reach outside closure.checker)
from closure.checker.format import FORMAT, MAX_INT_DIGITS, MAX_NUMBER_DIGITS, MAX_RADICANDS, MAX_TOTAL_DIGITS

__all__ = ["Reject", "check_shape"]

_NEEDS = {"FORCE_CLOSURE": ("internal_force",), "EQUILIBRIUM": ("internal_force", "wrench"),
          "NO_EQUILIBRIUM": ("wrench",)}
_BASE_KEYS = frozenset(("format", "verdict", "dimension", "radicands"))

_RATIONAL = re.compile(r"0|-?[1-9][0-9]*(?:/[1-9][0-9]*)?")


class Reject(Exception):
    """The certificate is malformed, beyond the bounds, or over the work budget."""


class _Shape:
    """Checks types, keys, lengths and the rational grammar; counts digits."""

    def __init__(self, R: int):
        self.R = R
        self.total = 0

    def rational(self, s) -> None:
        if type(s) is not str or len(s) > 2 * MAX_INT_DIGITS + 2 or not _RATIONAL.fullmatch(s):
            raise Reject
        num, _, den = s.lstrip("-").partition("/")
        if len(num) > MAX_INT_DIGITS or len(den) > MAX_INT_DIGITS:
            raise Reject
        self.total += len(num) + len(den)
        if self.total > MAX_TOTAL_DIGITS:
            raise Reject

    def number(self, x) -> bool:
        """Checks one number; True if it is algebraic (a list)."""
        if type(x) is str:
            self.rational(x)
            return False
        if type(x) is not list or not self.R or len(x) != 1 << self.R:
            raise Reject
        limit = self.total + MAX_NUMBER_DIGITS
        for s in x:
            self.rational(s)
            if self.total > limit:
                raise Reject
        return True

    def vector(self, row, d: int) -> bool:
        if type(row) is not list or len(row) != d:
            raise Reject
        return any([self.number(x) for x in row])


def check_shape(cert, d: int, k: int = 3):
    """(verdict, radicands, forces, wrench, algebraic_force, digits) of a well-formed certificate for a
    grasp of k contacts in dimension d (k force rows of d numbers), else Reject."""
    if type(cert) is not dict or len(cert) > 6:
        raise Reject
    verdict = cert.get("verdict")
    if type(verdict) is not str or verdict not in _NEEDS:
        raise Reject
    algebraic = cert.get("algebraic_force")
    needs = set(_NEEDS[verdict])
    if algebraic is not None:
        # a marginal collinear 3-D equilibrium whose force lies over a real algebraic
        # number of higher degree: that field replaces internal_force (closure.checker.algebraic)
        if verdict != "EQUILIBRIUM" or d != 3 or k != 3:
            raise Reject
        needs = {"algebraic_force", "wrench"}
    if set(cert) - _BASE_KEYS != needs:
        raise Reject
    if type(cert.get("format")) is not str or cert["format"] != FORMAT:
        raise Reject
    if type(cert.get("dimension")) is not int or cert["dimension"] != d:
        raise Reject
    rads = cert.get("radicands", [])
    if "radicands" in cert and (type(rads) is not list or not 1 <= len(rads) <= MAX_RADICANDS):
        raise Reject
    if (1 << len(rads)) > MAX_NUMBER_DIGITS:
        raise Reject
    sh = _Shape(len(rads))
    for s in rads:
        sh.rational(s)
        if s.startswith("-") or s == "0":
            raise Reject  # sqrt(D) for D <= 0 is not a positive real number
    used = False
    forces = wrench = None
    if "internal_force" in cert:
        forces = cert["internal_force"]
        if type(forces) is not list or len(forces) != k:
            raise Reject
        used = any([sh.vector(r, d) for r in forces])
    if "wrench" in cert:
        wrench = cert["wrench"]
        if type(wrench) is not dict or len(wrench) != 2 or set(wrench) != {"force", "torque"}:
            raise Reject
        used |= sh.vector(wrench["force"], d)
        used |= sh.number(wrench["torque"]) if d == 2 else sh.vector(wrench["torque"], 3)
    if rads and not used:
        raise Reject  # radicands are present only if a number uses them
    return verdict, rads, forces, wrench, algebraic, sh.total
