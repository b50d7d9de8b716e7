"""Internal forces: linear parametrisations of the kernel of the grasp map.

An internal force is f = (f_1, f_2, f_3) with G f = 0 (zero net force and
moment). Each parametrisation gives, for contact i, vectors ``M[i][k]`` with
``f_i = sum_k x_k M[i][k]`` for x in R^m, injective, covering every
internal force of the plane (or of the contact plane in 3-D):

* `squeeze` (non-collinear contacts, m = 3): the pairwise squeezes of
  docs/design.md, section "The decision procedure", x = (a, b, c):
  ``f_1 = a(c2-c1) + b(c3-c1)``, ``f_2 = a(c1-c2) + c(c3-c2)``,
  ``f_3 = b(c1-c3) + c(c2-c3)``.
* `collinear_2d` (2-D, contacts on one line L, not all equal, m = 3): forces
  along L with zero sum, plus perpendicular parts ``gamma_i q`` with
  ``gamma = (t2-t3, t3-t1, t1-t2)`` (t_i the abscissae on L).
* `coincident_2d` (2-D, one point, m = 4): any f_1, f_2, and f_3 = -f_1-f_2.

Formulas are generic over the number type (AF, Fraction, Surd).
"""

from __future__ import annotations

from closure.exact.vector import sub

__all__ = ["PAIR", "squeeze", "collinear_2d", "coincident_2d", "force"]

# coordinate of the squeeze between contacts (i, j): a = (0, 1), b = (0, 2), c = (1, 2)
PAIR = {(0, 1): 0, (1, 0): 0, (0, 2): 1, (2, 0): 1, (1, 2): 2, (2, 1): 2}



def squeeze(c, zero):
    d = len(c[0])
    M = []
    for i in range(3):
        cols = [[zero] * d for _ in range(3)]
        for j in range(3):
            if j != i:
                cols[PAIR[(i, j)]] = sub(c[j], c[i])
        M.append(cols)
    return M


def collinear_2d(c, base: int, other: int, zero):
    """c[base] != c[other]; L has direction ell = c[other] - c[base]."""
    ell = sub(c[other], c[base])
    perp = [-ell[1], ell[0]]
    t = [sum(a * b for a, b in zip(sub(c[i], c[base]), ell)) for i in range(3)]
    gamma = [t[1] - t[2], t[2] - t[0], t[0] - t[1]]
    neg = [-x for x in ell]
    along = [[ell, [zero, zero]], [[zero, zero], ell], [neg, neg]]
    return [
        [along[i][0], along[i][1], [gamma[i] * perp[0], gamma[i] * perp[1]]]
        for i in range(3)
    ]


def coincident_2d(zero, one):
    z, o = zero, one
    e = [[o, z], [z, o]]
    ne = [[-o, z], [z, -o]]
    zz = [z, z]
    return [
        [e[0], e[1], zz, zz],
        [zz, zz, e[0], e[1]],
        [ne[0], ne[1], ne[0], ne[1]],
    ]


def force(M, x):
    """f_i = sum_k x_k M[i][k], for each contact."""
    out = []
    for cols in M:
        d = len(cols[0])
        f = [0] * d
        for k, col in enumerate(cols):
            if x[k] == 0:
                continue
            for j in range(d):
                f[j] = f[j] + x[k] * col[j]
        out.append(f)
    return out
