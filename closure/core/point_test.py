"""The point test: candidate rays of a polyhedral cone, decided exactly.

The paper (Proposition 4) decides whether three double-side friction cones
meet by testing the points B_jk where a boundary line of cone j crosses a
boundary line of cone k against the third cone, and Lemma 1 adds sign
conditions on the moments. In internal-force coordinates x (see
`internal_force`) that test becomes linear algebra, and its gaps close:

* the set of internal forces with every f_i in its cone is the polyhedral
  cone ``E = {x : h . x >= 0 for every row h}`` (rows from `friction_cone`);
  it is pointed (a force and its opposite are never both admissible);
* a boundary line of cone j through the contact is the plane
  ``{x : h_j . x = 0}`` of one edge row; two such planes from contacts j and
  k meet in the ray of internal forces whose lines of action cross at
  B_jk, and two from the same contact i meet in the two-finger squeeze on
  the opposite edge (f_i = 0: the paper's "triangle edge inside a cone");
  with the sign of the ray free, both halves of every double-side cone are
  covered (the disposition of the cones, Fig. 5), a B_jk on a contact and
  concurrent boundary lines are ordinary cases, and parallel boundary lines
  simply give the squeeze or the parallel force system the paper's points
  miss;
* "B_jk is not outside cone i" together with Lemma 1's moment conditions is
  exactly ``h . x >= 0`` for the remaining rows (signs of 3x3
  determinants of rows, the paper's ``Sgn(C_i B_jk x n_i1)`` up to positive
  factors).

A nonzero pointed polyhedral cone has an extreme ray on two independent
row planes, so E != {0} iff some candidate passes every row; and the sum of
all passing candidates lies in the relative interior of E, so a force
strictly inside every cone exists iff every row is strict on some passing
candidate. Both are read off one sign matrix.

Each sign is computed in floating point with an error bound (`filtered`)
and recomputed exactly (Fraction or `Surd`) only where the bound is unsure.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations

import numpy as np

from closure.exact.filtered import AA, UNDECIDED
from closure.exact.predicate import lazy, lazy_by_key
from closure.exact.surd import exact_sign
from closure.exact.vector import det3, dot

__all__ = ["ConeTest", "run_point_test", "nullvec", "dot"]



def nullvec(rows, m):
    """A vector orthogonal to the m-1 given rows (generalised cross product).

    Nonzero iff the rows are independent. Generic over the number type.
    """
    if m == 2:
        (r,) = rows
        return [-r[1], r[0]]
    if m == 3:
        a, b = rows
        return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    if m == 4:
        out = []
        for j in range(4):
            cols = [t for t in range(4) if t != j]
            minor = det3(*[[r[t] for t in cols] for r in rows])
            out.append(minor if j % 2 == 0 else -minor)
        return out
    raise ValueError(m)


@dataclass
class ConeTest:
    """Outcome of the point test on E = {x : H x >= 0}.

    passing: (candidate index, orientation +-1) of candidates inside E;
    strict:  every row in need_strict is strict somewhere on a passing
             candidate, i.e. some point of E is strict on all those rows
             (the sum of the passing candidates is one).
    """

    m: int
    subsets: list
    signs: np.ndarray  # (rows, candidates) in {-1, 0, 1}
    nonzero: np.ndarray  # (candidates,) bool
    approx: np.ndarray  # (candidates, m) float values of the candidates
    passing: list
    strict: bool
    _exact_rows: object  # thunk: the exact rows (built once, `lazy`)
    _exact_cand: object  # p -> the exact candidate p (built once each, `lazy_by_key`)
    need_strict: np.ndarray = None

    @property
    def nonempty(self) -> bool:
        return bool(self.passing)

    def exact_candidate(self, p):
        return self._exact_cand(p)


def run_point_test(ctx, rows_af, rows_exact, generating, m, need_strict=None, rows_xf=None) -> ConeTest:
    """Run the point test. rows_af: list of rows of AF; rows_exact(): exact rows.

    need_strict: the rows that must be strict for `strict` (default all).
    rows_xf: None, or a thunk giving the rows as double-doubles (`XF`), or None
    where it has none: the stage tried before the exact rows for every sign the
    float bound leaves undecided.
    """
    k = len(rows_af)
    gen = [t for t in range(k) if generating[t]]
    subsets = list(combinations(gen, m - 1))
    P = len(subsets)
    Hv = np.array([[x.v for x in r] for r in rows_af], dtype=np.float64).reshape(k, m)
    He = np.array([[x.e for x in r] for r in rows_af], dtype=np.float64).reshape(k, m)
    idx = np.array(subsets, dtype=np.intp).reshape(P, m - 1)
    sub_rows = [[AA(Hv[idx[:, s], j], He[idx[:, s], j]) for j in range(m)] for s in range(m - 1)]
    X = nullvec(sub_rows, m)  # list of m AA arrays of shape (P,)
    cols = [AA(Hv[:, j:j + 1], He[:, j:j + 1]) for j in range(m)]
    S_aa = cols[0] * AA(X[0].v[None, :], X[0].e[None, :])
    for j in range(1, m):
        S_aa = S_aa + cols[j] * AA(X[j].v[None, :], X[j].e[None, :])
    S = S_aa.signs()
    # a row is zero on the candidate it generates (a determinant with a repeated row)
    for s_ in range(m - 1):
        S[idx[:, s_], np.arange(P)] = 0
    Xs = np.stack([x.signs() for x in X], axis=1)  # (P, m)

    ex_rows = lazy(rows_exact)
    ex_cand = lazy_by_key(lambda p: nullvec([ex_rows()[t] for t in subsets[p]], m))
    xf_rows = lazy(rows_xf if rows_xf is not None else (lambda: None))
    xf_cand = lazy_by_key(lambda p: nullvec([xf_rows()[t] for t in subsets[p]], m))

    # zero test of each candidate
    certain_nz = np.any((Xs == 1) | (Xs == -1), axis=1)
    certain_z = np.all(Xs == 0, axis=1)
    nonzero = certain_nz.copy()
    n_unsure = n_mid = 0
    for p in np.flatnonzero(~certain_nz & ~certain_z):
        n_unsure += 1
        if xf_rows() is not None:
            sx = [x.sign() for x in xf_cand(p)]
            if any(v == 1 or v == -1 for v in sx) or all(v == 0 for v in sx):
                n_mid += 1
                nonzero[p] = any(v != 0 for v in sx)
                continue
        nonzero[p] = any(exact_sign(x) != 0 for x in ex_cand(p))
    ctx.stats.count(P - n_unsure, n_unsure, n_mid)

    live = np.flatnonzero(nonzero)
    unsure = np.argwhere(S[:, live] == UNDECIDED)
    n_mid = 0
    if len(unsure):
        rows = xf_rows()
        for r, q in unsure:
            p = live[q]
            sx = UNDECIDED if rows is None else dot(rows[r], xf_cand(p)).sign()
            if sx != UNDECIDED:
                n_mid += 1
                S[r, p] = sx
            else:
                S[r, p] = exact_sign(dot(ex_rows()[r], ex_cand(p)))
    ctx.stats.count((k - (m - 1)) * len(live) - len(unsure), len(unsure), n_mid)
    S[:, ~nonzero] = 0

    passing = []
    strict_rows = np.zeros(k, dtype=bool)
    for p in live:
        col = S[:, p]
        if np.all(col >= 0):
            passing.append((int(p), 1))
            strict_rows |= col > 0
        if np.all(col <= 0):
            passing.append((int(p), -1))
            strict_rows |= col < 0
    approx = np.stack([x.v for x in X], axis=1) if P else np.zeros((0, m))
    need = np.ones(k, dtype=bool) if need_strict is None else np.asarray(need_strict, dtype=bool)
    t = ConeTest(m, subsets, S, nonzero, approx, passing, bool(passing) and bool(strict_rows[need].all()),
                 ex_rows, ex_cand, need)
    return t
