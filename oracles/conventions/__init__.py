"""Peer conventions re-derived from each tool's published code, each at a named commit.

``oracles.peers`` holds the two conventions written from the tools' published definitions
(``graspit``, ``dexnet``: the tolerance-asked versions). This package follows the tools' code:

=========================  ==========================================  =====================
method                     what it follows                             module
=========================  ==========================================  =====================
``graspit-qhull``          GraspIt! L1 wrench space, qhull ``QJ``       `graspit`
``dexnet-qp``              Dex-Net ``force_closure_qp``                 `dexnet`
``dexnet-ferrari-canny``   Dex-Net ``ferrari_canny_L1`` > 0             `dexnet`
``dexnet-antipodal``       Dex-Net two-contact ``force_closure``        `dexnet`
``graspnet-soft``          graspnetAPI's soft-finger ``force_closure``  `graspnet`
``frogger-min-weight``     FRoGGeR min-weight LP and its success flag   `frogger`
``frogger-ferrari-canny``  FRoGGeR ``_ferrari_canny_L1`` >= 0           `frogger`
=========================  ==========================================  =====================

Each module's docstring says what the convention is, what it is not, the settings it records
and its closed set of statuses (``details["status"]``). All are binary (FORCE_CLOSURE or
NO_EQUILIBRIUM), never certified; an input the tool does not take (a planar grasp, a contact
count its test is not defined for) is UNKNOWN with the reason; where the tool itself stops (an
assertion, an uncaught qhull error) the convention raises `ToolError`.

`CONVENTIONS` describes each for the cause classifier (closure/testing/causes.py): the tool and
its source, the function giving the wrenches it decides from (rows, the peer's own pyramid),
``boundary`` (how an origin exactly on the hull of those wrenches is answered: ``on-hull``
counted as force closure, a ``threshold``, the ``joggle``, a ``tolerance``) and ``model``
(``point`` contacts, or ``soft`` fingers whose torsion columns the point-contact model lacks).
"""

from __future__ import annotations

from ._wrench import ToolError

__all__ = ["CONVENTIONS", "ToolError", "convention", "wrenches", "DEXNET_WRENCH_NORM_THRESH", "FROGGER_L_BAR_CUTOFF",
           "FROGGER_TOL_FCLOSURE"]

#: name -> (module, wrench function, boundary rule, contact model)
_TABLE = {
    "graspit-qhull": ("graspit", "wrenches", "joggle", "point"),
    "dexnet-qp": ("dexnet", "qp_wrenches", "threshold", "point"),
    "dexnet-ferrari-canny": ("dexnet", "ferrari_canny_wrenches", "threshold", "point"),
    "dexnet-antipodal": ("dexnet", None, "on-hull", "point"),
    "graspnet-soft": ("graspnet", "wrenches", "threshold", "soft"),
    "frogger-min-weight": ("frogger", "wrenches", "tolerance", "point"),
    "frogger-ferrari-canny": ("frogger", "wrenches", "on-hull", "point"),
}
#: the tolerances the conventions decide with (their tools' own settings, not rounding tolerances)
DEXNET_WRENCH_NORM_THRESH = 1e-3
FROGGER_L_BAR_CUTOFF = 1e-6
FROGGER_TOL_FCLOSURE = 1e-5


def _module(short):
    """The convention module `short`, imported on first use (scipy, Clarabel come with it)."""
    if short == "graspit":
        from . import graspit as m
    elif short == "dexnet":
        from . import dexnet as m
    elif short == "graspnet":
        from . import graspnet as m
    else:
        from . import frogger as m
    return m


def convention(name) -> dict:
    """{name, tool, source, boundary, model} of a convention (KeyError if not one of this package's)."""
    short, _, boundary, model = _TABLE[name]
    return {"name": name, "tool": short, "source": _module(short).SOURCE, "boundary": boundary, "model": model}


def wrenches(name, points, normals, mu):
    """The float wrench rows convention `name` decides from (None if it decides without a hull)."""
    short, fn, _, _ = _TABLE[name]
    return None if fn is None else getattr(_module(short), fn)(points, normals, mu)


CONVENTIONS = tuple(_TABLE)
