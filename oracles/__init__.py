"""Independent cross-checks of closure (docs/design.md, section "Oracles and peer conventions").

Each oracle takes ``(points, normals, mu, **settings)`` like
``closure.check``, validates input the same way (closure.InvalidGrasp) and
returns a ``closure.Result`` whose verdict may be UNKNOWN (inside the
oracle's tolerance band, with the reason), whose ``details`` hold the raw
numbers (margins, statuses, iterations, facet offsets) and whose
``settings`` record every option and tolerance used.

Same answer on every CPU: no oracle decides from the float sign of a
quantity that is exactly zero in exact arithmetic (BLAS kernels with and
without FMA round such a zero to either sign). Each such decision is either
taken from exact data (the LP's facet sides are constructed, not tested;
normals, frames and torques are computed without BLAS) or compared with a
tolerance, inside which the answer is UNKNOWN. The tolerances, all in
`TOLERANCES` (name: (value, why)):

* ``socp.BAND``, ``lp.BAND`` (1e-6): cone margins within it are UNKNOWN;
  100 times the solvers' feasibility and gap tolerances.
* ``hull.BAND`` (1e-9, times max(1, largest wrench entry)): qhull facet
  offsets and affine distances within it are UNKNOWN; qhull's roundoff on
  O(1) wrenches is about 1e-15 times the number of points.
* ``socp.RANK_TOL``, ``hull.RANK_TOL`` (1e-10, relative to the largest
  singular value): an exactly rank-deficient wrench set has relative
  singular values near 1e-16; a set this close to flat is never called
  force closure.
* ``lp.MU_RESOLVED`` (1e-8 .. 1e8): friction its float facet normals
  resolve; outside it the LP answers UNKNOWN.
* ``peers.ON_HULL`` (= hull.BAND): GraspIt!'s "origin on the hull counts as
  force closure" asked with the hull's tolerance, not the offset's sign.
* ``peers.DEXNET_THRESHOLD`` (1e-3): Dex-Net's own convention, not a
  rounding tolerance.
"""

from functools import partial

from . import hull, lp, peers, socp

__all__ = ["available", "get", "hull", "socp", "lp", "peers", "TOLERANCES"]

_ORACLES = {
    "hull-inner": partial(hull.check, approximation="inner"),
    "hull-outer": partial(hull.check, approximation="outer"),
    "socp": partial(socp.check, path="direct"),
    "socp-cvxpy": partial(socp.check, path="cvxpy"),
    "lp": lp.check,
    "graspit": peers.graspit,
    "dexnet": peers.dexnet,
}

#: oracles that only answer "force closure or not"
BINARY = ("graspit", "dexnet")

#: Every tolerance an oracle decides with: name -> (value, why). See the module docstring.
TOLERANCES = {
    "socp.BAND": (socp.BAND, "cone margin band: 100 x Clarabel's feasibility and gap tolerances"),
    "lp.BAND": (lp.BAND, "cone margin band: 10 x HiGHS's primal/dual feasibility tolerance"),
    "hull.BAND": (hull.BAND, "facet offset band, times max(1, largest wrench entry): qhull roundoff ~1e-15 x points"),
    "socp.RANK_TOL": (socp.RANK_TOL, "relative singular value of a flat span: exact zeros round to ~1e-16"),
    "hull.RANK_TOL": (hull.RANK_TOL, "relative singular value of a flat wrench set: exact zeros round to ~1e-16"),
    "lp.MU_RESOLVED": (lp.MU_RESOLVED, "friction the float facet normals resolve (angle min(mu, 1/mu) >> 1e-16)"),
    "peers.ON_HULL": (peers.ON_HULL, "GraspIt!'s on-hull test: an exactly zero offset rounds to either sign"),
    "peers.DEXNET_THRESHOLD": (peers.DEXNET_THRESHOLD, "Dex-Net's convention (its default), not a rounding tolerance"),
}


def available() -> list[str]:
    """Names of the oracles, for the harness."""
    return list(_ORACLES)


def get(name: str):
    """The oracle called `name` (see available())."""
    from closure.errors import InvalidGrasp

    try:
        return _ORACLES[name]
    except KeyError:
        raise InvalidGrasp(f"oracle is {name!r}: choose one of {', '.join(_ORACLES)}") from None
