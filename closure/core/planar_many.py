"""Planar grasps with any number of contacts: exact decision and rational certificates.

docs/design.md, section "The decision procedure", "2-D, k contacts". In 2-D each friction cone
is exactly two rays, its edges ``e = n +- mu perp(n)`` (a frictionless contact: the one ray n),
so the question is polyhedral. The primitive wrenches ``w_j = (e_j, c_i x e_j)`` in R^3 (m of
them, m <= 2k) generate ``G(K)``:

* FORCE_CLOSURE iff they positively span R^3: rank 3 and no nonzero ``w`` with
  ``w . w_j <= 0`` for every j. (A strictly positive kernel vector then exists: its forces lie in
  the relative interior of every cone, the frictionless rule included, and G maps the cones'
  span, spanned by the w_j, onto R^3.)
* NO_EQUILIBRIUM iff some ``w`` has ``w . w_j < 0`` for every j (Gordan: no nontrivial
  nonnegative combination sums to zero);
* EQUILIBRIUM otherwise.

The polar cone ``P = { w : w . w_j <= 0 }`` is decided from candidates, as in the point test:
for rank 3 it is pointed and its extreme rays are among ``+-(w_a x w_b)``; P != {0} iff a
candidate passes, and P has interior iff every row is strict on some passing candidate (the
sum of the passing candidates is then strict on every row). Rank 2: the candidates are
``+-(nu x w_j)`` in the plane of the w_j, nu its normal; rank 1: ``-w_0``. Every sign is a
determinant of the input (or a product of two) taken by the float filter (`AA`, error-bounded
numpy arrays) and, where it is unsure, exactly in Fractions.

Certificates (docs/design.md, section "Certificates", k rows): the wrench of NO_EQUILIBRIUM is
the rounded sum of the passing candidates, proved by the filter (else exactly; else the exact
sum); that of EQUILIBRIUM an exact passing candidate (or nu, or a normal to w_0); the internal
forces ``f_i = sum_j lambda_j e_j`` come from an exact rational simplex on ``W lambda = 0``:
``lambda >= 1`` for FORCE_CLOSURE, ``lambda >= 0, sum lambda = 1`` for EQUILIBRIUM.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np

from closure.core.certificate import encode
from closure.exact.filtered import AA, UNDECIDED, Stats
from closure.verdict import Verdict

__all__ = ["decide", "verdict_only"]


def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _sgn(x) -> int:
    return (x > 0) - (x < 0)


class _Wrenches:
    """The primitive wrenches of a planar grasp, as error-bounded floats and (lazily) Fractions."""

    def __init__(self, grasp):
        c, n, mu = grasp.points, grasp.normals, grasp.mu
        owner, sign = [], []
        for i in range(len(c)):
            for s in ((1, -1) if mu[i] > 0 else (0,)):
                owner.append(i)
                sign.append(s)
        self.owner = np.array(owner)
        self.sign = sign
        self.m = len(owner)
        o = self.owner
        cx, cy = AA(c[o, 0]), AA(c[o, 1])
        nx, ny = AA(n[o, 0]), AA(n[o, 1])
        smu = AA(np.array(sign, dtype=np.float64) * mu[o])  # +-mu, exact (0 for a ray)
        # e = n + s mu perp(n), perp(n) = (-n_y, n_x); torque c x e. Each step is one AA
        # operation on stacked arrays (the same values and bounds as one by one, fewer calls)
        t = _stack([smu, smu]) * _stack([ny, nx])
        e = _stack([nx, ny]) + _stack([-t[0], t[1]])
        ex, ey = e[0], e[1]
        q = _stack([cx, cy]) * _stack([ey, ex])
        self.af = (ex, ey, q[0] - q[1])
        self._grasp = grasp
        self._ex = None
        self.stats = Stats()

    def exact(self) -> list:
        """The wrenches as Fraction triples (built on first use)."""
        if self._ex is None:
            g = self._grasp
            out = []
            for i, s in zip(self.owner.tolist(), self.sign):
                cx, cy = (Fraction(float(x)) for x in g.points[i])
                nx, ny = (Fraction(float(x)) for x in g.normals[i])
                smu = s * Fraction(float(g.mu[i]))
                ex, ey = nx - smu * ny, ny + smu * nx
                out.append((ex, ey, cx * ey - cy * ex))
            self._ex = out
        return self._ex

    def edges(self) -> list:
        """The edge (force) of each wrench, Fractions."""
        return [(w[0], w[1]) for w in self.exact()]

    def signs(self, approx: AA, exact_of, zero=None) -> np.ndarray:
        """Signs of an AA array; undecided entries from exact_of(index) (Fractions). zero: index
        arrays of entries that are zero by construction (a determinant with a repeated row)."""
        s = approx.signs()
        if zero is not None:
            s[zero] = 0
        bad = np.argwhere(s == UNDECIDED)
        self.stats.count(s.size - len(bad), len(bad))
        for idx in map(tuple, bad):
            s[idx] = _sgn(exact_of(idx))
        return s


def _stack(items) -> AA:
    """AA arrays of one shape stacked along a new first axis (broadcast first)."""
    v = np.broadcast_arrays(*[x.v for x in items], *[x.e for x in items])
    h = len(items)
    return AA(np.stack(v[:h]), np.stack(v[h:]))


def _cross_af(A, B):
    """A x B for AA triples: one stacked product, one stacked difference (``a1 b2 - a2 b1``, ...)."""
    p = _stack([A[1], A[2], A[0], A[2], A[0], A[1]]) * _stack([B[2], B[0], B[1], B[1], B[2], B[0]])
    d = p[:3] - p[3:]
    return (d[0], d[1], d[2])


def _dot_af(X, W):
    """X . W for AA triples X (shape (P,)) and W (shape (m,)): an AA (P, m), ``(x0 w0 + x1 w1) + x2 w2``."""
    p = _stack([x[:, None] for x in X]) * _stack([w[None, :] for w in W])
    return (p[0] + p[1]) + p[2]


def _col(a: AA, idx) -> AA:
    return AA(a.v[idx], a.e[idx])


class _Polar:
    """The polar cone P = { w : w . w_j <= 0 } from its candidates (module docstring)."""

    def __init__(self, W: _Wrenches):
        self.W = W
        m = W.m
        wx, wy, wt = W.af
        ia, ib = np.triu_indices(m, 1)
        A = [_col(x, ia) for x in W.af]
        B = [_col(x, ib) for x in W.af]
        X = _cross_af(A, B)
        ex = W.exact
        pr = np.arange(len(ia))
        S = W.signs(_dot_af(X, W.af),
                    lambda idx: _dot(_cross(ex()[ia[idx[0]]], ex()[ib[idx[0]]]), ex()[idx[1]]),
                    (np.concatenate([pr, pr]), np.concatenate([ia, ib])))
        rank3 = bool(np.any(S))
        self.rank = 3 if rank3 else None
        self.details = {"candidates": 0, "passing": 0}
        if rank3:
            # candidates +-(w_a x w_b); a zero row means w_a, w_b are parallel (rank 3: nothing
            # else is orthogonal to every w_j), not a candidate
            live = np.any(S, axis=1)
            self._setup([(a, b) for a, b in zip(ia[live].tolist(), ib[live].tolist())], S[live],
                        lambda p: _cross(ex()[p[0]], ex()[p[1]]),
                        [(A[k].v[live], A[k].e[live]) for k in range(3)],
                        [(B[k].v[live], B[k].e[live]) for k in range(3)])
            return
        # rank <= 2: is some w_a x w_b nonzero?
        Xs = [W.signs(x, lambda idx, k=k: _cross(ex()[ia[idx[0]]], ex()[ib[idx[0]]])[k]) for k, x in enumerate(X)]
        nz = np.flatnonzero(Xs[0] | Xs[1] | Xs[2]) if len(ia) else np.array([], dtype=int)
        if len(nz) == 0:
            self.rank = 1
            w0 = [_col(x, np.array([0])) for x in W.af]
            s = W.signs(_dot_af(w0, W.af)[0], lambda idx: _dot(ex()[0], ex()[idx[0]]))
            self.rank1_signs = s
            self.strict = bool(np.all(s > 0))
            self.nonempty = True
            return
        self.rank = 2
        a, b = int(ia[nz[0]]), int(ib[nz[0]])
        self.ab = (a, b)
        nu = _cross([_col(x, np.array([a])) for x in W.af], [_col(x, np.array([b])) for x in W.af])
        Y = _cross([AA(np.broadcast_to(v.v, (m,)), np.broadcast_to(v.e, (m,))) for v in nu], list(W.af))

        def nu_ex():
            return _cross(ex()[a], ex()[b])

        T = W.signs(_dot_af(Y, W.af), lambda idx: _dot(_cross(nu_ex(), ex()[idx[0]]), ex()[idx[1]]),
                    (np.arange(m), np.arange(m)))
        self._setup(list(range(m)), T, lambda j: _cross(nu_ex(), ex()[j]),
                    [(y.v, y.e) for y in Y], None)
        self.nonempty = True  # nu itself is in P

    def _setup(self, keys, S, exact_of, approx, approx_b):
        """Candidates `keys` with sign rows S; passing: (key, orientation)."""
        self.keys = keys
        self.exact_of = exact_of
        self.approx = approx
        self.approx_b = approx_b
        # (the signs are small integers: these reductions are exact)
        pos, neg = np.all(S <= 0, axis=1), np.all(S >= 0, axis=1)
        passing = sorted([(int(p), 1) for p in np.flatnonzero(pos)] + [(int(p), -1) for p in np.flatnonzero(neg)])
        strict_rows = np.any(S[pos] < 0, axis=0) | np.any(S[neg] > 0, axis=0)
        self.passing = passing
        self.nonempty = bool(passing) if self.rank == 3 else True
        self.strict = bool(passing) and bool(np.all(strict_rows))
        self.details = {"candidates": 2 * len(keys), "passing": len(passing)}

    def verdict(self) -> Verdict:
        if self.rank == 3 and not self.nonempty:
            return Verdict.FORCE_CLOSURE
        return Verdict.NO_EQUILIBRIUM if self.strict else Verdict.EQUILIBRIUM

    # --- wrenches -------------------------------------------------------------------------------

    def _candidate_float(self, p) -> np.ndarray:
        if self.approx_b is None:  # rank 2: Y rows computed in floats
            return np.array([self.approx[k][0][p] for k in range(3)])
        a = [self.approx[k][0][p] for k in range(3)]
        b = [self.approx_b[k][0][p] for k in range(3)]
        return np.array(_cross(a, b), dtype=np.float64)

    def strict_wrench(self):
        """An exact w with w . w_j < 0 for every j (NO_EQUILIBRIUM)."""
        W = self.W
        if self.rank == 1:
            return tuple(-x for x in W.exact()[0])
        acc = np.zeros(3)
        with np.errstate(all="ignore"):
            for p, o in self.passing:
                v = self._candidate_float(p) * o
                mx = np.max(np.abs(v))
                if np.isfinite(mx) and mx > 0:
                    acc += v / mx
        if np.all(np.isfinite(acc)) and np.any(acc):
            # a short rational: the rounded sum, kept if the filter (or the exact value) proves it
            w_af = [AA(np.array([x])) for x in acc]
            w = tuple(Fraction(float(x)) for x in acc)
            ex = W.exact
            s = W.signs(_dot_af(w_af, W.af)[0], lambda idx: _dot(w, ex()[idx[0]]))
            if np.all(s < 0):
                return w
        w = (Fraction(0),) * 3
        for p, o in self.passing:
            cand = self.exact_of(self.keys[p])
            scale = max(abs(x) for x in cand)
            w = tuple(a + o * x / scale for a, x in zip(w, cand))
        return w

    def weak_wrench(self):
        """An exact nonzero w with w . w_j <= 0 for every j (EQUILIBRIUM)."""
        W = self.W
        ex = W.exact()
        if self.rank == 1:
            w0 = ex[0]
            axis = (1, 0, 0) if (w0[1] or w0[2]) else (0, 1, 0)
            return _cross(w0, tuple(Fraction(a) for a in axis))
        if self.rank == 2:
            a, b = self.ab
            return _cross(ex[a], ex[b])
        p, o = self.passing[0]
        return tuple(o * x for x in self.exact_of(self.keys[p]))


def _simplex(W: list, b: list, lower: Fraction, total) -> list | None:
    """Exact phase-1 simplex (Fractions, Bland's rule): lambda with W lambda = b (3 rows),
    lambda_j >= lower for all j, and sum(lambda) = total if total is not None. None if infeasible.

    Variables mu = lambda - lower >= 0; rows negated where the right side is negative, one
    artificial variable per row, minimise their sum."""
    m = len(W)
    rows = [[W[j][r] for j in range(m)] for r in range(3)]
    rhs = [b[r] - lower * sum(rows[r]) for r in range(3)]
    if total is not None:
        rows.append([Fraction(1)] * m)
        rhs.append(Fraction(total) - lower * m)
    R = len(rows)
    T = []
    for r in range(R):
        s = -1 if rhs[r] < 0 else 1
        T.append([s * x for x in rows[r]] + [Fraction(int(q == r)) for q in range(R)] + [s * rhs[r]])
    basis = [m + r for r in range(R)]
    ncol = m + R
    while True:
        # Bland's rule: the first column whose phase-1 reduced cost is negative enters
        enter = next((j for j in range(ncol) if j not in basis and _reduced(T, basis, j, m) < 0), None)
        if enter is None:
            break
        ratios = [(T[r][-1] / T[r][enter], basis[r], r) for r in range(R) if T[r][enter] > 0]
        if not ratios:
            return None  # unbounded phase 1 cannot happen (objective >= 0)
        _, _, r = min(ratios)
        piv = T[r][enter]
        T[r] = [x / piv for x in T[r]]
        for q in range(R):
            if q != r and T[q][enter]:
                f = T[q][enter]
                T[q] = [x - f * y for x, y in zip(T[q], T[r])]
        basis[r] = enter
    if any(basis[r] >= m and T[r][-1] != 0 for r in range(R)):
        return None
    mu = [Fraction(0)] * m
    for r in range(R):
        if basis[r] < m:
            mu[basis[r]] = T[r][-1]
    return [lower + x for x in mu]


def _reduced(T, basis, j, m) -> Fraction:
    """Reduced cost of column j for the phase-1 objective (cost 1 on the artificials)."""
    c = Fraction(0) if j < m else Fraction(1)
    z = sum((T[r][j] for r in range(len(T)) if basis[r] >= m), Fraction(0))
    return c - z


def _forces(W: _Wrenches, lam: list, k: int) -> list:
    f = [[Fraction(0), Fraction(0)] for _ in range(k)]
    for (ex, ey), i, x in zip(W.edges(), W.owner.tolist(), lam):
        f[i][0] += x * ex
        f[i][1] += x * ey
    return f


def _short(lam: list) -> list:
    """lambda over its common denominator's gcd: the same direction, shorter numbers."""
    from math import gcd, lcm

    L = lcm(*(x.denominator for x in lam))
    ints = [int(x * L) for x in lam]
    g = 0
    for v in ints:
        g = gcd(g, v)
    return [Fraction(v, g or 1) for v in ints]


def _det_af(a, b, c):
    """det(a, b, c) of float triples of arrays, written out (no BLAS, no reductions)."""
    return (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
            + a[2] * (b[0] * c[1] - b[1] * c[0]))


def _positive_kernel(W: _Wrenches) -> list | None:
    """lambda >= 1 with W lambda = 0, for a force closure: lambda = 1 + mu with mu >= 0 on three
    wrenches whose cone holds -s, s = sum_j w_j (it exists: the w_j positively span R^3).

    The three are chosen in floats (the triple whose Cramer coefficients for -s are the most
    positive, a deterministic choice from written-out determinants), then solved exactly; None
    if the exact coefficients are not all >= 0 (the caller then runs the exact simplex)."""
    m = W.m
    from itertools import combinations

    tri = np.array(list(combinations(range(m), 3)))
    if not len(tri):
        return None
    w = [x.v for x in W.af]
    sv = [-sum(x.tolist()) for x in w]  # a float guess (summed in order): the choice is proved exactly below
    A = [x[tri[:, 0]] for x in w]
    B = [x[tri[:, 1]] for x in w]
    C = [x[tri[:, 2]] for x in w]
    with np.errstate(all="ignore"):
        D = _det_af(A, B, C)
        S = [np.full(len(tri), x) for x in sv]
        ca, cb, cc = _det_af(S, B, C) / D, _det_af(A, S, C) / D, _det_af(A, B, S) / D
        score = np.minimum(np.minimum(ca, cb), cc) / (np.abs(ca) + np.abs(cb) + np.abs(cc))
    score = np.where(np.isfinite(score), score, -np.inf)
    ex = W.exact()
    s = [-sum(x[j] for x in ex) for j in range(3)]
    for t in np.argsort(-score, kind="stable")[:3]:
        a, b, c = (ex[int(j)] for j in tri[t])
        D = _dot(a, _cross(b, c))
        if not D:
            continue
        mu = (_dot(s, _cross(b, c)) / D, _dot(a, _cross(s, c)) / D, _dot(a, _cross(b, s)) / D)
        if min(mu) < 0:
            continue
        lam = [Fraction(1)] * m
        for j, x in zip(tri[t].tolist(), mu):
            lam[j] += x
        return lam
    return None


def verdict_only(grasp) -> Verdict:
    """The verdict of a planar grasp of any k (no certificate)."""
    return _Polar(_Wrenches(grasp)).verdict()


def decide(grasp, certify: bool = True):
    """(verdict, certificate or None, details) of a planar grasp with k contacts (2 <= k <= 16)."""
    W = _Wrenches(grasp)
    P = _Polar(W)
    v = P.verdict()
    details = {"contacts": grasp.k, "generators": W.m, "rank": P.rank, **P.details}
    cert = None
    if certify:
        k = grasp.k
        ex = W.exact()
        if v is Verdict.FORCE_CLOSURE:
            lam = _positive_kernel(W)
            if lam is None:
                lam = _simplex(ex, [Fraction(0)] * 3, Fraction(1), None)
            if lam is None:
                raise AssertionError("planar_many: no strictly positive kernel vector for a force closure")
            cert = encode(v, 2, forces=_forces(W, _short(lam), k))
        elif v is Verdict.EQUILIBRIUM:
            lam = _simplex(ex, [Fraction(0)] * 3, Fraction(0), 1)
            if lam is None:
                raise AssertionError("planar_many: no nonnegative kernel vector for an equilibrium")
            w = P.weak_wrench()
            cert = encode(v, 2, forces=_forces(W, _short(lam), k), wrench=((w[0], w[1]), w[2]))
        else:
            w = P.strict_wrench()
            cert = encode(v, 2, wrench=((w[0], w[1]), w[2]))
        details["certificate_path"] = "exact"
    details["filter"] = W.stats.to_dict()
    return v, cert, details
