"""What a method is, as data: its name, what its answer may prove, its tolerances, its statuses.

A `Method` is a checker with the signature of `closure.check` plus the
description the harness classifies its answers by (`closure.testing.harness.relation`):

* ``approximation``: what the method's model of the friction cones is, in the
  dimensions ``dims`` where it differs from the true cones (elsewhere it is exact):
  ``"exact"`` (the true cones: only UNKNOWN may differ from the truth);
  ``"inner"`` (inscribed pyramids: its forces are true forces, so an answer
  weaker than the truth is expected); ``"outer"`` (circumscribed pyramids:
  what it rules out is ruled out, so a stronger answer is expected);
  ``"binary"`` (a convention answering only "force closure or not", compared on
  that question; in ``dims`` it may miss force closure).
* ``tolerances``: the names of the `oracles.TOLERANCES` entries it decides with.
* ``status_map``: solver status -> `SOLVED` (decide by the margin), `INFEASIBLE`
  (no admissible force: NO_EQUILIBRIUM) or `FAILED` (UNKNOWN). A closed set, as
  cvxpy's solver interfaces declare their STATUS_MAP: a status not in it is a
  failure (`Method.outcome`). Empty for a method without a solver status.

The registry (`oracles.registry`) finds methods through the ``closure.methods``
entry points; a plug-in package declares its own `Method` the same way.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

__all__ = ["Method", "APPROXIMATIONS", "SOLVED", "INFEASIBLE", "FAILED", "OUTCOMES"]

APPROXIMATIONS = ("exact", "inner", "outer", "binary")
#: what a solver status means to the method (see the module docstring)
SOLVED, INFEASIBLE, FAILED = "solved", "infeasible", "failed"
OUTCOMES = (SOLVED, INFEASIBLE, FAILED)
#: every status Clarabel's solver reports (its SolverStatus names); the status maps of the oracles
#: that call Clarabel start from "all failed" over this list and name the ones that decide
CLARABEL_STATUSES = ("Solved", "PrimalInfeasible", "DualInfeasible", "AlmostSolved", "AlmostPrimalInfeasible",
                     "AlmostDualInfeasible", "MaxIterations", "MaxTime", "NumericalError", "InsufficientProgress",
                     "CallbackTerminated", "Unsolved")


@dataclass(frozen=True)
class Method:
    """A checker ``run(points, normals, mu) -> closure.Result`` and its description."""

    name: str
    run: Callable = field(repr=False, compare=False)
    approximation: str = "exact"
    #: dimensions where `approximation` applies (a pyramid only approximates a 3-D cone)
    dims: tuple = ()
    tolerances: tuple = ()
    status_map: Mapping = field(default_factory=dict, compare=False)

    def __post_init__(self):
        if self.approximation not in APPROXIMATIONS:
            raise ValueError(f"approximation is {self.approximation!r}: choose one of {', '.join(APPROXIMATIONS)}")
        if not callable(self.run):
            raise ValueError(f"method {self.name!r}: run is not callable")
        bad = {k: v for k, v in self.status_map.items() if v not in OUTCOMES}
        if bad:
            raise ValueError(f"method {self.name!r}: status_map values must be among {', '.join(OUTCOMES)}: {bad}")
        object.__setattr__(self, "dims", tuple(self.dims))
        object.__setattr__(self, "tolerances", tuple(self.tolerances))
        object.__setattr__(self, "status_map", dict(self.status_map))  # a copy: the caller's dict may change

    def __call__(self, points, normals, mu, **settings):
        return self.run(points, normals, mu, **settings)

    def outcome(self, status) -> str:
        """SOLVED, INFEASIBLE or FAILED: a status outside the map is a failure."""
        return self.status_map.get(status, FAILED)

    def applies(self, dim) -> bool:
        """Whether the approximation (not the exact cones) is what answered in dimension `dim`."""
        return dim in self.dims
