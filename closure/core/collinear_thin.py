"""A separating wrench too thin for a rounded SOCP point, for collinear contacts (`thin_separator`).

With g_i = u + tau_i v (c_i = c_0 + tau_i d, v orthogonal to d) a separator needs
h_i = -g_i in int K_i*: h.n_i > 0 and phi_i = (1 + mu_i^2)(h.n_i)^2 - mu_i^2 |n_i|^2 |h|^2 > 0
(h.n_i > 0 alone if mu_i = 0). When the set of such y = (u, v1, v2) is a sliver thinner
than a float solver resolves (a near-marginal NO_EQUILIBRIUM), follow the analytic centre
of the same sets for mu_i (1 - eta) (wider duals, nested, shrinking to the true one as
eta -> 0) with damped Newton steps in 320-bit balls, from eta = 2^-10 where a float SOCP
point is deep inside, halving eta until the centre is strictly inside the true set; that
point, rounded at 2^-250, is kept only if it passes the exact strict dual test.
"""

from __future__ import annotations

from fractions import Fraction

import flint
from flint import arb

from closure.core.collinear_exact import PREC, Setup, fq, locked
from closure.core.cone import in_dual
from closure.exact.vector import cross3, dot, sub

__all__ = ["thin_separator"]


@locked
def thin_separator(c, n, mu):
    """(w_f, w_t) about c_0 (Fractions) with -g_i strictly in every dual cone, or None.
    All contacts at one point: h itself is the unknown (y = h, w = (-h, 0))."""
    if c[0] == c[1] == c[2]:
        eye = [[Fraction(int(r == k)) for k in range(3)] for r in range(3)]
        old = flint.ctx.prec
        flint.ctx.prec = PREC
        try:
            h = _follow_centre([eye] * 3, n, mu)
        finally:
            flint.ctx.prec = old
        if h is None or not all(in_dual(h, ni, mi, strict=True) for ni, mi in zip(n, mu)):
            return None
        return [-x for x in h], [Fraction(0)] * 3
    S = Setup(c, n, mu)
    tau = [dot(sub(ci, c[0]), S.d) / S.delta for ci in c]
    old = flint.ctx.prec
    flint.ctx.prec = PREC
    try:
        y = _follow_centre([_Hrows(S, t) for t in tau], n, mu)
    finally:
        flint.ctx.prec = old
    if y is None:
        return None
    v = [y[3] * a + y[4] * b for a, b in zip(S.b1, S.b2)]
    wt = [x / S.delta for x in cross3(S.d, v)]  # w_t x (tau d) = tau v
    wf = list(y[:3])
    for i in range(3):
        g = [a + b for a, b in zip(wf, cross3(wt, sub(c[i], c[0])))]
        if not in_dual([-x for x in g], n[i], mu[i], strict=True):
            return None
    return wf, wt


def _Hrows(S, t):
    """h = H y for y = (u, v1, v2): rows of H (Fractions)."""
    return [[-Fraction(int(r == k)) for k in range(3)] + [-t * S.b1[r], -t * S.b2[r]] for r in range(3)]


def _follow_centre(Hrows, n, mu):
    """y with h_i = H_i y strictly inside every dual cone (Fractions), or None."""
    def A(x):
        return arb(fq(Fraction(x)))

    K = len(Hrows[0][0])  # number of unknowns
    Hs = [[[A(x) for x in r] for r in H] for H in Hrows]
    lin = [[sum((Hs[i][r][k] * A(n[i][r]) for r in range(3)), arb(0)) for k in range(K)] for i in range(3)]

    def forms(eta):
        """Q_i (K x K) with phi_i = y^T Q_i y, for mu_i (1 - eta)."""
        out = []
        for i in range(3):
            if mu[i] == 0:
                out.append(None)
                continue
            m2 = A(mu[i]) * A(mu[i]) * (1 - eta) * (1 - eta)
            N = A(dot(n[i], n[i]))
            H = Hs[i]
            HtH = [[sum((H[r][a] * H[r][b] for r in range(3)), arb(0)) for b in range(K)] for a in range(K)]
            out.append([[((1 + m2) * lin[i][a] * lin[i][b] - m2 * N * HtH[a][b]).mid() for b in range(K)]
                        for a in range(K)])
        return out

    def barrier(y, Q):
        vals = []
        for i in range(3):
            hn = sum((a * b for a, b in zip(lin[i], y)), arb(0))
            if not hn > 0:
                return None
            if Q[i] is not None:
                phi = sum((y[a] * Q[i][a][b] * y[b] for a in range(K) for b in range(K)), arb(0))
                if not phi > 0:
                    return None
                vals.append(phi)
            else:
                vals.append(hn)
        rr = 1 - sum((x * x for x in y), arb(0))
        if not rr > 0:
            return None
        return vals, rr

    def newton(y, Q, steps=30):
        for _ in range(steps):
            got = barrier(y, Q)
            if got is None:
                return None
            vals, rr = got
            g = [2 * y[a] / rr for a in range(K)]
            Hm = [[(2 if a == b else 0) / rr + 4 * y[a] * y[b] / (rr * rr) for b in range(K)] for a in range(K)]
            for i in range(3):
                phi = vals[i]
                if Q[i] is None:
                    li = lin[i]
                    for a in range(K):
                        g[a] -= li[a] / phi
                        for b in range(K):
                            Hm[a][b] += li[a] * li[b] / (phi * phi)
                    continue
                Qy = [sum((Q[i][a][b] * y[b] for b in range(K)), arb(0)) for a in range(K)]
                for a in range(K):
                    g[a] -= 2 * Qy[a] / phi
                    for b in range(K):
                        Hm[a][b] += -2 * Q[i][a][b] / phi + 4 * Qy[a] * Qy[b] / (phi * phi)
            try:
                dlt = flint.arb_mat([[x.mid() for x in row] for row in Hm]).solve(
                    flint.arb_mat([[(-x).mid()] for x in g]))
            except (ZeroDivisionError, ValueError):
                return None
            dlt = [dlt[k, 0].mid() for k in range(K)]
            dec = sum((-a * b for a, b in zip(g, dlt)), arb(0))  # Newton decrement^2
            t = arb(1)
            for _ in range(60):
                z = [(a + t * b).mid() for a, b in zip(y, dlt)]
                if barrier(z, Q) is not None:
                    break
                t = t / 2
            else:
                return None
            y = z
            if dec.mid() < arb(2) ** (-2 * PREC // 3):
                break
        return y

    z0 = _float_point(Hrows, n, mu, 2.0 ** -10)
    if z0 is None:
        return None
    y = [arb(float(x)) for x in z0]
    eta = arb(2) ** -10
    y = newton(y, forms(eta), steps=200)
    if y is None:
        return None
    Q0 = forms(arb(0))
    factor = arb(3) / 4
    for _ in range(600):
        if barrier(y, Q0) is not None:  # inside the true set: done
            return [Fraction(int((x * arb(2) ** 250).mid().floor().unique_fmpz()), 2 ** 250) for x in y]
        # shrink eta; where the centre leaves the smaller set, shrink it less
        y2 = newton(y, forms(eta * factor), steps=200)
        if y2 is None:
            factor = (1 + factor) / 2
            if factor.mid() > 1 - arb(2) ** -30:
                return None
            continue
        y, eta = y2, eta * factor
        factor = arb(3) / 4
        if eta.mid() < arb(2) ** (-PREC // 2):
            return None
    return None


def _float_point(Hrows, n, mu, eta):
    """A float point deep inside the set for mu (1 - eta): Clarabel, max margin, |y| <= 1/2."""
    import clarabel
    import numpy as np
    from scipy import sparse

    rows, b, cones = [], [], []
    for i in range(3):
        H = np.array([[float(x) for x in r] for r in Hrows[i]])
        nf = np.array([float(x) for x in n[i]])
        nh = nf / np.linalg.norm(nf)
        P = np.eye(3) - np.outer(nh, nh)
        m = float(mu[i]) * (1 - eta)
        rows.append(np.r_[-(nh @ H), 1.0])  # n.h - s >= m |P h|
        b.append(0.0)
        for r in range(3):
            rows.append(np.r_[-m * (P @ H)[r], 0.0])
            b.append(0.0)
        cones.append(clarabel.SecondOrderConeT(4))
    K = len(Hrows[0][0])
    rows.append(np.zeros(K + 1))
    b.append(0.5)
    for k in range(K):
        e = np.zeros(K + 1)
        e[k] = -1.0
        rows.append(e)
        b.append(0.0)
    cones.append(clarabel.SecondOrderConeT(K + 1))
    A = np.array(rows)
    if not np.all(np.isfinite(A)):
        return None
    q = np.zeros(K + 1)
    q[-1] = -1.0
    st = clarabel.DefaultSettings()
    st.verbose = False
    try:
        sol = clarabel.DefaultSolver(sparse.csc_matrix((K + 1, K + 1)), q, sparse.csc_matrix(A), np.array(b), cones,
                                     st).solve()
    except Exception:  # only a search
        return None
    if str(sol.status) not in ("Solved", "AlmostSolved"):
        return None
    z = np.array(sol.x)
    if not (np.all(np.isfinite(z)) and z[-1] > 0):
        return None
    return z[:K]
