"""Why a peer convention's answer differs from the certified verdict: one cause per disagreement.

A peer convention (a binary method: oracles/peers.py, oracles/conventions/) answers only "force
closure or not". Where that answer differs from the certified verdict, `classify` names the
cause where one can be established, each by a test, in this order:

* ``crash``: the convention raised (its tool stops there: an assertion, an uncaught qhull error).
* ``soft-finger``: called force closure by a soft-finger model, whose pure torsion columns the
  point-contact model lacks (graspnetAPI's: +tau n_i and -tau n_i put the origin in every hull).
* ``rank``: called force closure although the contacts are exactly collinear or coincident, or
  the wrenches it decides from are exactly flat (their exact rank is below the wrench space's):
  the convention has no rank check.
* ``scale``: the grasp's extent (its largest coordinate range) is beyond 2^+-20, and the same
  convention on the grasp scaled by an exact power of two to unit extent agrees with the truth
  (unscaled torques far from the forces).
* ``rounding``: called force closure from float wrenches that are exactly force closure
  although the grasp is not: rounding (of an edge, a moment arm, a scaling) moved a wrench
  across the boundary, so the pyramid is no longer inscribed in the true cones.
* ``equilibrium``: an equilibrium called force closure; ``how`` is what let it through in that
  case, read from the convention's own answer (`_how`): ``joggle`` (graspit-qhull answers
  otherwise with another of the seeds 2..20: the answer depends on qhull's joggle), ``on-hull``
  (its largest facet offset is exactly 0, which its rule counts), ``float-offset`` (its float
  offsets are all negative although the origin is not inside), ``threshold`` (a positive
  min-norm distance below 1e-3), ``tolerance`` (FRoGGeR's l* below the metric's cut-off,
  accepted by the success flag's 1e-5), ``float-lp`` (l* at or above the cut-off in floats),
  ``unwritten-lp`` (an infeasible LP whose unwritten result FRoGGeR reads as l* = 0);
  ``rule`` where the answer names none of these.
* ``tolerance``: no equilibrium at all, called force closure (``how`` as for ``equilibrium``).
* ``pyramid``: force closure missed, and the convention's own pyramid wrenches are exactly not
  force closure (``how``: the origin on their hull, or outside it): the pyramid misses force
  closure near the boundary, its documented behaviour.
* ``rule``: force closure missed although its own wrenches are exactly force closure; ``how``
  is the status its rule answered with (a threshold, a weight count, a qhull error, a joggle).
* ``unexplained``: none of these.

The exact tests run in Fractions on the peer's own float wrenches (every float is a rational):
`hull_relation` decides by exact linear programming (Bland's rule, no tolerance) whether the
origin is inside their convex hull, on its boundary, or outside.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np

__all__ = ["CAUSES", "HOWS", "classify", "hull_relation", "exact_rank", "peer_wrenches", "shrink_cause"]

CAUSES = ("crash", "soft-finger", "rank", "scale", "rounding", "equilibrium", "tolerance", "pyramid", "rule",
          "unexplained")
HOWS = ("joggle", "on-hull", "float-offset", "threshold", "tolerance", "float-lp", "unwritten-lp", "rule")
#: the definition-level peers of oracles/peers.py
_PEERS = ("graspit", "dexnet")
#: graspit-qhull's joggle is tested with these seeds beside the one it ran with (1)
JOGGLE_SEEDS = range(2, 21)
#: a grasp this far from unit size (in powers of two) is tested for a scale cause
SCALE_BITS = 20


# ---- exact linear algebra and programming over Fractions ----

def _fractions(W):
    return [[Fraction(float(x)) for x in row] for row in W]


def exact_rank(rows) -> int:
    """Rank of a Fraction (or float) matrix, exactly (python-flint's rational matrices)."""
    import flint

    A = [[x if isinstance(x, Fraction) else Fraction(float(x)) for x in r] for r in rows]
    if not A or not A[0]:
        return 0
    return flint.fmpq_mat(len(A), len(A[0]), [flint.fmpq(x.numerator, x.denominator) for r in A for x in r]).rank()


def _feasible(A, b) -> bool:
    """Whether A x = b, x >= 0 has a solution (Fractions): phase 1 of the simplex method with
    Bland's rule (it terminates; no tolerance anywhere)."""
    m, n = len(A), len(A[0])
    T = []
    for i in range(m):
        row, rhs = list(A[i]), b[i]
        if rhs < 0:
            row, rhs = [-x for x in row], -rhs
        T.append(row + [Fraction(int(j == i)) for j in range(m)] + [rhs])
    basis = [n + i for i in range(m)]
    # objective: minimise the sum of the artificials; reduced costs of the phase-1 problem
    cost = [-sum(T[i][j] for i in range(m)) for j in range(n)] + [Fraction(0)] * m + [-sum(T[i][-1] for i in range(m))]
    while True:
        enter = next((j for j in range(n + m) if cost[j] < 0), None)
        if enter is None:
            return cost[-1] == 0
        ratios = [(T[i][-1] / T[i][enter], basis[i], i) for i in range(m) if T[i][enter] > 0]
        if not ratios:  # cannot happen in phase 1 (bounded below by 0)
            return cost[-1] == 0
        _, _, r = min(ratios)
        piv = T[r][enter]
        T[r] = [x / piv for x in T[r]]
        for i in range(m):
            if i != r and T[i][enter] != 0:
                f = T[i][enter]
                T[i] = [a - f * c for a, c in zip(T[i], T[r])]
        f = cost[enter]
        cost = [a - f * c for a, c in zip(cost, T[r])]
        basis[r] = enter


def hull_relation(W):
    """Where the origin lies against the convex hull of the rows of W (floats, taken exactly):
    "inside" (interior: the rows' positive span is the whole space, force closure of that
    pyramid), "boundary" (in the hull, not its interior) or "outside". None if W is not finite."""
    W = np.asarray(W, dtype=float)
    if W.size == 0 or not np.all(np.isfinite(W)):
        return None
    F = _fractions(W)
    m, D = len(F), len(F[0])
    cols = [[F[i][j] for i in range(m)] for j in range(D)]  # W^T, D rows of m
    if exact_rank(F) == D:
        # interior: W^T l = 0 with every l_i >= 1 (l = 1 + x, x >= 0)
        rhs = [-sum(c) for c in cols]
        if _feasible(cols, rhs):
            return "inside"
    if _feasible(cols + [[Fraction(1)] * m], [Fraction(0)] * D + [Fraction(1)]):
        return "boundary"
    return "outside"


# ---- the peers' own wrenches ----

def peer_wrenches(name, points, normals, mu):
    """The float wrench rows peer `name` decides from, or None (a test without a hull)."""
    if name in _PEERS:
        from oracles._common import cone_edges, prepare, wrench_rows

        P = prepare(points, normals, mu)
        return wrench_rows(P, cone_edges(P, 8, "inner"))[0]
    from oracles import conventions

    return conventions.wrenches(name, points, normals, mu)


def _model(name, k):
    """The contact model a peer decides `k` contacts with: "soft" or "point"."""
    if name in _PEERS:
        return "point"
    from oracles import conventions

    # graspnet-soft's two-contact answer is the antipodal test: no torsion columns
    return "point" if name == "graspnet-soft" and k == 2 else conventions.convention(name)["model"]


def _how(name, P, N, M, run, k):
    """What let a non-force-closure grasp through as force closure in this case (see CAUSES)."""
    try:
        d = run(P, N, M).details or {}
    except Exception:
        return "rule"
    if name == "graspit-qhull":
        from oracles.conventions import graspit

        for seed in JOGGLE_SEEDS:
            try:
                if graspit.check(P, N, M, seed=seed).verdict.name != "FORCE_CLOSURE":
                    return "joggle"
            except Exception:
                return "joggle"
    off = d.get("max_offset", None if "min_neg_offset" not in d else -d["min_neg_offset"])
    if off is not None:
        return "on-hull" if off == 0 else "float-offset"
    if d.get("min_norm") is not None and d["min_norm"] > 0:
        return "threshold"
    if d.get("status") == "lp-infeasible":
        return "unwritten-lp"
    if d.get("l_star") is not None:
        from oracles.conventions import frogger

        return "tolerance" if d["l_star"] < frogger.L_BAR_CUTOFF / (frogger.NS * k) else "float-lp"
    return "rule"


def _contacts_shape(P):
    """"coincident" (all points equal), "collinear" (on one line), else None: exactly."""
    F = _fractions(np.asarray(P, dtype=float))
    if all(r == F[0] for r in F):
        return "coincident"
    diffs = [[a - b for a, b in zip(r, F[0])] for r in F[1:]]
    return "collinear" if exact_rank(diffs) <= 1 else None


def _scaled(P):
    """(2^-e P, e) with the grasp's extent (its largest coordinate range) in [1/2, 1) after the
    scaling (exact: a power of two; the range is only measured, in floats)."""
    P = np.asarray(P, dtype=float)
    with np.errstate(over="ignore", invalid="ignore"):
        top = float(np.max(P.max(axis=0) - P.min(axis=0)))
    if not math.isfinite(top):
        top = float(np.max(np.abs(P)))
    e = math.frexp(top)[1] if top > 0 else 0
    return np.ldexp(np.asarray(P, dtype=float), -e), e


def classify(name, points, normals, mu, verdict, true, *, run=None, status=None):
    """{cause, how, detail} for peer `name`'s answer `verdict` (a verdict name, or "ERROR") against
    the certified `true`; None when they agree on "force closure or not" (or the peer said
    UNKNOWN, or there is no certified verdict). `run` is the peer's callable (default: the
    registry's); `status` its ``details["status"]`` where known."""
    if true not in ("FORCE_CLOSURE", "EQUILIBRIUM", "NO_EQUILIBRIUM") or verdict == "UNKNOWN":
        return None
    if verdict not in ("FORCE_CLOSURE", "EQUILIBRIUM", "NO_EQUILIBRIUM"):
        return {"cause": "crash", "how": None, "detail": verdict}
    peer_fc, true_fc = verdict == "FORCE_CLOSURE", true == "FORCE_CLOSURE"
    if peer_fc == true_fc:
        return None
    if run is None:
        from oracles import registry

        run = registry.load(name)
    P, N, M = (np.asarray(a, dtype=float) for a in (points, normals, mu))
    if peer_fc and _model(name, P.shape[0]) == "soft":
        return {"cause": "soft-finger", "how": None, "detail": "torsion columns +-tau n_i put the origin in the hull"}
    try:
        W = peer_wrenches(name, P, N, M)
    except Exception as exc:  # the convention's own wrenches cannot be formed (it would have raised)
        return {"cause": "crash", "how": None, "detail": f"{type(exc).__name__}: {exc}"[:160]}
    D = 3 if P.shape[1] == 2 else 6
    if peer_fc:
        shape = _contacts_shape(P)
        if shape == "collinear" and P.shape[1] == 2:  # planar collinear contacts can be force closure
            shape = None
        if shape or (W is not None and np.all(np.isfinite(W)) and exact_rank(W) < D):
            return {"cause": "rank", "how": None, "detail": shape or "flat wrench set"}
    Ps, e = _scaled(P)
    if abs(e) > SCALE_BITS:
        try:
            again = run(Ps, N, M).verdict.name
        except Exception:
            again = None
        if again in ("FORCE_CLOSURE", "EQUILIBRIUM", "NO_EQUILIBRIUM") and (again == "FORCE_CLOSURE") == true_fc:
            return {"cause": "scale", "how": None, "detail": f"agrees at 2^{-e} times the size"}
    rel = hull_relation(W) if W is not None else None
    if peer_fc:
        if rel == "inside":
            return {"cause": "rounding", "how": None, "detail": "the float wrenches are exactly force closure"}
        if rel is None:
            return {"cause": "unexplained", "how": None, "detail": "no exact wrench set"}
        cause = "equilibrium" if true == "EQUILIBRIUM" else "tolerance"
        return {"cause": cause, "how": _how(name, P, N, M, run, P.shape[0]),
                "detail": f"origin {rel} the pyramid's hull"}
    if rel in ("boundary", "outside"):
        return {"cause": "pyramid", "how": None, "detail": f"origin {'on' if rel == 'boundary' else 'outside'} "
                                                          "the pyramid's hull"}
    if rel == "inside":
        if status is None:  # the status its rule answered with: run it again (deterministic)
            try:
                status = (run(P, N, M).details or {}).get("status")
            except Exception:
                status = None
        return {"cause": "rule", "how": status, "detail": "the pyramid is exactly force closure"}
    return {"cause": "unexplained", "how": None, "detail": None}


def shrink_cause(name, points, normals, mu, true, verdict, cause, *, budget=20, run=None):
    """A simpler case with the same truth, answer and cause (greedy over the campaign's shrinking
    candidates, at most `budget` tries: deterministic)."""
    from closure.api import check
    from closure.testing import harness as H
    from closure.testing.fuzz.shrinking import greedy

    run = run or H.resolve(name)

    def same(p, q, m):
        try:
            if check(p, q, m).verdict.name != true:
                return False
        except Exception:
            return False
        v = H.run_method(name, p, q, m, run)[0]
        if v != verdict:
            return False
        c = classify(name, p, q, m, v, true, run=run)
        return c is not None and c["cause"] == cause

    P, N, M = (np.array(a, dtype=float) for a in (points, normals, mu))
    return greedy(P, N, M, same, budget, until_small=True)
