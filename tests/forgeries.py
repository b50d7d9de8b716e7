"""Certificates forged with the radicand "0" (issue 11, item 1), built exactly.

sqrt(0) = 0, so a number ``a + b sqrt(0)`` is just ``a``; a checker that
takes sqrt(D) > 0 for granted reads its sign as sign(b) wherever a = 0.
`zero_root_forgery` builds, for a grasp, forces ``a_i + sqrt(0) b_i`` and a
wrench ``sqrt(0) u`` whose b-parts satisfy every sign test such a checker
makes, so it claims any verdict: used to test that `closure.verify` rejects
them (and, run against the old checker, that it accepted them).
"""

import itertools
from fractions import Fraction


def _solve(A, b):
    """A solution of the square linear system A x = b in Fractions, or None if singular."""
    n = len(A)
    M = [list(map(Fraction, r)) + [Fraction(v)] for r, v in zip(A, b)]
    for col in range(n):
        piv = next((i for i in range(col, n) if M[i][col] != 0), None)
        if piv is None:
            return None
        M[col], M[piv] = M[piv], M[col]
        for i in range(n):
            if i != col and M[i][col] != 0:
                f = M[i][col] / M[col][col]
                M[i] = [x - f * y for x, y in zip(M[i], M[col])]
    return [M[i][n] / M[i][i] for i in range(n)]


def _sub(a, b):
    return [x - y for x, y in zip(a, b)]


def _dot(a, b):
    return sum((x * y for x, y in zip(a, b)), Fraction(0))


def _cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def _squeezes(c, s):
    """The internal force of squeeze coefficients s = (s12, s13, s23): f_i pulls toward c_j."""
    a, b, e = s
    return [[a * x + b * y for x, y in zip(_sub(c[1], c[0]), _sub(c[2], c[0]))],
            [a * x + e * y for x, y in zip(_sub(c[0], c[1]), _sub(c[2], c[1]))],
            [b * x + e * y for x, y in zip(_sub(c[0], c[2]), _sub(c[1], c[2]))]]


def _g(c, wf, wt, i):
    if len(c[0]) == 2:
        return [wf[0] - wt[0] * c[i][1], wf[1] + wt[0] * c[i][0]]
    return [x + y for x, y in zip(wf, _cross(wt, c[i]))]


def _num(r, b):
    return [str(Fraction(r)), str(Fraction(b))]


def zero_root_forgery(points, normals, verdict):
    """A certificate with radicands ["0"] claiming `verdict` for this grasp, or None.

    Forces sqrt(0) g with g an internal force (squeezes, non-collinear
    contacts) with g_i . n_i = 1 at every contact; wrench sqrt(0) u with
    -g_i(u) . n_i = 1 at every contact. Every value is zero, every b-part
    passes the tests.
    """
    c = [[Fraction(float(x)) for x in r] for r in points]
    n = [[Fraction(float(x)) for x in r] for r in normals]
    d = len(c[0])
    out = {"format": "closure-certificate/1", "verdict": verdict, "dimension": d, "radicands": ["0"]}
    if verdict in ("FORCE_CLOSURE", "EQUILIBRIUM"):
        cols = [_squeezes(c, e) for e in ([1, 0, 0], [0, 1, 0], [0, 0, 1])]
        A = [[_dot(cols[k][i], n[i]) for k in range(3)] for i in range(3)]
        s = _solve(A, [1, 1, 1])
        if s is None:
            return None
        g = _squeezes(c, s)
        out["internal_force"] = [[_num(0, x) for x in f] for f in g]
    if verdict in ("EQUILIBRIUM", "NO_EQUILIBRIUM"):
        k = 3 if d == 2 else 6
        basis = [[Fraction(int(j == m)) for j in range(k)] for m in range(k)]
        rows = []
        for i in range(3):
            row = []
            for e in basis:
                wf, wt = e[:d], e[d:]
                row.append(-_dot(_g(c, wf, wt, i), n[i]))
            rows.append(row)
        # three equations in k unknowns: solve on the first three columns that work
        for cols_ in itertools.combinations(range(k), 3):
            s = _solve([[r[j] for j in cols_] for r in rows], [1, 1, 1])
            if s is not None:
                u = [Fraction(0)] * k
                for j, v in zip(cols_, s):
                    u[j] = v
                break
        else:
            return None
        wf, wt = u[:d], u[d:]
        out["wrench"] = {"force": [_num(0, x) for x in wf],
                         "torque": _num(0, wt[0]) if d == 2 else [_num(0, x) for x in wt]}
    return out


def zero_root_fc_forgery(points, normals, mu, cert):
    """FORCE_CLOSURE claimed from an EQUILIBRIUM certificate `cert` with rational
    forces a: forces a_i + sqrt(0) b_i, b internal, with the b-part of
    |n|^2 |f|^2 - (1 + mu^2)(f.n)^2 negative wherever a_i is on its cone's
    boundary (a checker reading sqrt(0) as positive then sees every force
    strictly inside). None if `cert` does not allow it.
    """
    if cert.get("verdict") != "EQUILIBRIUM" or "radicands" in cert:
        return None
    c = [[Fraction(float(x)) for x in r] for r in points]
    n = [[Fraction(float(x)) for x in r] for r in normals]
    m = [Fraction(float(x)) for x in (mu if isinstance(mu, (list, tuple)) else [mu] * 3)]
    a = [[Fraction(x) for x in f] for f in cert["internal_force"]]
    cols = [_squeezes(c, e) for e in ([1, 0, 0], [0, 1, 0], [0, 0, 1])]
    rows, rhs = [], []

    def B(i):  # the sqrt(0)-part of |n|^2 |f|^2 - (1 + mu^2)(f.n)^2, linear in the squeezes
        an = _dot(a[i], n[i])
        return [2 * (_dot(n[i], n[i]) * _dot(a[i], col[i]) - (1 + m[i] ** 2) * an * _dot(col[i], n[i]))
                for col in cols]

    for i in range(3):
        an = _dot(a[i], n[i])
        if an < 0:
            return None
        A = _dot(n[i], n[i]) * _dot(a[i], a[i]) - (1 + m[i] ** 2) * an * an
        if m[i] == 0:  # a ray: the strict test asks f.n > 0 and the quadratic form = 0
            if an == 0:  # (for a nonzero a on the ray, B = 0 whatever b is)
                rows.append([_dot(col[i], n[i]) for col in cols])
                rhs.append(1)
        elif an == 0:
            return None  # a zero force cannot be made to look strict in a proper cone
        elif A == 0:  # on the boundary: make the sqrt(0)-part negative
            rows.append(B(i))
            rhs.append(-1)
    if not rows:
        return None
    for keep in itertools.combinations(range(3), len(rows)):
        s = _solve([[r[k] for k in keep] for r in rows], rhs)
        if s is not None:
            full = [Fraction(0)] * 3
            for k, v in zip(keep, s):
                full[k] = v
            break
    else:
        return None
    b = _squeezes(c, full)
    return {"format": "closure-certificate/1", "verdict": "FORCE_CLOSURE", "dimension": len(c[0]),
            "radicands": ["0"], "internal_force": [[_num(x, y) for x, y in zip(fa, fb)] for fa, fb in zip(a, b)]}
