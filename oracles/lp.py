"""LP oracle: the cone-margin problem of `oracles.socp` over linearised cones (HiGHS).

Each of the k friction cones becomes the pyramid of its m edges (3-D; in 2-D the two
edges are exact), inscribed by default: the margin constraints are
``h . f_i >= t`` for the unit inward normals h of the pyramid's facets, and
``T f_i = 0, n . f_i >= t`` for a frictionless contact. scipy's HiGHS
statuses are mapped into a closed set: 0 decides by the band, 2
(infeasible) is NO_EQUILIBRIUM, anything else is UNKNOWN with the status.
The facet normals are constructed inward (`_facets`), never chosen by the
sign of a rounded dot product; a friction coefficient too small or too
large for float facet normals to resolve (`MU_RESOLVED`) is UNKNOWN.
An inscribed pyramid's positive margin proves a strictly interior force of
the true cone; a non-positive one may just be the linearisation, which the
harness classifies as expected when the true margin is small.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import linprog

from closure.verdict import Verdict

from ._common import (
    FLAT_SPAN,
    certify_forces,
    certify_wrench,
    grasp_matrix,
    option,
    prepare,
    result,
    span_rank,
    unit_rows,
)
from .method import FAILED, INFEASIBLE, SOLVED, Method

__all__ = ["check", "BAND", "MU_RESOLVED", "STATUS", "STATUS_MAP", "METHOD"]

#: HiGHS's primal/dual feasibility tolerance is 1e-7; margins within 1e-6 are UNKNOWN.
BAND = 1e-6
#: Friction coefficients the float facet normals resolve. A facet normal is
#: mu n -+ t (2-D; 3-D alike), a unit vector within an angle of about
#: min(mu, 1/mu) of -+t or n; rounding moves it by about 1e-16, so outside
#: this range the LP's cone could lie on the wrong side of its true facets
#: by more than its own width. Such a grasp is UNKNOWN.
MU_RESOLVED = (1e-8, 1e8)
#: scipy's HiGHS status codes, by name
STATUS = {0: "optimal", 1: "iteration limit", 2: "infeasible", 3: "unbounded", 4: "numerical difficulties"}
#: optimal decides by the band, infeasible is NO_EQUILIBRIUM, the rest (and any other code) UNKNOWN
STATUS_MAP = {"optimal": SOLVED, "iteration limit": FAILED, "infeasible": INFEASIBLE, "unbounded": FAILED,
              "numerical difficulties": FAILED}


def _facets(P, i, edges, approximation):
    """Unit inward facet normals of contact i's cone (mu_i > 0), as a list of (d,) arrays.

    Each normal is built from the cone's own data, so which side is inward is
    never read off the float sign of a dot product (for 2-D edge 0 that dot
    product is exactly zero, and its rounding depends on the BLAS kernel).
    With unit normal n and frame T (`Prepared.frame`, right-handed in 3-D):

    * 2-D: edges e0 = n + mu t, e1 = n - mu t (t = T[0]); the inward normals
      are mu n - t (zero on e0, 2 mu on e1) and mu n + t (zero on e1,
      2 mu on e0).
    * 3-D: edges e_a = n + r u_a, u_a = cos(a th) T[0] + sin(a th) T[1],
      th = 2 pi / m; the facet through e_a, e_(a+1) has the inward normal
      e_a x e_(a+1) = r (n x (u_(a+1) - u_a) + r sin(th) n), positive on
      n and on every other edge since 0 < th < pi. It is evaluated in that
      form, with no cancellation in its n-component r sin(th), which stays
      positive as long as it exceeds the rounding of the tangential part
      (about 1e-16): `MU_RESOLVED` keeps mu well inside that.

    A frictionless contact (mu = 0) is a ray, not a cone with facets: the
    caller writes ``T f = 0, n . f >= t`` for it instead.
    """
    mu = float(P.grasp.mu[i])
    if mu == 0.0:
        raise ValueError(f"contact {i} is frictionless: its cone is the ray n, it has no facets")
    nh, T = P.units[i], P.frame(i)
    if P.dim == 2:
        hs = [mu * nh - T[0], mu * nh + T[0]]
    else:
        r = mu if approximation == "inner" else mu / math.cos(math.pi / edges)
        ang = 2 * math.pi * np.arange(edges + 1) / edges
        U = np.cos(ang)[:, None] * T[0] + np.sin(ang)[:, None] * T[1]  # u_0 .. u_m (u_m = u_0)
        U[-1] = U[0]
        s = math.sin(2 * math.pi / edges)
        hs = [np.cross(nh, U[a + 1] - U[a]) + (r * s) * nh for a in range(edges)]
    return list(unit_rows(np.array(hs)))


def check(points, normals, mu, *, edges=8, approximation="inner", band=BAND):
    P = prepare(points, normals, mu)
    option("edges", edges, integer=True, minimum=3)
    option("approximation", approximation, ("inner", "outer"))
    option("band", band, positive=True)
    d = P.dim
    settings = {"edges": edges if d == 3 else 2, "approximation": approximation if d == 3 else "exact",
                "band": band, "mu_resolved": list(MU_RESOLVED), "solver": "scipy.optimize.linprog(method='highs')",
                **P.settings()}
    lo, hi = MU_RESOLVED
    for i, m in enumerate(float(x) for x in P.grasp.mu):
        if m != 0.0 and not lo <= m <= hi:
            return result(Verdict.UNKNOWN, "lp", {"status": "not solved"}, settings,
                          reason=f"mu[{i}] is {m!r}, outside {lo:g} .. {hi:g}: the float facet normals "
                                 "cannot resolve that cone (use the socp oracle)")
    nv = P.k * d + 1
    G = grasp_matrix(P)
    D = G.shape[0]
    A_eq = [np.r_[G[r], 0.0] for r in range(D)]
    b_eq = [0.0] * D
    norm = np.zeros(nv)
    A_ub, b_ub = [], []
    for i in range(P.k):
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
    rank = span_rank(P)
    details = {"status": status, "iterations": int(getattr(res, "nit", 0) or 0), "span_rank": rank}
    outcome = METHOD.outcome(status)
    if outcome == INFEASIBLE:
        return result(Verdict.NO_EQUILIBRIUM, "lp", details, settings)
    if outcome != SOLVED:
        return result(Verdict.UNKNOWN, "lp", details, settings, reason=f"HiGHS: {status}")
    margin = float(res.x[-1])
    details["margin"] = margin
    if margin > band:
        if rank == D:
            cert = certify_forces(P, res.x[:-1].reshape(P.k, d), Verdict.FORCE_CLOSURE)
            return result(Verdict.FORCE_CLOSURE, "lp", details, settings, certificate=cert)
        return result(Verdict.UNKNOWN, "lp", details, settings, reason=FLAT_SPAN)
    if margin < -band:
        w = getattr(getattr(res, "eqlin", None), "marginals", None)
        cert = certify_wrench(P, np.asarray(w)[:D]) if w is not None else None
        return result(Verdict.NO_EQUILIBRIUM, "lp", details, settings, certificate=cert)
    return result(Verdict.UNKNOWN, "lp", details, settings, reason=f"margin {margin:.3g} within band {band:g}")


# inscribed pyramids in 3-D (2-D cones have exactly two edges); its span rank uses socp's tolerance
METHOD = Method("lp", check, approximation="inner", dims=(3,),
                tolerances=("lp.BAND", "lp.MU_RESOLVED", "socp.RANK_TOL"), status_map=STATUS_MAP)
