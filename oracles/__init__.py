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
* ``conventions.DEXNET_WRENCH_NORM_THRESH`` (1e-3), ``conventions.FROGGER_L_BAR_CUTOFF``
  (1e-6), ``conventions.FROGGER_TOL_FCLOSURE`` (1e-5): the code-faithful conventions'
  settings, their tools' defaults (oracles/conventions/).

Each oracle and peer convention declares itself as data (`oracles.method.Method`:
name, approximation, the dimensions where it applies, tolerances, status map)
and is found through the ``closure.methods`` entry points (`oracles.registry`).
Importing this package imports no oracle: each module is imported when its
method, or the module itself (``oracles.socp``), is first used.
"""

import importlib

from . import registry
from .method import Method

__all__ = ["available", "get", "describe", "reset", "hull", "socp", "lp", "peers", "conventions", "TOLERANCES",
           "BINARY", "Method",
           "registry"]

_MODULES = ("hull", "socp", "lp", "peers", "conventions")

#: Every tolerance an oracle decides with: name -> why (the values are read from the modules, see
#: `TOLERANCES`). Each method names the ones it uses in ``Method.tolerances``.
_WHY = {
    "socp.BAND": "cone margin band: 100 x Clarabel's feasibility and gap tolerances",
    "lp.BAND": "cone margin band: 10 x HiGHS's primal/dual feasibility tolerance",
    "hull.BAND": "facet offset band, times max(1, largest wrench entry): qhull roundoff ~1e-15 x points",
    "socp.RANK_TOL": "relative singular value of a flat span: exact zeros round to ~1e-16",
    "hull.RANK_TOL": "relative singular value of a flat wrench set: exact zeros round to ~1e-16",
    "lp.MU_RESOLVED": "friction the float facet normals resolve (angle min(mu, 1/mu) >> 1e-16)",
    "peers.ON_HULL": "GraspIt!'s on-hull test: an exactly zero offset rounds to either sign",
    "peers.DEXNET_THRESHOLD": "Dex-Net's convention (its default), not a rounding tolerance",
    "conventions.DEXNET_WRENCH_NORM_THRESH": "Dex-Net's wrench_norm_thresh (its default), not a rounding tolerance",
    "conventions.FROGGER_L_BAR_CUTOFF": "FRoGGeR's l_bar_cutoff (its default), not a rounding tolerance",
    "conventions.FROGGER_TOL_FCLOSURE": "FRoGGeR's tol_fclosure, the success flag's tolerance (its default)",
}


def _tolerances() -> dict:
    """name -> (value, why), in the order of `_WHY`."""
    out = {}
    for key, why in _WHY.items():
        mod, _, attr = key.partition(".")
        out[key] = (getattr(importlib.import_module(f"{__name__}.{mod}"), attr), why)
    return out


def __getattr__(name):
    # the oracle modules (and what is read from them) are imported on first use
    if name in _MODULES:
        return importlib.import_module(f"{__name__}.{name}")
    if name == "TOLERANCES":
        return _tolerances()
    if name == "BINARY":
        #: oracles that only answer "force closure or not"
        return tuple(n for n in available() if describe(n).approximation == "binary")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def available() -> list[str]:
    """Names of closure's own oracles and peer conventions (the registry's built-in names)."""
    return list(registry.builtin_names())


def get(name: str) -> Method:
    """The oracle called `name` (see available()): a `Method`, called like ``closure.check``."""
    if name not in registry.BUILTIN:
        from closure.errors import InvalidArgument

        raise InvalidArgument(f"oracle is {name!r}: choose one of {', '.join(available())}")
    return registry.load(name)


def describe(name: str) -> Method:
    """The description of oracle `name` (the same object as `get`)."""
    return get(name)


def reset() -> None:
    """Forget state the oracles carry between calls (the compiled cvxpy models), so the next
    answers do not depend on earlier problems. Imports nothing that was not already used."""
    import sys

    socp = sys.modules.get(f"{__name__}.socp")
    if socp is not None:
        socp.clear_cache()
