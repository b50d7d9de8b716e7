"""The public entry point `check` (the independent checker `verify` is closure/verify.py)."""

from __future__ import annotations

import time

from closure.contact import as_grasp
from closure.errors import InvalidArgument, InvalidGrasp
from closure.result import Result
from closure.verdict import Verdict

__all__ = ["check", "check_once"]

METHODS = ("exact", "paper")


def check(points, normals=None, mu=None, *, method: str = "exact") -> Result:
    """Decide force closure of a grasp of k fingers (2 <= k <= 16), exactly, with a certificate.

    points, normals: (k, d) with d = 2 or 3, lists or arrays; normals point
    inward (the direction a finger pushes), any nonzero length. mu: one
    friction coefficient, or one per contact (>= 0). Or ``check(grasp)``
    with one `closure.Grasp` (validated when it was made) and normals and mu
    omitted: giving them beside a Grasp raises InvalidGrasp. Any other `method` raises
    InvalidArgument.

    method="exact" (default): the completed geometric algorithm; exact for
    the floats given, every result certified. method="paper": the paper's
    literal procedure (Li, Liu and Cai 2003), for comparison; uncertified;
    three contacts only. Grasps of k != 3 contacts: see `_check_k`.

    details["path"] says which way an exact result was reached: "batch" (the compiled batch
    kernel decided the grasp by its float filter and the float path proved the certificate:
    `closure.batch.single`; the first such call of a process loads the kernels, or compiles
    them once after an install, saying so on stderr) or "exact" (`closure.core.decide`, for
    every grasp the kernel leaves unsure, whose float certificate is declined, or without
    numba). The verdict is the same either way; only "exact" results carry the point test's
    "candidates" and "passing" and count their signs in details["filter"] and
    `closure.filter_stats` (docs/design.md, section 4, "The float path").
    """
    grasp = as_grasp(points, normals, mu)
    if grasp.k != 3:
        return _check_k(grasp, method)
    if method == "exact":
        return _exact(grasp, fast=True)
    if method == "paper":
        from closure.core.paper import decide_paper

        verdict, details = decide_paper(grasp)
        return Result(Verdict(verdict), False, None, "paper", details)
    raise InvalidArgument(f"method is {method!r}: choose one of {', '.join(map(repr, METHODS))}")


def _check_k(grasp, method: str) -> Result:
    """A grasp of k != 3 contacts (docs/design.md, section "The decision procedure"): planar ones in
    closure.core.planar_many, 3-D pairs in closure.core.pair, 3-D k >= 4 in closure.core.spatial_many."""
    if method == "paper":
        raise InvalidGrasp(
            f"method 'paper' is the paper's three-contact procedure; this grasp has {grasp.k} "
            "contacts: use method 'exact'"
        )
    if method != "exact":
        raise InvalidArgument(f"method is {method!r}: choose one of {', '.join(map(repr, METHODS))}")
    if grasp.dim == 2:
        from closure.core.planar_many import decide
    elif grasp.k == 2:
        from closure.core.pair import decide
    else:
        from closure.core.spatial_many import decide
    verdict, cert, details = decide(grasp)
    return Result(Verdict(verdict), True, cert, "exact", details)


def check_once(points, normals=None, mu=None, *, method: str = "exact") -> Result:
    """`check` for a process that decides one grasp (`closure check FILE`, `closure plot`): the same
    verdict and certificate contract, by `closure.core.decide` (details["path"] "exact") unless the
    compiled kernels are loaded already, since loading them (numba's import and the cached kernels,
    one to two seconds) costs far more than they save on one grasp."""
    from closure.batch.single import loaded

    grasp = as_grasp(points, normals, mu)
    if method != "exact" or grasp.k != 3 or loaded():
        return check(grasp, method=method)
    return _exact(grasp, fast=False)


def _exact(grasp, fast: bool) -> Result:
    """method="exact": the fast path (`closure.batch.single.check_one`) if asked and it answers, else
    `decide` with the float certificate tried first."""
    deferred = False
    if fast:
        from closure.batch.single import DEFER, check_one

        found = check_one(grasp)
        deferred = found is DEFER
        if found is not None and not deferred:
            verdict, cert, details = found
            return Result(Verdict(verdict), True, cert, "exact", details)
    from closure.batch.float_certificate import certificate_of
    from closure.core.decide import decide

    t = time.process_time()
    verdict, cert, details = decide(grasp, fast=certificate_of)
    if deferred:  # the kernels would compile: count what the exact path costs until that pays
        from closure.batch.single import charge

        charge(grasp.dim, time.process_time() - t)
    details["path"] = "exact"
    return Result(Verdict(verdict), True, cert, "exact", details)
