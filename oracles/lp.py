"""LP oracle: the cone-margin problem of `oracles.socp` over linearised cones (HiGHS).

Each friction cone becomes the pyramid of its m edges (3-D; in 2-D the two
edges are exact), inscribed by default: the margin constraints are
``h . f_i >= t`` for the unit inward normals h of the pyramid's facets, and
``T f_i = 0, n . f_i >= t`` for a frictionless contact. scipy's HiGHS
statuses are mapped into a closed set: 0 decides by the band, 2
(infeasible) is NO_EQUILIBRIUM, anything else is UNKNOWN with the status.
An inscribed pyramid's positive margin proves a strictly interior force of
the true cone; a non-positive one may just be the linearisation, which the
harness classifies as expected when the true margin is small.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import linprog

from closure.verdict import Verdict

from ._common import certify_forces, certify_wrench, cone_edges, grasp_matrix, option, prepare, result
from .socp import _RANK, _span_rank

__all__ = ["check", "BAND"]

#: HiGHS's primal/dual feasibility tolerance is 1e-7; margins within 1e-6 are UNKNOWN.
BAND = 1e-6
STATUS = {0: "optimal", 1: "iteration limit", 2: "infeasible", 3: "unbounded", 4: "numerical difficulties"}


def _facets(P, i, edges, approximation):
    """Unit inward facet normals of contact i's (pyramidal) cone."""
    E = cone_edges(P, edges, approximation)[i]
    nh = P.units[i]
    if P.dim == 2:
        out = []
        for e in E:
            h = np.array([-e[1], e[0]])
            if h @ nh < 0:
                h = -h
            # the inward side of edge e faces the other edge
            other = E[1] if e is E[0] else E[0]
            if h @ other < 0:
                h = -h
            out.append(h / np.linalg.norm(h))
        return out
    out = []
    m = len(E)
    for a in range(m):
        h = np.cross(E[a], E[(a + 1) % m])
        if h @ nh < 0:
            h = -h
        out.append(h / np.linalg.norm(h))
    return out


def check(points, normals, mu, *, edges=8, approximation="inner", band=BAND):
    P = prepare(points, normals, mu)
    option("edges", edges, integer=True, minimum=3)
    option("approximation", approximation, ("inner", "outer"))
    option("band", band, positive=True)
    d = P.dim
    nv = 3 * d + 1
    G = grasp_matrix(P)
    D = G.shape[0]
    A_eq = [np.r_[G[r], 0.0] for r in range(D)]
    b_eq = [0.0] * D
    norm = np.zeros(nv)
    A_ub, b_ub = [], []
    for i in range(3):
        sl = slice(i * d, (i + 1) * d)
        norm[sl] = P.units[i]
        if float(P.grasp.mu[i]) == 0.0:
            for trow in P.frame(i):
                r = np.zeros(nv)
                r[sl] = trow
                A_eq.append(r)
                b_eq.append(0.0)
            hs = [P.units[i]]
        else:
            hs = _facets(P, i, edges, approximation)
        for h in hs:  # t - h.f <= 0
            r = np.zeros(nv)
            r[sl] = -h
            r[-1] = 1.0
            A_ub.append(r)
            b_ub.append(0.0)
    A_eq.append(norm)
    b_eq.append(1.0)
    c = np.zeros(nv)
    c[-1] = -1.0
    res = linprog(c, A_ub=np.array(A_ub), b_ub=b_ub, A_eq=np.array(A_eq), b_eq=b_eq,
                  bounds=[(None, None)] * (nv - 1) + [(None, 1.0)], method="highs")
    status = STATUS.get(res.status, f"status {res.status}")
    rank = _span_rank(P)
    settings = {"edges": edges if d == 3 else 2, "approximation": approximation if d == 3 else "exact",
                "band": band, "solver": "scipy.optimize.linprog(method='highs')", **P.settings()}
    details = {"status": status, "iterations": int(getattr(res, "nit", 0) or 0), "span_rank": rank}
    if res.status == 2:
        return result(Verdict.NO_EQUILIBRIUM, "lp", details, settings)
    if res.status != 0:
        return result(Verdict.UNKNOWN, "lp", details, settings, reason=f"HiGHS: {status}")
    margin = float(res.x[-1])
    details["margin"] = margin
    if margin > band:
        if rank == D:
            cert = certify_forces(P, res.x[:-1].reshape(3, d), Verdict.FORCE_CLOSURE)
            return result(Verdict.FORCE_CLOSURE, "lp", details, settings, certificate=cert)
        return result(Verdict.UNKNOWN, "lp", details, settings, reason=_RANK)
    if margin < -band:
        w = getattr(getattr(res, "eqlin", None), "marginals", None)
        cert = certify_wrench(P, np.asarray(w)[:D]) if w is not None else None
        return result(Verdict.NO_EQUILIBRIUM, "lp", details, settings, certificate=cert)
    return result(Verdict.UNKNOWN, "lp", details, settings, reason=f"margin {margin:.3g} within band {band:g}")
