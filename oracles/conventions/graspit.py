"""GraspIt!'s force-closure test and epsilon quality, as its code computes them.

Follows graspit-simulator/graspit at commit 83a6d4c5e0ccbcda9fa59cea17afbe6f096df785
(2020-07-10): src/contact/contact.cpp (the contact frame, `wrenchFromFrictionEdge`),
src/contact/pointContact.cpp (8 friction edges), src/gws.cpp (`L1GWS::build`,
`buildHyperplanesFromWrenches`, `computeHyperplaneMetrics`), src/quality/qualEpsilon.cpp.

What it is (``graspit-qhull``):

* the frame: t_x = n x (1, 0, 0) normalised, or n x (0, 0, 1) when |n . x| > 1 - 1e-9
  (MACHINE_ZERO); t_y = n x t_x normalised;
* the 8 friction edges of a point contact with friction: force n + mu (cos a t_x + sin a t_y),
  a = 2 pi j / 8 (an ellipsoid of eccentricities 1, latitude 0); a frictionless contact has the
  same 8 edges with mu = 0, that is 8 copies of n (GraspIt! keeps them);
* torques (p_i - CoG) x f divided by the object's maximum radius (`getMaxRadius`, the largest
  distance of a vertex from the CoG); without an object, ``center`` and ``max_radius`` (default:
  the contacts' centroid and their largest distance from it) stand for them;
* the L1 grasp wrench space: the convex hull of all the edge wrenches, built by qhull with
  GraspIt!'s options ``Pp n Qx QJ C-0.0001``: joggled input (QJ, the default joggle of
  qhull's `qh_detjoggle`) with exact pre-merges (Qx) and a centrum pre-merge of 1e-4;
* force closure when no facet has a positive offset (`computeHyperplaneMetrics`: an offset of
  exactly 0 counts as force closure), and the epsilon quality: the least -offset over the
  facets, -1 when some offset is positive or no hull was built (`QualEpsilon::evaluate`);
* a qhull error (its setjmp exit) clears the wrench space: not force closure, epsilon -1.

The joggle moves every coordinate by a random amount of about 1e-11 relative; where the origin
is exactly on the hull (an equilibrium of the pyramid) the joggle may decide the answer (the
cause classifier calls it so only where another seed answers otherwise; elsewhere qhull's
rounded offsets decide). qhull's joggle draws from its own generator seeded with ``seed`` (GraspIt! passes no
`QR`, so qhull's default seed 1 is used); any other seed is passed as ``QR-seed``, which seeds
the joggle without rotating the input. ``details["seed"]`` records it.

What it is not: GraspIt!'s qhull (2012.1, built with its own flags) but scipy's bundled qhull
with the same options, whose checks are newer: a frictionless contact's eight equal wrenches,
pre-merged, stop it with a topology error (QH6227), which becomes "not force closure" here as
any qhull error does in GraspIt!, where qhull 2012.1 may build a hull instead; the wrenches are
computed here without BLAS, so an offset within the joggle of 0 may differ from GraspIt!'s own
build. scipy's ConvexHull always adds ``Qt`` and ``i`` (``settings["scipy_adds"]``): with the
C-0.0001 pre-merge, merged facets are triangulated, so ``details["facets"]`` is not GraspIt!'s
`numHyperPlanes` (the offsets, and so the verdict, are those of the merged facets). A hull with
no facets gives epsilon -1 here; GraspIt!'s `QualEpsilon::evaluate` returns DBL_MAX for an
empty, non-NULL plane list (unreachable in practice). Planar grasps are declined (UNKNOWN): GraspIt!
builds 6-D wrench spaces for 3-D bodies. No gravity, no L-infinity wrench space.

Statuses (closed): ``no-positive-offset`` (force closure), ``positive-offset``,
``qhull-error``, ``no-hyperplanes``, ``planar`` (declined).
"""

from __future__ import annotations

import numpy as np
import scipy
from scipy.spatial import ConvexHull, QhullError

from .._common import option
from ..method import Method
from ._wrench import binary, contacts, cross, decline, edges, norm, wrench_rows

__all__ = ["check", "wrenches", "frame", "METHOD", "QHULL_OPTIONS", "EDGES", "MACHINE_ZERO", "STATUSES",
           "SOURCE"]

SOURCE = {"repo": "graspit-simulator/graspit", "commit": "83a6d4c5e0ccbcda9fa59cea17afbe6f096df785",
          "files": ["src/contact/contact.cpp", "src/contact/pointContact.cpp", "src/gws.cpp",
                    "src/quality/qualEpsilon.cpp"]}
QHULL_OPTIONS = "Pp n Qx QJ C-0.0001"
EDGES = 8
MACHINE_ZERO = 1.0e-9
STATUSES = ("no-positive-offset", "positive-offset", "qhull-error", "no-hyperplanes", "planar")


def frame(units):
    """GraspIt!'s contact frame (`Contact::Contact`): t_x, t_y, each (k, 3)."""
    x = np.array([1.0, 0.0, 0.0])
    z = np.array([0.0, 0.0, 1.0])
    along_x = np.abs(units[:, 0]) > 1.0 - MACHINE_ZERO
    tx = cross(units, np.where(along_x[:, None], z, x))
    tx = tx / norm(tx)[:, None]
    ty = cross(units, tx)
    return tx, ty / norm(ty)[:, None]


def _moment(C, center, max_radius):
    c = C.centroid() if center is None else np.asarray(center, dtype=float)
    if max_radius is None:
        max_radius = float(np.max(norm(C.points - c)))
        if not max_radius > 0:
            max_radius = 1.0
    return c, float(max_radius)


def wrenches(points, normals, mu, *, center=None, max_radius=None, C=None):
    """(8 k, 6) edge wrenches of the L1 grasp wrench space, contact-major."""
    C = C or contacts(points, normals, mu)
    c, r = _moment(C, center, max_radius)
    tx, ty = frame(C.units)
    return wrench_rows(C.points, c, edges(C.units, tx, ty, C.mu, EDGES), 1.0 / r)


def check(points, normals, mu, *, seed=1, center=None, max_radius=None):
    C = contacts(points, normals, mu)
    option("seed", seed, integer=True, minimum=1)
    if max_radius is not None:
        option("max_radius", max_radius, positive=True)
    opts = QHULL_OPTIONS + ("" if seed == 1 else f" QR-{seed}")
    settings = {"tool": "GraspIt!", "commit": SOURCE["commit"], "edges": EDGES, "qhull_options": opts,
                "scipy_adds": "Qt i", "seed": seed, "qhull": f"scipy {scipy.__version__}'s qhull",
                "offset_zero_counts_as_fc": True, "qhull_error_means": "not force closure",
                "max_radius": max_radius, "center": center}
    if C.dim != 3:
        return decline("graspit-qhull", "planar", "GraspIt! builds 6-D wrench spaces of 3-D grasps", settings)
    c, r = _moment(C, center, max_radius)
    settings.update(center=[float(x) for x in c], max_radius=r)
    W = wrenches(points, normals, mu, center=c, max_radius=r, C=C)
    try:
        hull = ConvexHull(W, qhull_options=opts)
    except (QhullError, ValueError) as exc:
        return binary(False, "graspit-qhull", {"status": "qhull-error", "epsilon": -1.0, "seed": seed,
                                               "qhull_error": " ".join(str(exc).split())[:200]}, settings)
    offsets = hull.equations[:, -1]
    if len(offsets) == 0:
        return binary(False, "graspit-qhull", {"status": "no-hyperplanes", "epsilon": -1.0, "seed": seed}, settings)
    top = float(offsets.max())
    fc = not top > 0  # computeHyperplaneMetrics: a positive offset, and only that, breaks force closure
    eps = float((-offsets).min()) if fc else -1.0
    details = {"status": "no-positive-offset" if fc else "positive-offset", "epsilon": eps, "max_offset": top,
               "facets": int(len(offsets)), "seed": seed}
    return binary(fc, "graspit-qhull", details, settings)


METHOD = Method("graspit-qhull", check, approximation="binary", dims=(3,), tolerances=())
