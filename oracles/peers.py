"""Peer conventions: how common tools decide force closure, reimplemented from
their published definitions (not their code), so users can see where those
conventions and certified truth part.

* ``graspit``: the origin inside the convex hull of the wrenches of an
  8-edge inscribed pyramid per contact, where an origin *on* the hull
  (offset 0) counts as force closure and a qhull failure counts as "not
  force closure" (GraspIt!'s epsilon-quality convention: a grasp is force
  closure when the quality is not negative). Both are questions about exact
  zeros, so they are asked with the hull oracle's tolerances, the same way
  on every CPU: an offset within ``ON_HULL`` (times `hull.band_scale`) of 0
  is on the hull, and a wrench set flat to within `hull.RANK_TOL` is one
  qhull cannot build a hull of (GraspIt!'s qhull call fails on it), so it
  is "not force closure" before qhull sees rounding noise as a dimension.
* ``dexnet``: force closure when the minimum-norm point of the convex hull
  of the wrenches (8-edge pyramids) is closer to the origin than 1e-3
  (Dex-Net's wrench-in-positive-span test with its default threshold).

Both answer only "force closure or not": the verdict is FORCE_CLOSURE or
NO_EQUILIBRIUM and ``details["binary"]`` is True; compare them with the
certified verdict on that question only. Neither is certified.
"""

from __future__ import annotations

import numpy as np
from scipy import sparse
from scipy.spatial import ConvexHull, QhullError

from closure.verdict import Verdict

from . import hull
from ._common import cone_edges, prepare, result, wrench_rows
from .method import CLARABEL_STATUSES, FAILED, SOLVED, Method

__all__ = ["graspit", "dexnet", "DEXNET_THRESHOLD", "ON_HULL", "DEXNET_STATUS_MAP", "GRASPIT", "DEXNET"]

EDGES = 8
DEXNET_THRESHOLD = 1e-3
#: |offset| within this (times hull.band_scale) is "on the hull": the hull oracle's band.
ON_HULL = hull.BAND
#: Clarabel's statuses of Dex-Net's min-norm QP: a solved or almost solved QP gives its distance;
#: any other status (or one not listed) is "not force closure"
DEXNET_STATUS_MAP = {**dict.fromkeys(CLARABEL_STATUSES, FAILED), "Solved": SOLVED, "AlmostSolved": SOLVED}


def graspit(points, normals, mu):
    P = prepare(points, normals, mu)
    W, _ = wrench_rows(P, cone_edges(P, EDGES, "inner"))
    scale = hull.band_scale(W)
    settings = {"edges": EDGES, "approximation": "inner", "on_hull_counts_as_fc": True,
                "on_hull_within": ON_HULL * scale, "rank_tol": hull.RANK_TOL,
                "qhull_error_means": "not force closure", "qhull_options": "Qt", **P.settings()}
    details = {"binary": True}
    sv = np.linalg.svd(W, compute_uv=False)
    rank = int(np.sum(sv > hull.RANK_TOL * sv[0])) if sv[0] > 0 else 0
    if rank < W.shape[1]:
        details["qhull_error"] = f"flat wrench set (rank {rank} of {W.shape[1]}): qhull cannot build its hull"
        return result(Verdict.NO_EQUILIBRIUM, "graspit", details, settings)
    try:
        hull_ = ConvexHull(W, qhull_options="Qt")
    except (QhullError, ValueError) as exc:
        details["qhull_error"] = " ".join(str(exc).split())[:200]
        return result(Verdict.NO_EQUILIBRIUM, "graspit", details, settings)
    top = float(hull_.equations[:, -1].max())
    details["max_offset"] = top
    fc = top <= ON_HULL * scale
    return result(Verdict.FORCE_CLOSURE if fc else Verdict.NO_EQUILIBRIUM, "graspit", details, settings)


def _min_norm(W):
    """min |W^T l| over l >= 0, sum l = 1 (Clarabel QP); the distance and status."""
    import clarabel

    k = W.shape[0]
    with np.errstate(over="ignore", invalid="ignore"):  # huge wrenches: an inf Gram, the solver fails
        Pm = sparse.csc_matrix(2.0 * W @ W.T)
    A = sparse.csc_matrix(np.vstack([np.ones((1, k)), -np.eye(k)]))
    b = np.r_[1.0, np.zeros(k)]
    s = clarabel.DefaultSettings()
    s.verbose = False
    sol = clarabel.DefaultSolver(sparse.triu(Pm).tocsc(), np.zeros(k), A, b,
                                 [clarabel.ZeroConeT(1), clarabel.NonnegativeConeT(k)], s).solve()
    lam = np.array(sol.x)
    return float(np.linalg.norm(W.T @ lam)), str(sol.status)


def dexnet(points, normals, mu):
    P = prepare(points, normals, mu)
    W, _ = wrench_rows(P, cone_edges(P, EDGES, "inner"))
    dist, status = _min_norm(W)
    settings = {"edges": EDGES, "approximation": "inner", "threshold": DEXNET_THRESHOLD, "solver": "clarabel QP",
                **P.settings()}
    details = {"binary": True, "min_norm": dist, "status": status}
    fc = DEXNET.outcome(status) == SOLVED and dist < DEXNET_THRESHOLD
    return result(Verdict.FORCE_CLOSURE if fc else Verdict.NO_EQUILIBRIUM, "dexnet", details, settings)


# both use inscribed 8-edge pyramids: in 3-D they may miss force closure (2-D cones are exact)
GRASPIT = Method("graspit", graspit, approximation="binary", dims=(3,), tolerances=("peers.ON_HULL", "hull.RANK_TOL"))
DEXNET = Method("dexnet", dexnet, approximation="binary", dims=(3,), tolerances=("peers.DEXNET_THRESHOLD",),
                status_map=DEXNET_STATUS_MAP)
