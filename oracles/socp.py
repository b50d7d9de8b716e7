"""SOCP oracle: the largest cone margin of an internal force, over the exact cones.

    maximise t  subject to  G f = 0,  sum_i n_i . f_i = 1,  t <= 1,
                            mu_i (n_i . f_i) - t >= |f_i - (n_i . f_i) n_i|   (mu_i > 0)
                            f_i = (n_i . f_i) n_i,  n_i . f_i >= t             (mu_i = 0)

for i = 1 .. k (any number of contacts), with unit normals n_i and moments
about the contacts' centroid divided by their radius. Every nonzero admissible force has a positive normal sum, so
the normalisation loses nothing. ``t > band`` means an internal force in
the relative interior of every cone: FORCE_CLOSURE when G maps the cones'
span onto the wrench space (numerical rank, `RANK_TOL`), else UNKNOWN (an
exactly rank-deficient grasp, an equilibrium, and a nearly rank-deficient
one, possibly in force closure, look alike in floats); ``t < -band`` means no
equilibrium; ``|t| <= band`` is UNKNOWN (exact two-finger equilibria put
t = 0 on many box grasps). The band is tied to the solver's tolerances
(`BAND`).

Two paths solve the same problem: ``path="direct"`` builds Clarabel's conic
data itself (A z + s = b, s in zero x nonnegative x second-order cones);
``path="cvxpy"`` uses a cvxpy model compiled once per shape (DPP: the grasp
enters as parameters) and re-solved with Clarabel. Clarabel's statuses are
mapped into a closed set: Solved decides by the band, PrimalInfeasible is
NO_EQUILIBRIUM (no internal force has a positive normal sum), everything
else (AlmostSolved, MaxIterations, NumericalError, ...) is UNKNOWN with the
status named. The solver's forces, projected exactly onto G f = 0, or its
dual wrench, rounded to rationals, are offered to closure.verify; the result
is certified only if they pass.
"""

from __future__ import annotations

import warnings
from functools import partial

import numpy as np
from scipy import sparse

from closure.verdict import Verdict

from . import _common
from ._common import FLAT_SPAN, certify_forces, certify_wrench, grasp_matrix, option, prepare, result, span_rank
from .method import CLARABEL_STATUSES, FAILED, INFEASIBLE, SOLVED, Method

__all__ = ["check", "BAND", "SETTINGS", "STATUS_MAP", "CVXPY_STATUS", "clear_cache", "METHOD", "METHOD_CVXPY"]

#: Clarabel settings used (its defaults, written out so results record them).
SETTINGS = {"tol_gap_abs": 1e-8, "tol_gap_rel": 1e-8, "tol_feas": 1e-8, "max_iter": 200}
#: |t| below this is UNKNOWN: 100 times the feasibility and gap tolerances,
#: so a margin the solver could have produced by its own slack never decides.
BAND = 1e-6
#: Relative singular-value threshold of the cones' span rank (`_common.span_rank`): an exactly
#: rank-deficient span has relative singular values near 1e-16; 1e-10 leaves six orders for rounding,
#: and a span nearer to flat than that is UNKNOWN (`_common.FLAT_SPAN`), never decided.
RANK_TOL = _common.SPAN_RANK_TOL

#: Clarabel's statuses (every one its solver reports): Solved decides by the band, PrimalInfeasible
#: is NO_EQUILIBRIUM, the rest are UNKNOWN; a status not listed is a failure too.
STATUS_MAP = {**dict.fromkeys(CLARABEL_STATUSES, FAILED), "Solved": SOLVED, "PrimalInfeasible": INFEASIBLE}
#: cvxpy's statuses named as Clarabel's, so both paths record and map the same names
#: (any other is recorded as "cvxpy:<status>", a failure)
CVXPY_STATUS = {"optimal": "Solved", "infeasible": "PrimalInfeasible", "optimal_inaccurate": "AlmostSolved",
                "infeasible_inaccurate": "AlmostPrimalInfeasible", "unbounded": "DualInfeasible",
                "unbounded_inaccurate": "AlmostDualInfeasible"}


def _conic_data(P):
    """Clarabel data for z = (f_1, ..., f_k, t); minimise -t."""
    import clarabel

    d = P.dim
    nv = P.k * d + 1
    G = grasp_matrix(P)
    D = G.shape[0]
    zero = [np.r_[G[r], 0.0] for r in range(D)]
    zb = [0.0] * D
    norm = np.zeros(nv)
    nonneg, nb, socs = [], [], []
    for i in range(P.k):
        nh, T, mu = P.units[i], P.frame(i), float(P.grasp.mu[i])
        sl = slice(i * d, (i + 1) * d)
        norm[sl] = nh
        if mu == 0.0:
            for trow in T:
                r = np.zeros(nv)
                r[sl] = trow
                zero.append(r)
                zb.append(0.0)
            r = np.zeros(nv)
            r[sl] = -nh
            r[-1] = 1.0
            nonneg.append(r)
            nb.append(0.0)
            continue
        head = np.zeros(nv)
        head[sl] = -mu * nh
        head[-1] = 1.0
        block = [head]
        for trow in T:
            r = np.zeros(nv)
            r[sl] = -trow
            block.append(r)
        socs.append(block)
    zero.append(norm)
    zb.append(1.0)
    cap = np.zeros(nv)
    cap[-1] = 1.0
    nonneg.append(cap)
    nb.append(1.0)
    rows = zero + nonneg + [r for block in socs for r in block]
    A = sparse.csc_matrix(np.array(rows))
    b = np.array(zb + nb + [0.0] * sum(len(bl) for bl in socs))
    cones = [clarabel.ZeroConeT(len(zero)), clarabel.NonnegativeConeT(len(nonneg))]
    cones += [clarabel.SecondOrderConeT(len(bl)) for bl in socs]
    q = np.zeros(nv)
    q[-1] = -1.0
    return q, A, b, cones, D


def _solve_direct(P, settings):
    import clarabel

    q, A, b, cones, D = _conic_data(P)
    s = clarabel.DefaultSettings()
    s.verbose = False
    for k, v in settings.items():
        setattr(s, k, v)
    n = A.shape[1]
    solver = clarabel.DefaultSolver(sparse.csc_matrix((n, n)), q, A, b, cones, s)
    sol = solver.solve()
    status = str(sol.status)
    x = np.array(sol.x)
    z = np.array(sol.z)
    return status, x, z[:D], int(sol.iterations)


_CVXPY_CACHE: dict = {}


def clear_cache() -> None:
    """Drop the compiled cvxpy models. A model carries state between solves (margins move by
    ~1e-13 with the order of earlier problems): clear it for answers that do not depend on it."""
    _CVXPY_CACHE.clear()


def _cvxpy_model(d, frictionless):
    """A DPP model per (dimension, which contacts are frictionless), compiled once; the length of
    `frictionless` is the number of contacts, so each k has its own models."""
    import cvxpy as cp

    key = (d, frictionless)
    if key in _CVXPY_CACHE:
        return _CVXPY_CACHE[key]
    md = 1 if d == 2 else 3
    k = len(frictionless)
    f = [cp.Variable(d) for _ in range(k)]
    t = cp.Variable()
    nh = [cp.Parameter(d) for _ in range(k)]
    a = [cp.Parameter(d) for _ in range(k)]  # mu_i n_i
    T = [cp.Parameter((d - 1, d)) for _ in range(k)]
    M = [cp.Parameter((md, d)) for _ in range(k)]
    balance = [sum(f) == 0, sum(M[i] @ f[i] for i in range(k)) == 0]
    cons = balance + [sum(nh[i] @ f[i] for i in range(k)) == 1, t <= 1]
    for i in range(k):
        if frictionless[i]:
            cons += [T[i] @ f[i] == 0, nh[i] @ f[i] >= t]
        else:
            cons.append(cp.SOC(a[i] @ f[i] - t, T[i] @ f[i]))
    prob = cp.Problem(cp.Maximize(t), cons)
    model = (prob, f, t, nh, a, T, M, balance)
    _CVXPY_CACHE[key] = model
    return model


def _solve_cvxpy(P, settings, fresh=False):
    import cvxpy as cp

    d = P.dim
    frictionless = tuple(float(m) == 0.0 for m in P.grasp.mu)
    if fresh:
        _CVXPY_CACHE.pop((d, frictionless), None)
    prob, f, t, nh, a, T, M, balance = _cvxpy_model(d, frictionless)
    for i in range(P.k):
        nh[i].value = P.units[i]
        a[i].value = float(P.grasp.mu[i]) * P.units[i]
        T[i].value = P.frame(i)
        M[i].value = P.torque_rows(i)
    try:
        with warnings.catch_warnings():
            # cvxpy warns on inaccurate solutions; the status (AlmostSolved, ...) is recorded instead
            warnings.simplefilter("ignore", UserWarning)
            prob.solve(solver=cp.CLARABEL, **settings)
    except cp.error.SolverError as exc:
        return f"SolverError: {exc}", None, None, 0
    if fresh:
        _CVXPY_CACHE.pop((d, frictionless), None)
    status = CVXPY_STATUS.get(prob.status, f"cvxpy:{prob.status}")
    x = None
    if f[0].value is not None:
        x = np.r_[np.concatenate([fi.value for fi in f]), t.value]
    w = None
    if balance[0].dual_value is not None:
        w = np.r_[np.atleast_1d(balance[0].dual_value), np.atleast_1d(balance[1].dual_value)]
    iters = prob.solver_stats.num_iters if prob.solver_stats else 0
    return status, x, w, int(iters or 0)


def check(points, normals, mu, *, band=BAND, path="direct", solver_settings=None):
    """SOCP test; same input as closure.check; verdict possibly UNKNOWN."""
    P = prepare(points, normals, mu)
    option("band", band, positive=True)
    option("path", path, ("direct", "cvxpy", "cvxpy-fresh"))
    settings = dict(SETTINGS)
    if solver_settings:
        settings.update(solver_settings)
    rank = span_rank(P)
    D = 3 if P.dim == 2 else 6
    rec = {"band": band, "path": path, "clarabel": settings, "rank_tol": RANK_TOL, **P.settings()}
    name = "socp" if path == "direct" else "socp-cvxpy"
    if path == "direct":
        status, x, w, iters = _solve_direct(P, settings)
    else:
        status, x, w, iters = _solve_cvxpy(P, settings, fresh=path == "cvxpy-fresh")
    details = {"status": status, "iterations": iters, "span_rank": rank, "wrench_space": D}
    outcome = METHOD.outcome(status)
    if outcome == INFEASIBLE:
        cert = certify_wrench(P, w) if w is not None else None
        return result(Verdict.NO_EQUILIBRIUM, name, details, rec, certificate=cert)
    if outcome != SOLVED or x is None or not np.all(np.isfinite(x)):
        return result(Verdict.UNKNOWN, name, details, rec, reason=f"solver status {status}")
    margin = float(x[-1])
    details["margin"] = margin
    forces = x[:-1].reshape(P.k, P.dim)
    if margin > band:
        if rank == D:
            cert = certify_forces(P, forces, Verdict.FORCE_CLOSURE)
            return result(Verdict.FORCE_CLOSURE, name, details, rec, certificate=cert)
        return result(Verdict.UNKNOWN, name, details, rec, reason=FLAT_SPAN)
    if margin < -band:
        cert = certify_wrench(P, w) if w is not None else None
        return result(Verdict.NO_EQUILIBRIUM, name, details, rec, certificate=cert)
    return result(Verdict.UNKNOWN, name, details, rec, reason=f"margin {margin:.3g} within band {band:g}")


# exact cones in 2-D and 3-D: the approximation applies nowhere
METHOD = Method("socp", partial(check, path="direct"), approximation="exact",
                tolerances=("socp.BAND", "socp.RANK_TOL"), status_map=STATUS_MAP)
METHOD_CVXPY = Method("socp-cvxpy", partial(check, path="cvxpy"), approximation="exact",
                      tolerances=("socp.BAND", "socp.RANK_TOL"), status_map=STATUS_MAP)
