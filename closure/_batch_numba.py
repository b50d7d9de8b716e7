"""The batch kernel of `closure.batch`, compiled with numba.

A row is decided only where every sign it needs is certain; otherwise it is
left to the exact path. Values up to the point-test rows carry running
absolute error bounds (as in the numpy kernel); the point test itself works
in relative error: its rows have two structural zeros each, so every value
it needs is a single product, a 2x2 minor or a sum of two triple products,
bounded by one constant per grasp (`_relative_bounds`). 3-D grasps run one
per loop iteration; planar grasps run their point test LANES grasps at a time
in branch-free loops that the compiler vectorises. Rows are spread over the
cores with ``prange``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

U2 = 2.0 ** -52
ETA = 2.0 ** -1074
SAFETY = 1.0 + 2.0 ** -40
FC, EQ, NO = 2, 1, 0
PA = np.array([a for a in range(6) for b in range(a + 1, 6)], dtype=np.int64)
PB = np.array([b for a in range(6) for b in range(a + 1, 6)], dtype=np.int64)
# squeeze coordinates of contact i's two coordinates (pair with j, pair with k), j < k the others
COORD = np.array([[0, 1], [0, 2], [1, 2]], dtype=np.int64)


@njit(inline="always", cache=True)
def _mul(a, ae, b, be):
    v = a * b
    return v, abs(a) * be + abs(b) * ae + ae * be + U2 * abs(v) + ETA


@njit(inline="always", cache=True)
def _add(a, ae, b, be):
    v = a + b
    return v, ae + be + U2 * abs(v)


@njit(inline="always", cache=True)
def _sub(a, ae, b, be):
    v = a - b
    return v, ae + be + U2 * abs(v)


@njit(inline="always", cache=True)
def _sign(v, e):
    """-1, 0 (never certain here), 1, or 2 for unsure."""
    if not (math.isfinite(v) and math.isfinite(e)):
        return 2
    if abs(v) > e * SAFETY:
        return 1 if v > 0 else -1
    return 2


@njit(inline="always", cache=True)
def _dot3(x, xe, y, ye):
    s, se = _mul(x[0], xe[0], y[0], ye[0])
    t, te = _mul(x[1], xe[1], y[1], ye[1])
    s, se = _add(s, se, t, te)
    t, te = _mul(x[2], xe[2], y[2], ye[2])
    return _add(s, se, t, te)


#: the point test works in relative error: every structural non-zero entry of H
#: must lie in [RANGE_LO, RANGE_HI] (so products of three neither underflow nor
#: overflow) and carry a relative error bound rho <= RHO_MAX (so the first-order
#: constants below are safe); otherwise the row goes to the exact path
RANGE_LO = 2.0 ** -300
RANGE_HI = 2.0 ** 300
RHO_MAX = 2.0 ** -20


@njit(inline="always", cache=True)
def _relative_bounds(H, He):
    """(good, C3, C2): the point test's error constants from the largest relative
    error rho of the structural non-zero H entries; good is False when an entry
    is out of range or rho > RHO_MAX (then the row goes to the exact path)."""
    rho = 0.0
    for r in range(6):
        z = 2 - r // 2
        for t in range(3):
            if t == z:
                continue
            h = abs(H[r, t])
            if not (h >= RANGE_LO and h <= RANGE_HI):
                return False, 0.0, 0.0
            q = He[r, t] / h
            if not q <= RHO_MAX:
                return False, 0.0, 0.0
            if q > rho:
                rho = q
    return True, 3.02 * rho + 4.0 * U2, 2.02 * rho + 3.0 * U2


@njit(cache=True)
def _point_test(H, He, sg, strict):
    """The 6-row point test on H (6, 3) with absolute error bounds He. (code, ok).

    Row r belongs to contact r // 2 and is exactly zero at coordinate
    2 - r // 2, so the candidate of two rows of different contacts has single
    products as coordinates, and a row's value on it is a sum of two triple
    products T1 + T2 of H entries. With rho the largest relative error of an
    H entry, |exact - float| <= (3 rho + 3u)(|T1| + |T2|) to first order
    (rho, u <= 2^-20), bounded by C3 below; the two rows of one contact give
    a candidate with one coordinate, a 2x2 determinant, bounded by C2, and
    every other row's value on it is a single product whose sign is exact.
    Same-sign terms need no bound at all.
    """
    good, c3, c2 = _relative_bounds(H, He)
    if not good:
        return NO, False
    passing = False
    for r in range(6):
        strict[r] = False
    for p in range(15):
        a, b = PA[p], PB[p]
        allpos = True
        allneg = True
        for r in range(6):
            sg[r] = 0
        if a // 2 == b // 2:  # rows 2i, 2i+1: the candidate is X_z e_z, z = 2 - i
            z = 2 - a // 2
            t1, t2 = (z + 1) % 3, (z + 2) % 3
            p1 = H[a, t1] * H[b, t2]
            p2 = H[a, t2] * H[b, t1]
            x = p1 - p2
            if not abs(x) > c2 * (abs(p1) + abs(p2)) * SAFETY:
                return NO, False
            sx = 1 if x > 0 else -1
            for r in range(6):
                if r == a or r == b:
                    continue
                s = sx if H[r, z] > 0 else -sx
                sg[r] = s
                if s < 0:
                    allpos = False
                else:
                    allneg = False
                if not allpos and not allneg:
                    break
        else:
            X0 = H[a, 1] * H[b, 2] - H[a, 2] * H[b, 1]  # one term is an exact zero
            X1 = H[a, 2] * H[b, 0] - H[a, 0] * H[b, 2]
            X2 = H[a, 0] * H[b, 1] - H[a, 1] * H[b, 0]
            npos = nneg = 0
            unsure = False
            for r in range(6):
                if r == a or r == b:
                    continue  # a row is zero on the candidate it generates
                z = 2 - r // 2
                if z == 0:
                    T1, T2 = H[r, 1] * X1, H[r, 2] * X2
                elif z == 1:
                    T1, T2 = H[r, 0] * X0, H[r, 2] * X2
                else:
                    T1, T2 = H[r, 0] * X0, H[r, 1] * X1
                v = T1 + T2
                # same-sign terms always pass this test (|v| >= (1 - u)(|T1| + |T2|)): no branch on signs
                sure = abs(v) > c3 * (abs(T1) + abs(T2)) * SAFETY
                s = (v > 0) - (v < 0)
                sg[r] = s if sure else 0
                unsure |= not sure
                npos += sure and v > 0
                nneg += sure and v < 0
            if npos and nneg:
                continue  # fails a row on each side, whatever the unsure rows are
            if unsure:
                return NO, False
            allpos, allneg = nneg == 0, npos == 0
        if allpos:
            passing = True
            for r in range(6):
                if sg[r] > 0:
                    strict[r] = True
        if allneg:
            passing = True
            for r in range(6):
                if sg[r] < 0:
                    strict[r] = True
        if passing and strict[0] and strict[1] and strict[2] and strict[3] and strict[4] and strict[5]:
            return FC, True  # every row is strict somewhere: the remaining candidates cannot change that
    if passing:
        for r in range(6):
            if not strict[r]:
                return EQ, True
        return FC, True
    return NO, True


@njit(inline="always", cache=True)
def _one_3d(c, n, mu, H, He, sg, strict, u, ue, v, ve, nz, W, We, d, de):
    # not collinear, certainly
    ux, uxe = _sub(c[1, 0], 0.0, c[0, 0], 0.0)
    uy, uye = _sub(c[1, 1], 0.0, c[0, 1], 0.0)
    uz, uze = _sub(c[1, 2], 0.0, c[0, 2], 0.0)
    vx, vxe = _sub(c[2, 0], 0.0, c[0, 0], 0.0)
    vy, vye = _sub(c[2, 1], 0.0, c[0, 1], 0.0)
    vz, vze = _sub(c[2, 2], 0.0, c[0, 2], 0.0)
    a1, a1e = _mul(uy, uye, vz, vze)
    a2, a2e = _mul(uz, uze, vy, vye)
    b1, b1e = _mul(uz, uze, vx, vxe)
    b2, b2e = _mul(ux, uxe, vz, vze)
    c1, c1e = _mul(ux, uxe, vy, vye)
    c2, c2e = _mul(uy, uye, vx, vxe)
    n0, n0e = _sub(a1, a1e, a2, a2e)
    n1, n1e = _sub(b1, b1e, b2, b2e)
    n2, n2e = _sub(c1, c1e, c2, c2e)
    s0, s1, s2 = _sign(n0, n0e), _sign(n1, n1e), _sign(n2, n2e)
    if not (s0 == 1 or s0 == -1 or s1 == 1 or s1 == -1 or s2 == 1 or s2 == -1):
        return NO, False
    # Classify the planar cones first, from the plane normal nu (cheap):
    # Z = (1+mu^2)(n.nu)^2 - mu^2 |n|^2 |nu|^2 is > 0 when the plane misses the
    # cone (sin beta > sin alpha), < 0 when it cuts it, 0 when it touches.
    # Two cones that hold only zero force decide the grasp at once.
    nux, nuxe = n0, n0e
    nuy, nuye = n1, n1e
    nuz, nuze = n2, n2e
    a, ae = _mul(nux, nuxe, nux, nuxe)
    b, be = _mul(nuy, nuye, nuy, nuye)
    a, ae = _add(a, ae, b, be)
    b, be = _mul(nuz, nuze, nuz, nuze)
    nn2, nn2e = _add(a, ae, b, be)  # |nu|^2
    nzero = 0
    zi = -1
    for i in range(3):
        m2, m2e = _mul(mu[i], 0.0, mu[i], 0.0)
        W[i], We[i] = _add(1.0, 0.0, m2, m2e)
        a, ae = _mul(n[i, 0], 0.0, nux, nuxe)
        b, be = _mul(n[i, 1], 0.0, nuy, nuye)
        a, ae = _add(a, ae, b, be)
        b, be = _mul(n[i, 2], 0.0, nuz, nuze)
        nd, nde = _add(a, ae, b, be)  # n . nu
        a, ae = _mul(n[i, 0], 0.0, n[i, 0], 0.0)
        b, be = _mul(n[i, 1], 0.0, n[i, 1], 0.0)
        a, ae = _add(a, ae, b, be)
        b, be = _mul(n[i, 2], 0.0, n[i, 2], 0.0)
        nn, nne = _add(a, ae, b, be)  # |n|^2
        a, ae = _mul(nd, nde, nd, nde)
        a, ae = _mul(W[i], We[i], a, ae)
        b, be = _mul(m2, m2e, nn, nne)
        b, be = _mul(b, be, nn2, nn2e)
        z, ze = _sub(a, ae, b, be)
        sz = _sign(z, ze)
        if sz == 2:
            return NO, False
        if sz > 0:
            nzero += 1
            zi = i
    if nzero >= 2:
        return NO, True
    if nzero == 0:
        return _wedges(c, n, mu, H, He, sg, strict, u, ue, v, ve, nz, W, We)
    return _squeeze(c, n, zi, W, We, d, de, nz)


@njit(cache=True)
def _wedges(c, n, mu, H, He, sg, strict, u, ue, v, ve, nz, W, We):
    """Three wedges (D > 0 for all, known): the 6-row point test."""
    H[:, :] = 0.0
    He[:, :] = 0.0
    for i in range(3):
        j = 1 if i == 0 else 0
        k = 1 if i == 2 else 2
        for t in range(3):
            u[t], ue[t] = _sub(c[j, t], 0.0, c[i, t], 0.0)
            v[t], ve[t] = _sub(c[k, t], 0.0, c[i, t], 0.0)
        ni = n[i]
        nn, nne = _dot3(ni, nz, ni, nz)
        un, une = _dot3(u, ue, ni, nz)
        vn, vne = _dot3(v, ve, ni, nz)
        uu, uue = _dot3(u, ue, u, ue)
        vv, vve = _dot3(v, ve, v, ve)
        uv, uve = _dot3(u, ue, v, ve)
        x, xe = _mul(nn, nne, uu, uue)
        y, ye = _mul(un, une, un, une)
        y, ye = _mul(W[i], We[i], y, ye)
        A, Ae = _sub(x, xe, y, ye)
        x, xe = _mul(nn, nne, uv, uve)
        y, ye = _mul(un, une, vn, vne)
        y, ye = _mul(W[i], We[i], y, ye)
        B, Be = _sub(x, xe, y, ye)
        x, xe = _mul(nn, nne, vv, vve)
        y, ye = _mul(vn, vne, vn, vne)
        y, ye = _mul(W[i], We[i], y, ye)
        C, Ce = _sub(x, xe, y, ye)
        x, xe = _mul(B, Be, B, Be)
        y, ye = _mul(A, Ae, C, Ce)
        D, De = _sub(x, xe, y, ye)
        sA = _sign(A, Ae)
        if sA == 2:
            return NO, False
        r = math.sqrt(max(D, 0.0))
        prop = math.sqrt(De)
        if r > 0.0:
            prop = min(prop, De / r)
        re = prop * (1.0 + 2.0 ** -50) + U2 * r + ETA
        x, xe = _mul(vv, vve, un, une)
        y, ye = _mul(uv, uve, vn, vne)
        yn0, yn0e = _sub(x, xe, y, ye)
        x, xe = _mul(uu, uue, vn, vne)
        y, ye = _mul(uv, uve, un, une)
        yn1, yn1e = _sub(x, xe, y, ye)
        for h in range(2):
            if h == 0:
                L1, L1e = _sub(B, Be, r, re)
            else:
                L1, L1e = _add(B, Be, r, re)
            x, xe = _mul(A, Ae, yn0, yn0e)
            y, ye = _mul(L1, L1e, yn1, yn1e)
            s, se = _add(x, xe, y, ye)
            orient = _sign(s, se)
            if orient == 2:
                return NO, False
            row = 2 * i + h
            H[row, COORD[i, 0]] = A * orient
            He[row, COORD[i, 0]] = Ae
            H[row, COORD[i, 1]] = L1 * orient
            He[row, COORD[i, 1]] = L1e
    return _point_test(H, He, sg, strict)


@njit(inline="always", cache=True)
def _squeeze(c, n, zi, W, We, d, de, nz):
    """Contact zi holds only zero force: the squeeze between the other two."""
    j = 1 if zi == 0 else 0
    k = 1 if zi == 2 else 2
    for t in range(3):
        d[t], de[t] = _sub(c[k, t], 0.0, c[j, t], 0.0)
    sa0 = sa1 = sq0 = sq1 = 0
    for h in range(2):
        q = j if h == 0 else k
        nq = n[q]
        fn, fne = _dot3(d, de, nq, nz)
        nn, nne = _dot3(nq, nz, nq, nz)
        ff, ffe = _dot3(d, de, d, de)
        x, xe = _mul(nn, nne, ff, ffe)
        y, ye = _mul(fn, fne, fn, fne)
        y, ye = _mul(W[q], We[q], y, ye)
        qq, qqe = _sub(x, xe, y, ye)
        a_, q_ = _sign(fn, fne), _sign(qq, qqe)
        if q_ == 2:
            return NO, False
        if q_ > 0:
            a_ = 0  # outside the double cone: f.n does not matter (it may be exactly 0)
        elif a_ == 2:
            return NO, False
        if h == 0:
            sa0, sq0 = a_, q_
        else:
            sa1, sq1 = a_, q_
    if sq0 < 0 and sq1 < 0 and sa0 * sa1 < 0:
        return EQ, True
    return NO, True


@njit(inline="always", cache=True)
def _rows_2d(c, n, mu, H, He):
    """Fill the six point-test rows of a planar grasp; False: leave it to the exact path."""
    for i in range(3):
        if not mu[i] > 0.0:
            return False
    ux, uxe = _sub(c[1, 0], 0.0, c[0, 0], 0.0)
    uy, uye = _sub(c[1, 1], 0.0, c[0, 1], 0.0)
    vx, vxe = _sub(c[2, 0], 0.0, c[0, 0], 0.0)
    vy, vye = _sub(c[2, 1], 0.0, c[0, 1], 0.0)
    a, ae = _mul(ux, uxe, vy, vye)
    b, be = _mul(uy, uye, vx, vxe)
    o, oe = _sub(a, ae, b, be)
    if _sign(o, oe) == 2:
        return False
    H[:, :] = 0.0
    He[:, :] = 0.0
    for i in range(3):
        j = 1 if i == 0 else 0
        k = 1 if i == 2 else 2
        mx, mxe = _mul(mu[i], 0.0, n[i, 0], 0.0)
        my, mye = _mul(mu[i], 0.0, n[i, 1], 0.0)
        for h in range(2):
            if h == 0:  # mu n - perp(n), perp(x, y) = (-y, x)
                ax, axe = _add(mx, mxe, n[i, 1], 0.0)
                ay, aye = _sub(my, mye, n[i, 0], 0.0)
            else:
                ax, axe = _sub(mx, mxe, n[i, 1], 0.0)
                ay, aye = _add(my, mye, n[i, 0], 0.0)
            for q in range(2):
                other = j if q == 0 else k
                dx, dxe = _sub(c[other, 0], 0.0, c[i, 0], 0.0)
                dy, dye = _sub(c[other, 1], 0.0, c[i, 1], 0.0)
                s1, s1e = _mul(ax, axe, dx, dxe)
                s2, s2e = _mul(ay, aye, dy, dye)
                val, vale = _add(s1, s1e, s2, s2e)
                H[2 * i + h, COORD[i, q]] = val
                He[2 * i + h, COORD[i, q]] = vale
    return True


BLOCK = 2048


@njit(inline="always", cache=True)
def _invalid(c, n, mu):
    """Non-finite values, a zero normal, or a negative friction coefficient."""
    for i in range(3):
        if not (math.isfinite(mu[i]) and mu[i] >= 0.0):
            return True
        nonzero = False
        for t in range(c.shape[1]):
            if not (math.isfinite(c[i, t]) and math.isfinite(n[i, t])):
                return True
            if n[i, t] != 0.0:
                nonzero = True
        if not nonzero:
            return True
    return False


#: rows whose largest |coordinate| (or a normal whose largest component) lies outside
#: [2^-SCALE_AT, 2^SCALE_AT] are rescaled by a power of two first
SCALE_AT = 2.0 ** 100


@njit(inline="always", cache=True)
def _rescaled(A, out, per_contact):
    """Copy A (3, d) into out, scaled by powers of two to magnitudes near 1 (one factor, or
    one per contact) where an entry is far from 1 and the scaling is exact; True if it scaled. Verdicts do not
    change under positive scaling of the points or of each normal; exactness is checked by
    scaling back, so a row whose entries would leave the normal range is copied as given."""
    need = False
    for i in range(3):
        for t in range(A.shape[1]):
            a = abs(A[i, t])
            out[i, t] = A[i, t]
            if a > SCALE_AT or (a < 1.0 / SCALE_AT and a != 0.0):
                need = True
    if not need:
        return False
    scaled = False
    for g in range(3 if per_contact else 1):
        lo, hi = (g, g + 1) if per_contact else (0, 3)
        m = 0.0
        for i in range(lo, hi):
            for t in range(A.shape[1]):
                m = max(m, abs(A[i, t]))
        if not (m > 0.0 and m < math.inf):
            continue
        e = math.frexp(m)[1]
        down, up = math.ldexp(1.0, -e), math.ldexp(1.0, e)
        exact = True
        for i in range(lo, hi):
            for t in range(A.shape[1]):
                exact = exact and (A[i, t] * down) * up == A[i, t]
        if exact and e != 0:
            scaled = True
            for i in range(lo, hi):
                for t in range(A.shape[1]):
                    out[i, t] = A[i, t] * down
    return scaled


@njit(inline="always", cache=True)
def _workspace():
    """Per-block scratch arrays: H, He (6, 3), sg, strict (6,), then 3-vectors for 3-D."""
    return (np.zeros((6, 3)), np.zeros((6, 3)), np.empty(6, dtype=np.int64), np.empty(6, dtype=np.bool_),
            np.empty(3), np.empty(3), np.empty(3), np.empty(3), np.zeros(3), np.empty(3), np.empty(3),
            np.empty(3), np.empty(3))


@njit(parallel=True, cache=True)
def kernel_3d(P, N, M, codes, ok, bad):
    """Decide 3-D rows in place: codes[k], ok[k] (False: leave row k to the exact path)."""
    n = P.shape[0]
    nblocks = (n + BLOCK - 1) // BLOCK
    for blk in prange(nblocks):
        H, He, sg, strict, u, ue, v, ve, nz, W, We, d, de = _workspace()
        cs, ns = np.empty((3, 3)), np.empty((3, 3))
        for k in range(blk * BLOCK, min(n, (blk + 1) * BLOCK)):
            bad[k] = _invalid(P[k], N[k], M[k])
            if bad[k]:
                codes[k], ok[k] = -2, False
            else:
                code, good = _one_3d(P[k], N[k], M[k], H, He, sg, strict, u, ue, v, ve, nz, W, We, d, de)
                if not good and (_rescaled(P[k], cs, False) | _rescaled(N[k], ns, True)):
                    # far from 1 (huge or tiny): again, exactly rescaled (only after a failure: no cost
                    # for the rows the first attempt decides)
                    code, good = _one_3d(cs, ns, M[k], H, He, sg, strict, u, ue, v, ve, nz, W, We, d, de)
                codes[k], ok[k] = code, good


#: planar grasps per pass of the vectorised point test (the work arrays stay in L1)
LANES = 128


@njit(cache=True)
def _block_point_test(S, C3, C2, m, codes, oks, W):
    """The point test of `_point_test` for m grasps at once, lane g = grasp g.

    S: (6, 3, LANES) rows (structural zeros included), C3, C2: each lane's
    error constants. Same signs, same bounds, same decisions as
    `_point_test`, but every candidate is evaluated for all lanes in
    branch-free loops the compiler vectorises. A lane's verdict is certain
    when no candidate it needed was unsure, or when force closure was
    established by certain candidates alone (more candidates cannot undo it).
    """
    passing, uns, npos, nneg, cu, X0, X1, X2 = W[0], W[1], W[2], W[3], W[4], W[5], W[6], W[7]
    sgp, sgn, strict, plus, minus = W[8:14], W[14:20], W[20:26], W[26], W[27]
    for g in range(m):
        passing[g] = 0.0
        uns[g] = 0.0
    for r in range(6):
        for g in range(m):
            strict[r, g] = 0.0
    for p in range(15):
        a, b = PA[p], PB[p]
        for g in range(m):
            npos[g] = 0.0
            nneg[g] = 0.0
            cu[g] = 0.0
            sgp[a, g] = sgn[a, g] = sgp[b, g] = sgn[b, g] = 0.0
        if a // 2 == b // 2:  # rows 2i, 2i+1: the candidate is X_z e_z, z = 2 - i
            z = 2 - a // 2
            t1, t2 = (z + 1) % 3, (z + 2) % 3
            a1, a2, b1, b2 = S[a, t1], S[a, t2], S[b, t1], S[b, t2]
            for g in range(m):
                p1 = a1[g] * b2[g]
                p2 = a2[g] * b1[g]
                x = p1 - p2
                X0[g] = x
                cu[g] = 0.0 if abs(x) > C2[g] * (abs(p1) + abs(p2)) * SAFETY else 1.0
            for r in range(6):
                if r == a or r == b:
                    continue
                hz, sp, sn = S[r, z], sgp[r], sgn[r]
                for g in range(m):
                    v = hz[g] * X0[g]  # a single product of exactly signed factors
                    pos = 1.0 if v > 0 else 0.0
                    neg = 1.0 if v < 0 else 0.0
                    npos[g] += pos
                    nneg[g] += neg
                    sp[g] = pos
                    sn[g] = neg
        else:
            a0, a1, a2, b0, b1, b2 = S[a, 0], S[a, 1], S[a, 2], S[b, 0], S[b, 1], S[b, 2]
            for g in range(m):  # one term of each 2x2 minor is an exact zero
                X0[g] = a1[g] * b2[g] - a2[g] * b1[g]
                X1[g] = a2[g] * b0[g] - a0[g] * b2[g]
                X2[g] = a0[g] * b1[g] - a1[g] * b0[g]
            for r in range(6):
                if r == a or r == b:
                    continue
                z = 2 - r // 2
                if z == 0:
                    h1, x1, h2, x2 = S[r, 1], X1, S[r, 2], X2
                elif z == 1:
                    h1, x1, h2, x2 = S[r, 0], X0, S[r, 2], X2
                else:
                    h1, x1, h2, x2 = S[r, 0], X0, S[r, 1], X1
                sp, sn = sgp[r], sgn[r]
                for g in range(m):
                    T1, T2 = h1[g] * x1[g], h2[g] * x2[g]
                    v = T1 + T2
                    sure = abs(v) > C3[g] * (abs(T1) + abs(T2)) * SAFETY
                    pos = 1.0 if (sure and v > 0) else 0.0
                    neg = 1.0 if (sure and v < 0) else 0.0
                    npos[g] += pos
                    nneg[g] += neg
                    cu[g] += 0.0 if sure else 1.0
                    sp[g] = pos
                    sn[g] = neg
        for g in range(m):
            fails = npos[g] > 0 and nneg[g] > 0  # a certain row on each side: out, whatever is unsure
            uns[g] = max(uns[g], 0.0 if fails else min(cu[g], 1.0))
            good = cu[g] == 0 and not fails
            plus[g] = 1.0 if (good and nneg[g] == 0) else 0.0
            minus[g] = 1.0 if (good and npos[g] == 0) else 0.0
            passing[g] = max(passing[g], max(plus[g], minus[g]))
        for r in range(6):
            st, sp, sn = strict[r], sgp[r], sgn[r]
            for g in range(m):
                st[g] = max(st[g], max(plus[g] * sp[g], minus[g] * sn[g]))
    for g in range(m):
        every = strict[0, g] * strict[1, g] * strict[2, g] * strict[3, g] * strict[4, g] * strict[5, g]
        if passing[g] > 0 and every > 0:
            codes[g], oks[g] = FC, True
        else:
            codes[g], oks[g] = (EQ if passing[g] > 0 else NO), uns[g] == 0


@njit(parallel=True, cache=True)
def kernel_2d(P, N, M, codes, ok, bad):
    """Decide 2-D rows in place, as kernel_3d; the point test runs LANES grasps at a time."""
    n = P.shape[0]
    nblocks = (n + BLOCK - 1) // BLOCK
    for blk in prange(nblocks):
        H, He = np.zeros((6, 3)), np.zeros((6, 3))
        S = np.ones((6, 3, LANES))
        C3, C2 = np.zeros(LANES), np.zeros(LANES)
        live = np.zeros(LANES, dtype=np.int64)
        W = np.zeros((28, LANES))
        lc = np.zeros(LANES, dtype=np.int8)
        lok = np.zeros(LANES, dtype=np.bool_)
        cs, ns = np.empty((3, 2)), np.empty((3, 2))
        end = min(n, (blk + 1) * BLOCK)
        for start in range(blk * BLOCK, end, LANES):
            m = min(LANES, end - start)
            for g in range(m):
                k = start + g
                bad[k] = _invalid(P[k], N[k], M[k])
                codes[k], ok[k] = (-2 if bad[k] else NO), False
                live[g] = 0
                C3[g] = C2[g] = 0.0
                if bad[k]:
                    continue
                good = _rows_2d(P[k], N[k], M[k], H, He)
                if good:
                    good, c3, c2 = _relative_bounds(H, He)
                if not good and (_rescaled(P[k], cs, False) | _rescaled(N[k], ns, True)):
                    good = _rows_2d(cs, ns, M[k], H, He)  # huge or tiny: again, exactly rescaled
                    if good:
                        good, c3, c2 = _relative_bounds(H, He)
                if not good:
                    continue
                live[g], C3[g], C2[g] = 1, c3, c2
                for r in range(6):
                    for t in range(3):
                        S[r, t, g] = H[r, t]
            _block_point_test(S, C3, C2, m, lc, lok, W)
            for g in range(m):
                if live[g]:
                    codes[start + g], ok[start + g] = lc[g], lok[g]
