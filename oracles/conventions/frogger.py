"""FRoGGeR's min-weight metric and its Ferrari-Canny metric, as its code computes them.

Follows alberthli/frogger at commit f91157f96a235fc3b070d7f7ec9f52c3140c2cba (2024-05-25):
frogger/grasping.py (`compute_gOCs`, `compute_grasp_matrix`, `compute_primitive_forces`),
frogger/metrics.py (`min_weight_lp`, `_ferrari_canny_L1`), frogger/robots/robot_core.py
(`RobotModelConfig`: ns = 4, l_bar_cutoff = 1e-6; `_finish_ineq_cons`) and frogger/solvers.py
(`FroggerConfig`: tol_fclosure = 1e-5, the success flag).

Shared by both:

* the frame: t_x = zeta - (n . zeta) n normalised, zeta = (1.2, 2.3, 3.4) (zeta' = (3.4, 2.3,
  1.2) if |n - zeta| <= 1e-6, which a unit normal never meets); t_y = n x t_x;
* ns = 4 primitive forces of unit length, (mu cos a, mu sin a, 1) / sqrt(1 + mu^2) in the
  contact frame, a = 2 pi j / 4 (`compute_primitive_forces`, hard contact);
* wrenches (f, p_i x f) in the object frame (`compute_grasp_matrix`: the adjoint of the contact
  frame), torques about the object's origin and unscaled; ``center`` (default the origin of the
  coordinates given: FRoGGeR's object frame) is that origin;
* mu = 0 stops FRoGGeR (`assert mu > 0.0`): the conventions raise ToolError there.

``frogger-min-weight``: l* = max l over weights a (free in sign) with W a = 0, sum a = 1 and
every a_i >= l (`min_weight_lp`; l* > 0 exactly when the origin is in the relative interior of
the wrenches' hull, whatever the hull's dimension: there is no rank test). The grasp is accepted
(the optimiser's success flag) when the constraint g = -l* + l_bar_cutoff / (ns k) is at most
tol_fclosure: l* >= 1e-6 / (4 k) - 1e-5, a bar below zero, so a wrench hull that misses the
origin by up to 1e-5 in the weights passes. ``strict=True`` drops the solver tolerance (l* >=
1e-6 / (4 k), the metric's own cut-off). An LP without a solution (the wrenches' affine hull
misses the origin, or quantecon's phase 1 leaves a residual above its FEA_TOL = 1e-6): FRoGGeR never
reads the LP status. quantecon's `linprog_simplex` returns, when phase 1 fails (status 2), its
result vector `x = np.empty(n)` unwritten (quantecon/optimize/linprog_simplex.py, `x = np.empty(n)`
and `return SimplexResult(x, ...)` after phase 1), and `min_weight_lp` / `_compute_l` take l* =
x[-2] - x[-1] from it. Under numba that fresh allocation reads as zeros, so l* = 0 and g =
1e-6 / (4 k) <= 1e-5: the success flag *accepts* the grasp. The convention follows that: status
``lp-infeasible`` with ``l_star`` 0.0 (``l_star_source``: "unwritten"), force closure unless
``strict`` (0 < 1e-6 / (4 k)). ``settings["on_infeasible"]`` records the rule. (np.empty's memory
is not guaranteed to be zero: on another allocator FRoGGeR's answer there is undefined.)

``frogger-ferrari-canny`` (`_ferrari_canny_L1`, lamb = 1, c = 0): the hull of the wrenches by
scipy's ConvexHull (options: scipy's default for 6-D, ``Qx``, with its ``Qt``), Q = min over
facets of -offset, -1 if negative: force closure when Q >= 0, so an origin on the hull (Q = 0)
counts as contained. A hull qhull cannot build (a flat wrench set) raises in FRoGGeR: ToolError.

What they are not: FRoGGeR's numba-compiled quantecon simplex (fastmath) but HiGHS on the same
LP (quantecon declares infeasibility only past FEA_TOL = 1e-6 and pivots at TOL_PIV = 1e-7,
HiGHS at its own 1e-7 tolerances: near-infeasible LPs can be answered differently); its matrix
products (BLAS) but elementwise sums; its object (normals from the SDF
gradient); planar grasps are declined (UNKNOWN). FRoGGeR takes one mu; each contact's own is
used here.

Statuses (closed): ``accepted`` (force closure), ``below-cutoff``, ``lp-infeasible`` (force
closure unless strict, as above),
``lp-failed`` (min-weight); ``contained`` (force closure), ``not-contained`` (Ferrari-Canny);
``planar``. A crash (mu = 0, a qhull error) is ToolError, not a status.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import linprog
from scipy.spatial import ConvexHull, QhullError

from ..method import FAILED, INFEASIBLE, SOLVED, Method
from . import FROGGER_L_BAR_CUTOFF, FROGGER_TOL_FCLOSURE
from ._wrench import ToolError, binary, contacts, cross, decline, dot, edges, norm, wrench_rows

__all__ = ["min_weight", "ferrari_canny", "min_weight_lp", "wrenches", "frame", "MIN_WEIGHT", "FERRARI_CANNY",
           "NS", "L_BAR_CUTOFF", "TOL_FCLOSURE", "SOURCE", "STATUSES"]

SOURCE = {"repo": "alberthli/frogger", "commit": "f91157f96a235fc3b070d7f7ec9f52c3140c2cba",
          "files": ["frogger/grasping.py", "frogger/metrics.py", "frogger/robots/robot_core.py", "frogger/solvers.py"]}
NS = 4
L_BAR_CUTOFF = FROGGER_L_BAR_CUTOFF  # its defaults; the tolerances are listed in oracles.TOLERANCES
TOL_FCLOSURE = FROGGER_TOL_FCLOSURE
ZETA = np.array([1.2, 2.3, 3.4])
ZETA_PRIME = np.array([3.4, 2.3, 1.2])
STATUSES = ("accepted", "below-cutoff", "lp-infeasible", "lp-failed", "contained", "not-contained", "planar")
#: scipy linprog (HiGHS) status -> outcome: 0 optimal; 2 infeasible; 1 iteration limit, 3 unbounded, 4 numerical
LP_STATUS_MAP = {0: SOLVED, 2: INFEASIBLE, 1: FAILED, 3: FAILED, 4: FAILED}


def frame(units):
    near = norm(units - ZETA) <= 1e-6
    z = np.where(near[:, None], ZETA_PRIME, ZETA)
    tx = z - units * dot(units, z)[:, None]
    tx = tx / norm(tx)[:, None]
    return tx, cross(units, tx)


def _contacts(points, normals, mu, name):
    C = contacts(points, normals, mu)
    if C.dim == 3 and np.any(C.mu == 0):
        raise ToolError(f"{name}: FRoGGeR asserts mu > 0.0 (frogger/grasping.py compute_primitive_forces); "
                        f"mu is {C.mu.tolist()}")
    return C


def wrenches(points, normals, mu, *, center=(0.0, 0.0, 0.0), C=None):
    """(4 k, 6) primitive wrenches, contact-major (FRoGGeR's W, columns as rows)."""
    C = C or contacts(points, normals, mu)
    tx, ty = frame(C.units)
    return wrench_rows(C.points, center, edges(C.units, tx, ty, C.mu, NS, normalise=True))


def min_weight_lp(W):
    """(l*, outcome, status) of FRoGGeR's LP on the rows of W (HiGHS)."""
    m = W.shape[0]
    # variables (a_1..a_m, l): maximise l; W^T a = 0, sum a = 1; l - a_i <= 0
    c = np.r_[np.zeros(m), -1.0]
    A_eq = np.vstack([np.hstack([W.T, np.zeros((W.shape[1], 1))]), np.r_[np.ones(m), 0.0][None, :]])
    b_eq = np.r_[np.zeros(W.shape[1]), 1.0]
    A_ub = np.hstack([-np.eye(m), np.ones((m, 1))])
    try:
        res = linprog(c, A_ub=A_ub, b_ub=np.zeros(m), A_eq=A_eq, b_eq=b_eq, bounds=[(None, None)] * (m + 1),
                      method="highs")
    except ValueError as exc:  # non-finite data
        return None, FAILED, f"error: {exc}"[:120]
    out = LP_STATUS_MAP.get(res.status, FAILED)
    return (float(res.x[-1]) if out == SOLVED else None), out, int(res.status)


def min_weight(points, normals, mu, *, center=(0.0, 0.0, 0.0), strict=False):
    """``frogger-min-weight``."""
    name = "frogger-min-weight"
    C = _contacts(points, normals, mu, name)
    settings = {"tool": "FRoGGeR", "commit": SOURCE["commit"], "ns": NS, "l_bar_cutoff": L_BAR_CUTOFF,
                "tol_fclosure": None if strict else TOL_FCLOSURE, "center": list(map(float, center)),
                "solver": "HiGHS (FRoGGeR: quantecon simplex)",
                "on_infeasible": "l* read as 0 (FRoGGeR ignores the LP status; quantecon leaves x unwritten)"}
    if C.dim != 3:
        return decline(name, "planar", "FRoGGeR decides 3-D grasps", settings)
    W = wrenches(points, normals, mu, center=center, C=C)
    lstar, outcome, status = min_weight_lp(W)
    bar = L_BAR_CUTOFF / (NS * C.k) - (0.0 if strict else TOL_FCLOSURE)
    if outcome == INFEASIBLE:
        # FRoGGeR reads quantecon's unwritten x (zeros under numba): l* = 0 against the same bar
        fc = 0.0 >= bar
        return binary(fc, name, {"status": "lp-infeasible", "l_star": 0.0, "l_star_source": "unwritten",
                                 "accept_at": bar, "lp_status": status}, settings)
    if outcome != SOLVED:
        return binary(False, name, {"status": "lp-failed", "lp_status": status}, settings)
    fc = lstar >= bar
    return binary(fc, name, {"status": "accepted" if fc else "below-cutoff", "l_star": lstar,
                             "l_bar": lstar * NS * C.k,
                             "accept_at": bar, "lp_status": status}, settings)


def ferrari_canny(points, normals, mu, *, center=(0.0, 0.0, 0.0)):
    """``frogger-ferrari-canny``."""
    name = "frogger-ferrari-canny"
    C = _contacts(points, normals, mu, name)
    settings = {"tool": "FRoGGeR", "commit": SOURCE["commit"], "ns": NS, "lamb": 1.0, "c": [0.0] * 6,
                "qhull_options": "Qx (scipy adds Qt)", "center": list(map(float, center)),
                "q_zero_counts_as_fc": True}
    if C.dim != 3:
        return decline(name, "planar", "FRoGGeR decides 3-D grasps", settings)
    W = wrenches(points, normals, mu, center=center, C=C)
    try:
        hull = ConvexHull(W, qhull_options="Qx")
    except (QhullError, ValueError) as exc:
        raise ToolError(f"{name}: scipy's ConvexHull raises in FRoGGeR's _ferrari_canny_L1 (frogger/metrics.py): "
                        + " ".join(str(exc).split())[:160]) from None
    q = float((-hull.equations[:, -1]).min())
    fc = q >= 0.0  # FRoGGeR: Q if Q >= 0 else -1; -1 means "not contained"
    return binary(fc, name, {"status": "contained" if fc else "not-contained", "quality": q if fc else -1.0,
                             "min_neg_offset": q}, settings)


MIN_WEIGHT = Method("frogger-min-weight", min_weight, approximation="binary", dims=(3,),
                    tolerances=("conventions.FROGGER_L_BAR_CUTOFF", "conventions.FROGGER_TOL_FCLOSURE"),
                    status_map=LP_STATUS_MAP)
FERRARI_CANNY = Method("frogger-ferrari-canny", ferrari_canny, approximation="binary", dims=(3,))
