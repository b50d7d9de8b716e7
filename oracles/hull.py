"""Convex-hull oracle: is the origin strictly inside the hull of the primitive wrenches?

Salisbury and Roth / Mishra et al.: a grasp is in force closure iff the
origin lies strictly inside the convex hull of the contact wrenches of the
cones' edges. Any number of contacts k: the hull is of their k cones' edges
(2k wrenches in 2-D, m k in 3-D). In 2-D the cone has exactly two edges, so the test is exact
up to floating point; in 3-D each cone becomes an m-edge pyramid:
``approximation="inner"`` (inscribed: its force closure implies true force
closure) or ``"outer"`` (circumscribed: its lack of force closure implies the
grasp's).

Decision, with qhull (scipy.spatial.ConvexHull, unit facet normals,
``normal . x + offset <= 0`` inside): all offsets < -band means force
closure (the Ferrari-Canny L1 epsilon is then min(-offset)); some offset >
band means the origin is outside, so no equilibrium with forces in the
pyramids; anything within the band is UNKNOWN. The wrench set's rank is
checked before qhull; a set flat to within the rank tolerance is decided
inside its span: the origin outside its relative hull is NO_EQUILIBRIUM,
inside it UNKNOWN (floats cannot tell an exactly flat set, an equilibrium,
from a nearly flat one, which may be in force closure); wrenches on an affine hyperplane that misses the
origin (all forces pushing one way) are NO_EQUILIBRIUM by their distance. The input is never joggled (no ``QJ``); a
QhullError is UNKNOWN with qhull's message.
"""

from __future__ import annotations

from functools import partial

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from closure.verdict import Verdict

from ._common import cone_edges, option, prepare, result, wrench_rows
from .method import Method

__all__ = ["check", "BAND", "QHULL_OPTIONS", "band_scale", "INNER", "OUTER"]

#: Facet offsets within this distance of zero are UNKNOWN, times
#: max(1, the largest wrench entry) (`band_scale`): wrenches are O(1) for
#: mu <= 1 (unit normals, torques over the contacts' radius), where qhull's
#: roundoff is about 1e-15 times the number of points, but they grow with mu
#: and offsets (and their rounding) grow with them. An origin exactly on the
#: hull has offset 0 in exact arithmetic; its float sign is never used.
BAND = 1e-9
#: "Qt": triangulated output, so every facet has a unit normal and offset.
#: No "QJ": joggling perturbs the input and manufactures force closure.
QHULL_OPTIONS = "Qt"
#: relative singular-value threshold for the rank of the wrench set
RANK_TOL = 1e-10


_FLAT = ("the wrenches are flat to within the rank tolerance and the origin is inside their relative hull: "
         "force closure if they are not exactly flat, equilibrium if they are")


def band_scale(W) -> float:
    """The factor the band is multiplied by: max(1, largest |entry| of the wrenches)."""
    return max(1.0, float(np.max(np.abs(W))))


def _hull_offsets(points, options):
    hull = ConvexHull(points, qhull_options=options)
    return hull.equations[:, -1], len(hull.simplices)


def check(points, normals, mu, *, edges=8, approximation="inner", band=BAND, qhull_options=QHULL_OPTIONS, turn=0.0):
    """Hull test; same input as closure.check, result with verdict possibly UNKNOWN.

    turn: the pyramid's edges turned about each normal by this angle (radians; `cone_edges`).
    """
    P = prepare(points, normals, mu)
    option("edges", edges, integer=True, minimum=3)
    option("approximation", approximation, ("inner", "outer"))
    option("band", band, positive=True)
    if "QJ" in str(qhull_options):
        raise closure_error("qhull_options", qhull_options)
    settings = {"edges": edges if P.dim == 3 else 2, "approximation": approximation if P.dim == 3 else "exact",
                "band": band, "qhull_options": qhull_options, "rank_tol": RANK_TOL, **P.settings()}
    if turn:
        settings["turn"] = float(turn)
    name = f"hull-{approximation}"
    W, _ = wrench_rows(P, cone_edges(P, edges, approximation, turn))
    D = W.shape[1]
    scale = band_scale(W)
    settings["band_scale"] = scale
    band = band * scale
    sv = np.linalg.svd(W, compute_uv=False)
    rank = int(np.sum(sv > RANK_TOL * sv[0])) if sv.size and sv[0] > 0 else 0
    details = {"rank": rank, "wrench_space": D, "wrenches": int(W.shape[0]),
               "singular_values": [float(x) for x in sv]}
    if rank == D:
        pts, target = W, Verdict.FORCE_CLOSURE
    else:
        # flat: decide inside the span (never force closure)
        _, _, Vt = np.linalg.svd(W)
        pts, target = W @ Vt[:rank].T, Verdict.EQUILIBRIUM
        details["flat"] = True
    if rank == 0:
        return result(Verdict.UNKNOWN, name, details, settings, reason="wrench set is zero")
    # an affine hull of lower dimension than the span misses the origin
    centred = pts - pts.mean(axis=0)
    asv = np.linalg.svd(centred, compute_uv=False)
    arank = int(np.sum(asv > RANK_TOL * max(sv[0], 1e-300)))
    details["affine_rank"] = arank
    if arank < rank:
        _, _, Vt = np.linalg.svd(centred)
        normal = Vt[-1]
        dist = abs(float(pts[0] @ normal))
        details["affine_distance"] = dist
        if dist > band:
            return result(Verdict.NO_EQUILIBRIUM, name, details, settings)
        return result(Verdict.UNKNOWN, name, details, settings,
                      reason=f"wrenches on an affine hyperplane within {band:g} of the origin")
    if rank == 1:
        x = pts[:, 0]
        lo, hi = float(x.min()), float(x.max())
        details["offsets"] = [lo, -hi]
        if lo < -band and hi > band:
            return result(Verdict.UNKNOWN, name, details, settings, reason=_FLAT)
        if lo > band or hi < -band:
            return result(Verdict.NO_EQUILIBRIUM, name, details, settings)
        return result(Verdict.UNKNOWN, name, details, settings, reason="origin within band of a segment end")
    try:
        offsets, nfacets = _hull_offsets(pts, qhull_options)
    except (QhullError, ValueError) as exc:
        msg = " ".join(str(exc).split())[:300]
        return result(Verdict.UNKNOWN, name, details, settings, reason=f"qhull: {msg}")
    top = float(offsets.max())
    details.update({"facets": nfacets, "max_offset": top, "min_offset": float(offsets.min())})
    if top < -band:
        if target == Verdict.FORCE_CLOSURE:
            details["epsilon_l1"] = float(-top)
            return result(target, name, details, settings)
        return result(Verdict.UNKNOWN, name, details, settings, reason=_FLAT)
    if top > band:
        return result(Verdict.NO_EQUILIBRIUM, name, details, settings)
    return result(Verdict.UNKNOWN, name, details, settings,
                  reason=f"origin within {band:g} of a hull facet (max offset {top:.3g})")


def closure_error(name, value):
    from closure.errors import InvalidArgument

    return InvalidArgument(f"{name} is {value!r}: joggling (QJ) perturbs the input; closure's oracles never use it")


# the pyramids approximate the cones in 3-D only (2-D cones have exactly two edges); qhull has no status
INNER = Method("hull-inner", partial(check, approximation="inner"), approximation="inner", dims=(3,),
               tolerances=("hull.BAND", "hull.RANK_TOL"))
OUTER = Method("hull-outer", partial(check, approximation="outer"), approximation="outer", dims=(3,),
               tolerances=("hull.BAND", "hull.RANK_TOL"))
