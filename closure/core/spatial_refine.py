"""The margin problem's central path in 256-bit arithmetic, for margins floats cannot resolve.

docs/design.md, section "3-D grasps with four or more contacts". `closure.core.spatial_many`'s
float solves carry the data's rounding (unit normals, centred points) and stop at 1e-8 to 1e-12;
a grasp whose margin is below that (a near-marginal triple plus a finger, say) gets no verified
certificate from them. This module re-solves the same problem

    maximise t  s.t.  A x = b  (G f = 0 and  sum_i (n_i / s_i) . f_i = 1, s_i a power of two
                               near |n_i|: exact rational rows),
                      mu_i (n^_i . f_i) - t > |f_i - (n^_i . f_i) n^_i|   (mu_i > 0),
                      |n_i| lambda_i - t > 0  (mu_i = 0, f_i = lambda_i n_i),   t < 1

by a primal barrier method (Newton steps on ``-tau t - sum log(psi)`` restricted to A x = b, tau
growing by 8 a stage) in python-flint's ball arithmetic at PREC bits, keeping only midpoints.
It only proposes: `refine` yields float-free proposals (x as exact dyadic Fractions, and the
multipliers of the six balance rows as a wrench in the solver's frame), and spatial_many rounds,
projects and checks them exactly. It stops as soon as the iterate's t is positive (every
margin is then > 0: a force closure candidate) or the barrier's bound t + m / tau is negative
(no equilibrium: the multipliers are the candidate wrench).
"""

from __future__ import annotations

from fractions import Fraction

__all__ = ["refine", "PREC", "MAX_NEWTON"]

PREC = 256  # bits of the ball arithmetic
MAX_NEWTON = 400  # Newton steps in all, over every stage


def _fq(x):
    import flint

    x = Fraction(x)
    return flint.fmpq(x.numerator, x.denominator)


def _frac(a) -> Fraction:
    """The midpoint of a ball, exactly."""
    m, e = a.mid().man_exp()
    m, e = int(m), int(e)
    return Fraction(m) * Fraction(2) ** e


def refine(X, x0, rows, b, log=None):
    """Proposals along the central path: yields ("primal", x) with x the reduced forces
    (Fractions: f_i, or lambda_i for a frictionless contact, without t), or ("dual", y) with
    y the multipliers of A's first six rows (Fractions; either sign may be the wrench).

    X: spatial_many._Exact; x0: a start over the reduced variables and t (Fractions) with
    A x0 = b, strictly inside the cones (t below every margin); rows, b: A's independent
    exact rows (the six balance rows first) and right-hand side, as Fractions. log: a dict
    that receives "steps", "stages", "t" (the last iterate's margin, a lower bound up to its
    rounding), "upper" (t + m / tau, the barrier's upper bound), "end" (why it stopped).
    """
    from closure.core.collinear_exact import _FLINT

    with _FLINT:
        import flint

        old = flint.ctx.prec
        flint.ctx.prec = PREC
        try:
            yield from _path(X, x0, rows, b, {} if log is None else log)
        finally:
            flint.ctx.prec = old


def _cones(X):
    """(kind, start, |n|, unit normal as balls, mu) per contact over the reduced variables."""
    from flint import arb

    out, col = [], 0
    for i in range(X.k):
        n = [arb(_fq(v)) for v in X.n[i]]
        ln = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt()
        u = [v / ln for v in n]
        if X.mu[i] == 0:
            out.append(("ray", col, ln, u, None))
            col += 1
        else:
            out.append(("soc", col, ln, u, arb(_fq(X.mu[i]))))
            col += 3
    return out, col


def _path(X, x0, rows, b, log):
    from flint import arb, arb_mat

    cones, nf = _cones(X)
    n = nf + 1  # forces, then t
    p = len(rows)
    A = [[arb(_fq(v)) for v in r] for r in rows]
    b = [arb(_fq(v)) for v in b]
    x = [arb(_fq(v)) for v in x0]
    m = len(cones) + 1  # barrier terms
    tau = arb(1)
    zero = arb(0)

    def terms(x):
        """(value, gradient, Hessian) of the barrier, or None outside the domain."""
        t = x[-1]
        val = zero
        g = [zero] * n
        H = [[zero] * n for _ in range(n)]
        cap = 1 - t
        if not cap > 0:
            return None
        val -= cap.log()
        g[-1] += 1 / cap
        H[-1][-1] += 1 / (cap * cap)
        for kind, s, ln, u, mu in cones:
            if kind == "ray":
                q = ln * x[s] - t
                if not q > 0:
                    return None
                val -= q.log()
                d = {s: ln, n - 1: arb(-1)}
                for a, da in d.items():
                    g[a] -= da / q
                    for c, dc in d.items():
                        H[a][c] += da * dc / (q * q)
                continue
            f = x[s:s + 3]
            a_ = u[0] * f[0] + u[1] * f[1] + u[2] * f[2]
            w = mu * a_ - t
            ff = f[0] * f[0] + f[1] * f[1] + f[2] * f[2]
            psi = w * w - (ff - a_ * a_)
            if not (w > 0 and psi > 0):
                return None
            val -= psi.log()
            # d psi / d f = 2 w mu u - 2 f + 2 a u ; d psi / d t = -2 w
            idx = [s, s + 1, s + 2, n - 1]
            dpsi = [2 * w * mu * u[j] - 2 * f[j] + 2 * a_ * u[j] for j in range(3)] + [-2 * w]
            # second derivatives of psi
            d2 = [[zero] * 4 for _ in range(4)]
            for j in range(3):
                for kk in range(3):
                    d2[j][kk] = 2 * mu * mu * u[j] * u[kk] + 2 * u[j] * u[kk] - (2 if j == kk else 0)
                d2[j][3] = d2[3][j] = -2 * mu * u[j]
            d2[3][3] = arb(2)
            for j in range(4):
                g[idx[j]] -= dpsi[j] / psi
                for kk in range(4):
                    H[idx[j]][idx[kk]] += -d2[j][kk] / psi + dpsi[j] * dpsi[kk] / (psi * psi)
        return val, g, H

    steps = 0
    log.update(steps=0, stages=0, t=None, upper=None, end="steps")
    while steps < MAX_NEWTON:
        log["stages"] += 1
        # centre for this tau
        for _ in range(40):
            steps += 1
            tm = terms(x)
            log["steps"] = steps
            if tm is None:  # pragma: no cover (iterates stay in the domain by the line search)
                log["end"] = "domain"
                return
            val, g, H = tm
            grad = list(g)
            grad[-1] -= tau
            K = arb_mat(n + p, n + p)
            rhs = arb_mat(n + p, 1)
            for a in range(n):
                for c in range(n):
                    K[a, c] = H[a][c]
                rhs[a, 0] = -grad[a]
            for r in range(p):
                for c in range(n):
                    K[n + r, c] = A[r][c]
                    K[c, n + r] = A[r][c]
                res = b[r] - sum((A[r][c] * x[c] for c in range(n)), zero)
                rhs[n + r, 0] = res
            try:  # midpoints only: the rigorous bounds of an ill-conditioned system are useless here
                sol = K.solve(rhs, algorithm="approx")
            except (ZeroDivisionError, ValueError):
                log["end"] = "singular"
                return
            dx = [sol[a, 0] for a in range(n)]
            nu = [sol[n + r, 0] for r in range(p)]
            dec = float((-sum((grad[a] * dx[a] for a in range(n)), zero)).mid())  # Newton decrement^2
            if dec < 1e-40:  # centred (far below what the caller's rounding needs)
                break
            phi0 = val - tau * x[-1]
            s = arb(1)
            for _ in range(60):
                y = [(x[a] + s * dx[a]).mid() for a in range(n)]
                tm2 = terms(y)
                # compared at the midpoints: the balls' radii (2^-200 or so) would otherwise
                # make every comparison of two nearly equal values undecided
                if tm2 is not None and float((tm2[0] - tau * y[-1] - phi0).mid()) <= -float(s.mid()) * dec / 4:
                    break
                s = s / 2
            else:
                log["end"] = "line search"
                return
            x = y
        t = x[-1]
        log["t"] = float(t.mid())
        log["upper"] = float((t + m / tau).mid())  # the barrier's bound on the margin
        # nu solves the KKT system of the step: at the centre, -nu / tau approximates the
        # multipliers of A's rows for the margin problem
        if t > 0:
            yield "primal", [_frac(v) for v in x[:nf]]
        elif t + m / tau < 0:
            yield "dual", [_frac(v / tau) for v in nu[:6]]
        tau = tau * 8
        if float((m / tau).mid()) < 2.0 ** (-PREC // 2):
            log["end"] = "gap"
            return
