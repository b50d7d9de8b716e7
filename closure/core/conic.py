"""Clarabel for closure's decision: the max-margin searches of `closure.core.collinear`.

(`closure.core.collinear_thin` builds its one other Clarabel problem, a feasible start for its
analytic centre, beside the code that reads it.)

Only a search: the collinear procedures (`closure.core.collinear`,
`closure.core.collinear_exact`) round what it finds to rationals and prove it
exactly, or discard it. The problem is Clarabel's ``min q.z s.t. A z + s = b,
s in cones`` with a zero quadratic term; cones are given as (kind, size) with
kind one of ZERO, NONNEG, SOC, in that order of rows. The max-margin SOCP
`closure.core.collinear._socp_equilibrium` poses is the one `oracles.socp`
solves (over a kernel basis, to tighter tolerances); closure/core keeps its
own copy because it never imports the oracles.
"""

from __future__ import annotations

import numpy as np

__all__ = ["ZERO", "NONNEG", "SOC", "solve"]

ZERO, NONNEG, SOC = "zero", "nonneg", "soc"


def solve(q, A, b, cones, *, tol=None):
    """z (float array) when Clarabel reports Solved or AlmostSolved and z is finite, else None.

    A, b must be finite (else None, nothing is solved). tol: the gap (absolute and
    relative) and feasibility tolerance; None keeps Clarabel's defaults. Exceptions
    of the solver pass to the caller.
    """
    import clarabel
    from scipy import sparse

    A = np.asarray(A, dtype=float)
    b = np.asarray(b, dtype=float)
    if not (np.all(np.isfinite(A)) and np.all(np.isfinite(b))):
        return None
    kinds = {ZERO: clarabel.ZeroConeT, NONNEG: clarabel.NonnegativeConeT, SOC: clarabel.SecondOrderConeT}
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    if tol is not None:
        settings.tol_gap_abs = settings.tol_gap_rel = tol
        settings.tol_feas = tol
    n = A.shape[1]
    solver = clarabel.DefaultSolver(sparse.csc_matrix((n, n)), q, sparse.csc_matrix(A), b,
                                    [kinds[k](m) for k, m in cones], settings)
    sol = solver.solve()
    if str(sol.status) not in ("Solved", "AlmostSolved"):
        return None
    x = np.array(sol.x)
    return x if np.all(np.isfinite(x)) else None
