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
* ``scale``: the grasp is beyond 2^+-20 in size, and the same convention on the grasp scaled by
  an exact power of two to unit size agrees with the truth (unscaled torques far from the forces).
* ``rounding``: called force closure from float wrenches that are exactly force closure
  although the grasp is not: rounding (of an edge, a moment arm, a scaling) moved a wrench
  across the boundary, so the pyramid is no longer inscribed in the true cones.
* ``equilibrium``: an equilibrium called force closure; ``how`` is the convention's rule that
  let an origin on (or near) its hull through: ``on-hull`` (an offset of 0 counts), a
  ``threshold`` (a min-norm distance), the ``joggle`` (qhull's QJ decides the side), a
  ``tolerance`` (a solver's success tolerance).
* ``tolerance``: no equilibrium at all, called force closure by the same rules (``how``).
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
HOWS = ("on-hull", "threshold", "joggle", "tolerance")
#: the definition-level peers of oracles/peers.py: how each lets a boundary origin through
_PEERS = {"graspit": "on-hull", "dexnet": "threshold"}
#: a grasp this far from unit size (in powers of two) is tested for a scale cause
SCALE_BITS = 20


# ---- exact linear algebra and programming over Fractions ----

def _fractions(W):
    return [[Fraction(float(x)) for x in row] for row in W]


def exact_rank(rows) -> int:
    """Rank of a Fraction (or float) matrix, exactly."""
    A = [list(r) if isinstance(r[0], Fraction) else [Fraction(float(x)) for x in r] for r in rows]
    rank, ncols = 0, len(A[0]) if A else 0
    for col in range(ncols):
        piv = next((i for i in range(rank, len(A)) if A[i][col] != 0), None)
        if piv is None:
            continue
        A[rank], A[piv] = A[piv], A[rank]
        for i in range(rank + 1, len(A)):
            if A[i][col] != 0:
                f = A[i][col] / A[rank][col]
                A[i] = [a - f * b for a, b in zip(A[i], A[rank])]
        rank += 1
    return rank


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


def _describe(name):
    """(boundary rule, contact model) of a peer."""
    if name in _PEERS:
        return _PEERS[name], "point"
    from oracles import conventions

    c = conventions.convention(name)
    return c["boundary"], c["model"]


def _contacts_shape(P):
    """"coincident" (all points equal), "collinear" (on one line), else None: exactly."""
    F = _fractions(np.asarray(P, dtype=float))
    if all(r == F[0] for r in F):
        return "coincident"
    diffs = [[a - b for a, b in zip(r, F[0])] for r in F[1:]]
    return "collinear" if exact_rank(diffs) <= 1 else None


def _scaled(P):
    """(2^-e P, e) with the largest |coordinate| of the result in [1/2, 1): an exact scaling."""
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
    boundary, model = _describe(name)
    if peer_fc and model == "soft":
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
        return {"cause": cause, "how": boundary, "detail": f"origin {rel} the pyramid's hull"}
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
    from closure.testing.fuzz.shrinking import SMALL, _candidates, complexity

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
    best = complexity(P, N, M)
    improved = True
    while improved and budget > 0 and best > SMALL:
        improved = False
        for cand in _candidates(P, N, M):
            c = complexity(*cand)
            if c >= best:
                continue
            budget -= 1
            if same(*cand):
                (P, N, M), best, improved = (np.array(a, dtype=float) for a in cand), c, True
                break
            if budget <= 0:
                break
    return P, N, M
