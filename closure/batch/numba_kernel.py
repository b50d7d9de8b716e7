"""The batch kernel of `closure.batch.driver`, compiled with numba.

A row is decided only where every sign it needs is certain; otherwise it is
left to the exact path. Values up to the point-test rows carry running
absolute error bounds (as in the numpy kernel); the point test itself works
in relative error: its rows have two structural zeros each, so every value
it needs is a single product, a 2x2 minor or a sum of two triple products,
bounded by one constant per grasp (`_relative_bounds`). Both kernels run
LANES grasps at a time in branch-free loops that the compiler vectorises.
Planar grasps: rows and point test alike, where two identities of planar rows
leave only 24 of the point test's 60 signs to a bound (`_lane_point_test`).
3-D grasps ("3-D rows in lanes" below): the contact plane against each cone
(`_lane_class_3d`) decides the rows with two or three zero cones at once; the
squeeze rows (`_lane_squeeze_3d`) and the three-wedge rows (`_lane_wedges_3d`,
`_lane_point_test_3d`) queue until LANES of a kind wait, then run together;
each lane repeats `_one_3d`'s float operations in the same order, so it
decides exactly the rows `_one_3d` decides, and every row it cannot decide
runs through `_one_3d` one at a time, as before. The kernels are serial and
release the GIL: `closure.batch.driver` spreads a chunk's rows over threads, and `closure.check` calls
them on one row. `certify_3d` and `certify_2d` find and prove the float
certificates of NO_EQUILIBRIUM and FORCE_CLOSURE rows (`closure.batch.float_certificate`'s
first stages), for a batch or for one row.

Compile time (docs/design.md, section "The filter and its error model"): a function is inlined
at numba's IR level only at its one call site (`_one_3d`, `_squeeze`, `_invalid`, the certificate
stages: IR inlining re-types and re-lowers a function at every call site, which had multiplied
the compile about fivefold; LLVM inlines the small scalar helpers anyway), the 3-D lane
functions are called from one place each (numba optimises a function again in every function
it is linked into),
nothing is `parallel` (parfor lowering cost a quarter of what was left), no helper is
called with a literal argument (`_rescaled_row`), each entry point is compiled for one
argument type only, on its first call, and every function uses numpy's error model (a float
division by zero gives inf or NaN instead of raising; no division the kernels reach has a zero
divisor, so the values are the same, without the checks' code: 1 CPU s of the 3-D compile).

One file on purpose, although it is longer than the others: numba keys its
on-disk cache by the file that defines each compiled function, not by the files
of the functions it calls, so kernels split over modules could load stale
helpers from the cache. The error-bound constants come from
`closure.exact.roundoff`; `compiled_constants` guards against a stale cache
there (docs/design.md, section "The filter and its error model").
"""

from __future__ import annotations

import math

import numpy as np
from numba import config, njit

if config.DISABLE_JIT:  # NUMBA_DISABLE_JIT: nothing here would be compiled, so there is no compiled
    # kernel; the loaders treat this like numba being absent (the numpy kernel and the exact path serve)
    raise ImportError("numba's JIT is disabled (NUMBA_DISABLE_JIT=1)")

# numba freezes these module globals as compile-time constants (`closure.exact.roundoff`
# holds their derivations); SAFETY here is the batch kernels' factor, not the scalar one
from closure.exact.filtered import UNDECIDED
from closure.exact.roundoff import BATCH_SAFETY as SAFETY
from closure.exact.roundoff import (
    BATCH_SQRT_PROP,
    C1_ABS,
    C1_REL,
    C2_ABS,
    C2_REL,
    C3_ABS,
    C3_REL,
    ETA,
    RANGE_HI,
    RANGE_LO,
    RHO_MAX,
    U2,
)

#: the constants above as Python holds them now (compared with `compiled_constants`)
CONSTANTS = (UNDECIDED, SAFETY, BATCH_SQRT_PROP, C1_ABS, C1_REL, C2_ABS, C2_REL, C3_ABS, C3_REL, ETA, RANGE_HI,
             RANGE_LO, RHO_MAX, U2)


@njit(error_model="numpy", cache=True)
def compiled_constants():
    """The constants as this module's compiled code holds them. numba's on-disk cache is keyed by
    this file's own source, not by `closure.exact.roundoff`: after an edit of roundoff alone, cached
    kernels would keep the old values. `closure.batch.driver` compares this with CONSTANTS before
    the first kernel call and, on a difference, refuses the cached kernels."""
    return (UNDECIDED, SAFETY, BATCH_SQRT_PROP, C1_ABS, C1_REL, C2_ABS, C2_REL, C3_ABS, C3_REL, ETA, RANGE_HI,
            RANGE_LO, RHO_MAX, U2)


FC, EQ, NO = 2, 1, 0
PAIRS = [(a, b) for a in range(6) for b in range(a + 1, 6)]  # the point test's 15 candidates
PA = np.array([a for a, _ in PAIRS], dtype=np.int64)
PB = np.array([b for _, b in PAIRS], dtype=np.int64)
# squeeze coordinates of contact i's two coordinates (pair with j, pair with k), j < k the others
COORD = np.array([[0, 1], [0, 2], [1, 2]], dtype=np.int64)


@njit(error_model="numpy", cache=True)
def _mul(a, ae, b, be):
    v = a * b
    return v, abs(a) * be + abs(b) * ae + ae * be + U2 * abs(v) + ETA


@njit(error_model="numpy", cache=True)
def _add(a, ae, b, be):
    v = a + b
    return v, ae + be + U2 * abs(v)


@njit(error_model="numpy", cache=True)
def _sub(a, ae, b, be):
    v = a - b
    return v, ae + be + U2 * abs(v)


@njit(error_model="numpy", cache=True)
def _sign(v, e):
    """-1, 0 (never certain here), 1, or UNDECIDED."""
    if not (math.isfinite(v) and math.isfinite(e)):
        return UNDECIDED
    if abs(v) > e * SAFETY:
        return 1 if v > 0 else -1
    return UNDECIDED


@njit(error_model="numpy", cache=True)
def _dot3(x, xe, y, ye):
    s, se = _mul(x[0], xe[0], y[0], ye[0])
    t, te = _mul(x[1], xe[1], y[1], ye[1])
    s, se = _add(s, se, t, te)
    t, te = _mul(x[2], xe[2], y[2], ye[2])
    return _add(s, se, t, te)


# the point test works in relative error: every structural non-zero entry of H must lie
# in [RANGE_LO, RANGE_HI] and carry a relative error bound rho <= RHO_MAX (`roundoff`);
# otherwise the row goes to the exact path


@njit(error_model="numpy", cache=True)
def _relative_bounds(H, He):
    """(good, rho): the largest relative error rho of the structural non-zero H
    entries; good is False when an entry is out of range or rho > RHO_MAX (then
    the row goes to the exact path)."""
    rho = 0.0
    for r in range(6):
        z = 2 - r // 2
        for t in range(3):
            if t == z:
                continue
            h = abs(H[r, t])
            if not (h >= RANGE_LO and h <= RANGE_HI):
                return False, 0.0
            q = He[r, t] / h
            if not q <= RHO_MAX:
                return False, 0.0
            if q > rho:
                rho = q
    return True, rho


@njit(error_model="numpy", cache=True)
def _add_probe(probe, x0, x1, x2, s):
    """probe += s X / max|X_t| (any vector will do: the probe is checked on its own)."""
    m = max(abs(x0), max(abs(x1), abs(x2)))
    if m > 0.0 and m < math.inf:
        probe[0] += s * (x0 / m)
        probe[1] += s * (x1 / m)
        probe[2] += s * (x2 / m)


@njit(error_model="numpy", cache=True)
def _probe_is_interior(H, rho, probe):
    """Is every row certainly of one strict sign at the probe X? Then X, or -X, is a point
    where every row is > 0: the cone has an interior, which is force closure by the point
    test's rule, since the rows have rank 3 (each contact's two rows span its coordinate
    plane: their minor is non-zero for wedges), so the cone is pointed and its extreme rays,
    the passing candidates, make every row strict somewhere. With |H - H*| <= rho |H|
    entrywise and two roundings in each row's value, |H* X - fl(H X)| <= (rho + 3u) sum |H X|
    to first order (rho <= RHO_MAX = 2^-20), bounded by C1 (`roundoff`)."""
    c = (C1_REL * rho + C1_ABS * U2) * SAFETY  # `roundoff.C1_REL`
    npos = nneg = 0
    for r in range(6):
        t1, t2 = (3 - r // 2) % 3, (4 - r // 2) % 3  # the two columns other than 2 - r // 2
        T1, T2 = H[r, t1] * probe[t1], H[r, t2] * probe[t2]
        v = T1 + T2
        if not abs(v) > c * (abs(T1) + abs(T2)):
            return False
        npos += v > 0
        nneg += v < 0
    return npos == 6 or nneg == 6


@njit(error_model="numpy", cache=True)
def _point_test(H, rho, sg, strict, probe):
    """The 6-row point test on H (6, 3), its entries within rho of their values
    relatively (`_relative_bounds`). (code, ok).

    Row r belongs to contact r // 2 and is exactly zero at coordinate
    2 - r // 2, so the candidate of two rows of different contacts has single
    products as coordinates, and a row's value on it is a sum of two triple
    products T1 + T2 of H entries. With rho the largest relative error of an
    H entry, |exact - float| <= (3 rho + 3u)(|T1| + |T2|) to first order
    (rho, u <= 2^-20), bounded by C3 (`roundoff`); the two rows of one contact give
    a candidate with one coordinate, a 2x2 determinant, bounded by C2, and
    every other row's value on it is a single product whose sign is exact.
    Same-sign terms need no bound at all.

    Where a candidate stays unsure (an exactly zero value, as on a box whose
    fingers have parallel normals), the candidates that may pass are summed
    into a probe point: if every row is certainly strict there, force closure
    is certain whatever the unsure candidates are.
    """
    c3, c2 = C3_REL * rho + C3_ABS * U2, C2_REL * rho + C2_ABS * U2  # `roundoff.C3_REL`, `C2_REL`
    passing = False
    unsure_seen = False
    for r in range(6):
        strict[r] = False
    for t in range(3):
        probe[t] = 0.0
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
            if not abs(x) > c2 * (abs(p1) + abs(p2)) * SAFETY:
                # sign of x unsure: the values flip together, so mixed signs fail either way
                if allpos or allneg:
                    unsure_seen = True
                    _add_probe(probe, 1.0 if z == 0 else 0.0, 1.0 if z == 1 else 0.0, 1.0 if z == 2 else 0.0,
                               float(sx if allpos else -sx))
                continue
            if allpos or allneg:
                _add_probe(probe, x if z == 0 else 0.0, x if z == 1 else 0.0, x if z == 2 else 0.0,
                           1.0 if allpos else -1.0)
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
            _add_probe(probe, X0, X1, X2, -1.0 if nneg else 1.0)
            if unsure:
                unsure_seen = True
                continue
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
    if unsure_seen:
        return (FC, True) if _probe_is_interior(H, rho, probe) else (NO, False)
    if passing:
        for r in range(6):
            if not strict[r]:
                return EQ, True
        return FC, True
    return NO, True


# inlined at its one call site: a call passing 16 arrays costs a third of the row
@njit(error_model="numpy", inline="always", cache=True)
def _one_3d(c, n, mu, H, He, sg, strict, u, ue, v, ve, nz, W, We, d, de):
    """(code, ok, zero-cone mask: bit i where contact i's planar cone holds only the zero force)."""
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
        return NO, False, 0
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
    zi = np.int64(-1)  # not a literal: see `_rescaled_row`
    zmask = 0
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
        if sz == UNDECIDED:
            return NO, False, 0
        if sz > 0:
            nzero += 1
            zi = i
            zmask |= 1 << i
    if nzero >= 2:
        return NO, True, zmask
    if nzero == 0:
        code, good = _wedges(c, n, mu, H, He, sg, strict, u, ue, v, ve, nz, W, We)
    else:
        code, good = _squeeze(c, n, zi, W, We, d, de, nz)
    return code, good, zmask


@njit(error_model="numpy", cache=True)
def _cone_form(nn, nne, ab, abe, an, ane, bn, bne, w, we):
    """|n|^2 (a . b) - w (a . n)(b . n), w = 1 + mu^2: the double friction cone's quadratic form
    (negative inside), from the dot products and their bounds.

    A compiled copy of `closure.core.cone.cone_form` (its bilinear form: a = b = f gives that
    function's quadratic), kept here because numba cannot call that generic function on
    (value, bound) pairs; the product order is the same."""
    x, xe = _mul(nn, nne, ab, abe)
    y, ye = _mul(an, ane, bn, bne)
    y, ye = _mul(w, we, y, ye)
    return _sub(x, xe, y, ye)


@njit(error_model="numpy", cache=True)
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
        A, Ae = _cone_form(nn, nne, uu, uue, un, une, un, une, W[i], We[i])
        B, Be = _cone_form(nn, nne, uv, uve, un, une, vn, vne, W[i], We[i])
        C, Ce = _cone_form(nn, nne, vv, vve, vn, vne, vn, vne, W[i], We[i])
        x, xe = _mul(B, Be, B, Be)
        y, ye = _mul(A, Ae, C, Ce)
        D, De = _sub(x, xe, y, ye)
        sA = _sign(A, Ae)
        if sA == UNDECIDED:
            return NO, False
        r = math.sqrt(max(D, 0.0))
        prop = math.sqrt(De)
        if r > 0.0:
            prop = min(prop, De / r)
        re = prop * BATCH_SQRT_PROP + U2 * r + ETA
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
            if orient == UNDECIDED:
                return NO, False
            row = 2 * i + h
            H[row, COORD[i, 0]] = A * orient
            He[row, COORD[i, 0]] = Ae
            H[row, COORD[i, 1]] = L1 * orient
            He[row, COORD[i, 1]] = L1e
    good, rho = _relative_bounds(H, He)
    if not good:
        return NO, False
    return _point_test(H, rho, sg, strict, u)  # u is free once the rows are built: the probe


# small, one call site per kernel: a call passing arrays costs more
@njit(error_model="numpy", inline="always", cache=True)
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
        qq, qqe = _cone_form(nn, nne, ff, ffe, fn, fne, fn, fne, W[q], We[q])
        a_, q_ = _sign(fn, fne), _sign(qq, qqe)
        if q_ == UNDECIDED:
            return NO, False
        if q_ > 0:
            a_ = 0  # outside the double cone: f.n does not matter (it may be exactly 0)
        elif a_ == UNDECIDED:
            return NO, False
        if h == 0:
            sa0, sq0 = a_, q_
        else:
            sa1, sq1 = a_, q_
    if sq0 < 0 and sq1 < 0 and sa0 * sa1 < 0:
        return EQ, True
    return NO, True


@njit(error_model="numpy", cache=True)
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
    if _sign(o, oe) == UNDECIDED:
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


# small, one call site per kernel: a call passing arrays costs more
@njit(error_model="numpy", inline="always", cache=True)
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


@njit(error_model="numpy", cache=True)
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
        # ldexp, not a product with 2.0**-e: for subnormal rows 2^-e is no float (e down to -1073)
        exact = True
        for i in range(lo, hi):
            for t in range(A.shape[1]):
                exact = exact and math.ldexp(math.ldexp(A[i, t], -e), e) == A[i, t]
        if exact and e != 0:
            scaled = True
            for i in range(lo, hi):
                for t in range(A.shape[1]):
                    out[i, t] = math.ldexp(A[i, t], -e)
    return scaled


@njit(error_model="numpy", cache=True)
def _rescaled_row(c, n, cs, ns):
    """`_rescaled` of a row's points (one factor) into cs and of its normals (one per contact) into ns;
    True if either scaled. The flag is a loop value, not a literal: numba types a call with a literal
    argument (a constant, or a variable's first value) as a specialisation of its own and compiles it,
    even where a wider type replaces it later."""
    scaled = False
    for which in range(2):
        scaled |= _rescaled(c, cs, which == 1) if which == 0 else _rescaled(n, ns, which == 1)
    return scaled


@njit(error_model="numpy", cache=True)
def _workspace():
    """Per-block scratch arrays: H, He (6, 3), sg, strict (6,), then 3-vectors for 3-D."""
    return (np.zeros((6, 3)), np.zeros((6, 3)), np.empty(6, dtype=np.int64), np.empty(6, dtype=np.bool_),
            np.empty(3), np.empty(3), np.empty(3), np.empty(3), np.zeros(3), np.empty(3), np.empty(3),
            np.empty(3), np.empty(3))


@njit(error_model="numpy", cache=True, nogil=True)
def kernel_3d(P, N, M, codes, ok, bad, zk):
    """Decide 3-D rows in place: codes[k], ok[k] (False: leave row k to the exact path), bad[k] (an
    invalid row), zk[k] (bit i set where contact i's planar cone holds only the zero force; known
    where ok[k]). Serial, without the GIL: `closure.batch.driver` runs parts of a chunk on threads,
    and `closure.check` one row.

    The generic rows go through the lanes (see "3-D rows in lanes" below): LANES rows at a time are
    classified (`_lane_class_3d`); rows with two or three zero cones are decided there, the squeeze
    and three-wedge rows queue until LANES of a kind are waiting (so that their loops run full
    width), then they are decided together (`_lane_squeeze_3d`; `_lane_wedges_3d` and
    `_lane_point_test_3d`, and the scalar `_point_test` where that is unsure). The rows the lanes
    leave (invalid, collinear or unsure, a cone touched or unsure, huge or tiny, ...) then run one
    at a time, as before. Each lane function has one call site (the compile repeats a function's
    optimisation in every caller it is linked into)."""
    L, Q = LANES, QUEUE
    n = P.shape[0]
    # a few rows (closure.check's one) skip the lanes: their work arrays (~180 KB) would cost more
    # than the rows; the row loop decides every row exactly as a lane would
    w = np.int64(1 if n >= LANE_MIN else 0)
    todo = np.zeros(n, dtype=np.bool_) if w else np.ones(n, dtype=np.bool_)  # rows left to the row loop
    IN, CM, CW = np.zeros(21 * L * w), np.zeros(2 * L * w), np.zeros(11 * L * w)
    QS, QW = np.zeros(Q * w, dtype=np.int64), np.zeros(Q * w, dtype=np.int64)  # the queued rows
    IS, SQ = np.zeros(14 * Q * w), np.zeros(10 * Q * w)
    IW, SW, PW = np.zeros(21 * Q * w), np.zeros(20 * Q * w), np.zeros(25 * Q * w)
    H, He, sg, strict, u, ue, v, ve, nz, W, We, d, de = _workspace()
    nqs = nqw = np.int64(0)  # not literals: see `_rescaled_row`
    start = np.int64(0) if w else n
    while start < n or nqs or nqw:
        if nqs >= L or (start >= n and nqs):  # the squeeze queue: full, or the last rows
            _lane_squeeze_3d(IS, nqs, SQ)
            for g in range(nqs):
                k = QS[g]
                if SQ[9 * Q + g] > 0.0:
                    codes[k], ok[k], bad[k] = np.int8(SQ[8 * Q + g]), True, False
                else:
                    todo[k] = True
            nqs = 0
        elif nqw >= L or (start >= n and nqw):  # the three-wedge queue
            _lane_wedges_3d(IW, nqw, SW)
            _lane_point_test_3d(SW, nqw, PW)
            for g in range(nqw):
                k = QW[g]
                if not SW[19 * Q + g] > 0.0:
                    todo[k] = True
                    continue
                code, fine = np.int64(PW[23 * Q + g]), PW[24 * Q + g] > 0.0
                if not fine:  # unsure: the scalar test on the same rows, which tries the probe
                    for r in range(6):
                        for t in range(3):
                            H[r, t] = SW[(3 * r + t) * Q + g]
                    code, fine = _point_test(H, SW[18 * Q + g], sg, strict, u)
                if fine:
                    codes[k], ok[k], bad[k], zk[k] = code, True, False, 0
                else:
                    todo[k] = True
            nqw = 0
        else:  # the next LANES rows (each queue holds fewer than LANES: room for all of them)
            m = min(L, n - start)
            for g in range(m):  # unsigned indices: no negative-index fix-ups in this copy
                k = _ix(start + g)
                for i in range(3):
                    ui = _ix(i)
                    for t in range(3):
                        IN[_ix((7 * i + t) * L + g)] = P[k, ui, _ix(t)]
                        IN[_ix((7 * i + 3 + t) * L + g)] = N[k, ui, _ix(t)]
                    IN[_ix((7 * i + 6) * L + g)] = M[k, ui]
            _lane_class_3d(IN, m, CM, CW)
            for g in range(m):
                k = start + g
                c, mask = CM[g], CM[L + g]
                if c == LANE_ZERO:
                    codes[k], ok[k], bad[k], zk[k] = NO, True, False, np.int8(mask)
                elif c == LANE_SQUEEZE:
                    zk[k] = np.int8(mask)
                    j = 0 if mask != 1.0 else 1  # the two contacts j < kk other than the zero cone's
                    kk = 2 if mask != 4.0 else 1
                    for t in range(3):
                        IS[t * Q + nqs] = IN[(7 * j + t) * L + g]
                        IS[(3 + t) * Q + nqs] = IN[(7 * kk + t) * L + g]
                        IS[(6 + t) * Q + nqs] = IN[(7 * j + 3 + t) * L + g]
                        IS[(9 + t) * Q + nqs] = IN[(7 * kk + 3 + t) * L + g]
                    IS[12 * Q + nqs], IS[13 * Q + nqs] = IN[(7 * j + 6) * L + g], IN[(7 * kk + 6) * L + g]
                    QS[nqs] = k
                    nqs += 1
                elif c == LANE_WEDGES:
                    for q in range(21):
                        IW[q * Q + nqw] = IN[q * L + g]
                    QW[nqw] = k
                    nqw += 1
                else:
                    todo[k] = True
            start += m
    cs, ns = np.empty((3, 3)), np.empty((3, 3))
    for k in range(n):
        if not todo[k]:
            continue
        bad[k] = _invalid(P[k], N[k], M[k])
        zk[k] = 0
        if bad[k]:
            codes[k], ok[k] = -2, False
            continue
        c, nk = P[k], N[k]
        for attempt in range(2):  # one call site: `_one_3d` is inlined
            code, good, z = _one_3d(c, nk, M[k], H, He, sg, strict, u, ue, v, ve, nz, W, We, d, de)
            if good or attempt == 1 or not _rescaled_row(P[k], N[k], cs, ns):
                break
            # far from 1 (huge or tiny): again, exactly rescaled (only after a failure: no cost
            # for the rows the first attempt decides)
            c, nk = cs, ns
        codes[k], ok[k], zk[k] = code, good, z


# ---- 3-D rows in lanes (`kernel_3d`) -----------------------------------------------------------------
# The same float operations as `_one_3d` and its helpers, in the same order, on LANES grasps at a time,
# in branch-free loops the compiler vectorises. Same operations, same values and bounds: a sign is
# certain in a lane exactly where it is certain in `_one_3d`, so a lane decides a row only where
# `_one_3d`'s first attempt decides it, with its code and zero-cone mask. Every other row is left to
# the row loop of `kernel_3d` (`_one_3d`, then the rescaled attempt), which reaches the exact path
# exactly as before.
#
# Structure of arrays, flat: number q of every lane lies in A[q * S : (q + 1) * S] of a 1-D work array
# A, S = LANES or QUEUE (compile-time constants). The compiler vectorises a loop only after checking at
# run time that the arrays it writes do not overlap those it reads, one check per pair of accesses it
# cannot relate; rows of one flat array lie a constant distance apart and count as one (rows of 2-D
# arrays or views do not, and their checks exceeded its limit), and unsigned indices (`_ix`) keep
# the addresses plain.

#: lane classes (`_lane_class_3d`)
LANE_ROW, LANE_WEDGES, LANE_SQUEEZE, LANE_ZERO = -1.0, 0.0, 1.0, 2.0
#: lanes of `kernel_3d`'s queues: fewer than LANES rows waiting, plus one block (2 LANES)
QUEUE = 256


@njit(error_model="numpy", cache=True)
def _ix(i):
    """i (>= 0) as an unsigned index: numba then emits no negative-index fix-up, whose selects hide a
    lane loop's access pattern from the compiler's vectoriser (it gave up on the larger loops)."""
    return np.uint64(i)


@njit(error_model="numpy", cache=True)
def _certain(v, e):
    """`_sign(v, e)` is not UNDECIDED (v and e finite, |v| > e SAFETY), without a branch."""
    return (abs(v) > e * SAFETY) & (abs(v) < math.inf)


@njit(error_model="numpy", cache=True)
def _ldot(x0, x0e, x1, x1e, x2, x2e, y0, y0e, y1, y1e, y2, y2e):
    """`_dot3` of two bounded 3-vectors given as numbers: the same operations in the same order."""
    s, se = _mul(x0, x0e, y0, y0e)
    t, te = _mul(x1, x1e, y1, y1e)
    s, se = _add(s, se, t, te)
    t, te = _mul(x2, x2e, y2, y2e)
    return _add(s, se, t, te)


@njit(cache=True, error_model="numpy")
def _lane_class_3d(IN, m, CM, WK):
    """`_one_3d`'s first part for m grasps, lane g = grasp g: CM row 0 the class, LANE_ZERO (two or
    three zero cones: NO_EQUILIBRIUM, decided), LANE_SQUEEZE (one), LANE_WEDGES (none) or LANE_ROW
    (invalid input, collinear or unsure, a cone class unsure: `kernel_3d`'s row loop takes it); CM
    row 1 the zero-cone mask. IN rows 7 i + t, t = 0..6: x, y, z, n_x, n_y, n_z, mu of contact i;
    WK (11 LANES) is work."""
    L = LANES
    for g in range(m):  # the plane normal nu = (c1 - c0) x (c2 - c0) and |nu|^2
        ux, uxe = _sub(IN[_ix(7 * L + g)], 0.0, IN[_ix(g)], 0.0)
        uy, uye = _sub(IN[_ix(8 * L + g)], 0.0, IN[_ix(L + g)], 0.0)
        uz, uze = _sub(IN[_ix(9 * L + g)], 0.0, IN[_ix(2 * L + g)], 0.0)
        vx, vxe = _sub(IN[_ix(14 * L + g)], 0.0, IN[_ix(g)], 0.0)
        vy, vye = _sub(IN[_ix(15 * L + g)], 0.0, IN[_ix(L + g)], 0.0)
        vz, vze = _sub(IN[_ix(16 * L + g)], 0.0, IN[_ix(2 * L + g)], 0.0)
        a1, a1e = _mul(uy, uye, vz, vze)
        a2, a2e = _mul(uz, uze, vy, vye)
        b1, b1e = _mul(uz, uze, vx, vxe)
        b2, b2e = _mul(ux, uxe, vz, vze)
        c1, c1e = _mul(ux, uxe, vy, vye)
        c2, c2e = _mul(uy, uye, vx, vxe)
        n0, n0e = _sub(a1, a1e, a2, a2e)
        n1, n1e = _sub(b1, b1e, b2, b2e)
        n2, n2e = _sub(c1, c1e, c2, c2e)
        nn2, nn2e = _ldot(n0, n0e, n1, n1e, n2, n2e, n0, n0e, n1, n1e, n2, n2e)
        WK[_ix(g)], WK[_ix(L + g)], WK[_ix(2 * L + g)], WK[_ix(3 * L + g)] = n0, n0e, n1, n1e
        WK[_ix(4 * L + g)], WK[_ix(5 * L + g)], WK[_ix(6 * L + g)], WK[_ix(7 * L + g)] = n2, n2e, nn2, nn2e
        fine = _certain(n0, n0e) | _certain(n1, n1e) | _certain(n2, n2e)  # not collinear, certainly
        WK[_ix(8 * L + g)] = 1.0 if fine else 0.0
        WK[_ix(9 * L + g)] = 0.0  # zero cones
        WK[_ix(10 * L + g)] = 0.0  # their mask
    for i in range(3):
        o, bit = 7 * i * L, float(1 << i)
        for g in range(m):
            px, py, pz = IN[_ix(o + g)], IN[_ix(o + L + g)], IN[_ix(o + 2 * L + g)]
            nx, ny, nz, mu = IN[_ix(o + 3 * L + g)], IN[_ix(o + 4 * L + g)], IN[_ix(o + 5 * L + g)], \
                IN[_ix(o + 6 * L + g)]
            # `_invalid`'s conditions: finite input, mu >= 0, a non-zero normal
            valid = ((mu >= 0.0) & (mu < math.inf) & (abs(px) < math.inf) & (abs(py) < math.inf)
                     & (abs(pz) < math.inf) & (abs(nx) < math.inf) & (abs(ny) < math.inf)
                     & (abs(nz) < math.inf) & ((nx != 0.0) | (ny != 0.0) | (nz != 0.0)))
            n0, n0e, n1, n1e = WK[_ix(g)], WK[_ix(L + g)], WK[_ix(2 * L + g)], WK[_ix(3 * L + g)]
            n2, n2e, nn2, nn2e = WK[_ix(4 * L + g)], WK[_ix(5 * L + g)], WK[_ix(6 * L + g)], WK[_ix(7 * L + g)]
            m2, m2e = _mul(mu, 0.0, mu, 0.0)
            w, we = _add(1.0, 0.0, m2, m2e)
            nd, nde = _ldot(nx, 0.0, ny, 0.0, nz, 0.0, n0, n0e, n1, n1e, n2, n2e)  # n . nu
            nn, nne = _ldot(nx, 0.0, ny, 0.0, nz, 0.0, nx, 0.0, ny, 0.0, nz, 0.0)  # |n|^2
            a, ae = _mul(nd, nde, nd, nde)
            a, ae = _mul(w, we, a, ae)
            b, be = _mul(m2, m2e, nn, nne)
            b, be = _mul(b, be, nn2, nn2e)
            z, ze = _sub(a, ae, b, be)  # Z = (1 + mu^2)(n . nu)^2 - mu^2 |n|^2 |nu|^2
            sure = _certain(z, ze)
            zero = sure & (z > 0)
            WK[_ix(8 * L + g)] = WK[_ix(8 * L + g)] if (valid & sure) else 0.0
            WK[_ix(9 * L + g)] += 1.0 if zero else 0.0
            WK[_ix(10 * L + g)] += bit if zero else 0.0
    for g in range(m):
        cnt = WK[_ix(9 * L + g)]
        cls = LANE_ZERO if cnt >= 2.0 else (LANE_SQUEEZE if cnt == 1.0 else LANE_WEDGES)
        CM[_ix(g)] = cls if WK[_ix(8 * L + g)] > 0.0 else LANE_ROW
        CM[_ix(L + g)] = WK[_ix(10 * L + g)]


@njit(cache=True, error_model="numpy")
def _lane_squeeze_3d(IS, m, SQ):
    """`_squeeze` for m grasps: SQ row 8 the code (EQ or NO), row 9 good (1.0, or 0.0: the row loop
    takes it); rows 0-7 are work. IS rows: c_j (0-2), c_k (3-5), n_j (6-8), n_k (9-11), mu_j (12),
    mu_k (13) of the two contacts j < k other than the zero cone's."""
    L = QUEUE
    for h in range(2):
        o, w0 = (6 + 3 * h) * L, 4 * h * L
        for g in range(m):
            d0, d0e = _sub(IS[_ix(3 * L + g)], 0.0, IS[_ix(g)], 0.0)
            d1, d1e = _sub(IS[_ix(4 * L + g)], 0.0, IS[_ix(L + g)], 0.0)
            d2, d2e = _sub(IS[_ix(5 * L + g)], 0.0, IS[_ix(2 * L + g)], 0.0)
            nx, ny, nz, mu = IS[_ix(o + g)], IS[_ix(o + L + g)], IS[_ix(o + 2 * L + g)], IS[_ix((12 + h) * L + g)]
            m2, m2e = _mul(mu, 0.0, mu, 0.0)
            w, we = _add(1.0, 0.0, m2, m2e)
            fn, fne = _ldot(d0, d0e, d1, d1e, d2, d2e, nx, 0.0, ny, 0.0, nz, 0.0)  # `_dot3(d, de, nq, nz)`
            nn, nne = _ldot(nx, 0.0, ny, 0.0, nz, 0.0, nx, 0.0, ny, 0.0, nz, 0.0)
            ff, ffe = _ldot(d0, d0e, d1, d1e, d2, d2e, d0, d0e, d1, d1e, d2, d2e)
            qq, qqe = _cone_form(nn, nne, ff, ffe, fn, fne, fn, fne, w, we)
            SQ[_ix(w0 + g)] = 1.0 if _certain(qq, qqe) else 0.0
            SQ[_ix(w0 + L + g)] = 1.0 if qq > 0 else 0.0
            SQ[_ix(w0 + 2 * L + g)] = 1.0 if _certain(fn, fne) else 0.0
            SQ[_ix(w0 + 3 * L + g)] = 1.0 if fn > 0 else 0.0
    for g in range(m):
        qs0, qp0, fs0, fp0 = SQ[_ix(g)] > 0.0, SQ[_ix(L + g)] > 0.0, SQ[_ix(2 * L + g)] > 0.0, SQ[_ix(3 * L + g)]
        qs1, qp1, fs1 = SQ[_ix(4 * L + g)] > 0.0, SQ[_ix(5 * L + g)] > 0.0, SQ[_ix(6 * L + g)] > 0.0
        fp1 = SQ[_ix(7 * L + g)]
        # f . n matters only inside the double cone (q < 0): there it must be certain
        SQ[_ix(9 * L + g)] = 1.0 if (qs0 & qs1 & (qp0 | fs0) & (qp1 | fs1)) else 0.0
        SQ[_ix(8 * L + g)] = float(EQ) if ((not qp0) & (not qp1) & (fp0 != fp1)) else float(NO)


@njit(cache=True, error_model="numpy")
def _lane_wedges_3d(IW, m, SW):
    """`_wedges`' six edge rows for m grasps (three wedges known), lane g = grasp g: SW rows 3 r + t
    hold H[r, t] as `_wedges` fills H (the structural zeros stay zero), row 18 the largest relative
    error of an entry (`_relative_bounds`' rho), row 19 good (0.0 where an axis or edge sign is
    unsure or an entry out of range or too inexact: the row loop takes it). IW as IN of
    `_lane_class_3d`."""
    L = QUEUE
    for g in range(m):
        SW[_ix(18 * L + g)] = 0.0
        SW[_ix(19 * L + g)] = 1.0
    for i in range(3):
        j = 1 if i == 0 else 0
        k = 1 if i == 2 else 2
        oi, oj, ok_ = 7 * i * L, 7 * j * L, 7 * k * L
        a0, l0 = (6 * i + COORD[i, 0]) * L, (6 * i + COORD[i, 1]) * L  # rows 2i, 2i + 1 of H
        a1, l1 = a0 + 3 * L, l0 + 3 * L
        for g in range(m):
            ix, iy, iz = IW[_ix(oi + g)], IW[_ix(oi + L + g)], IW[_ix(oi + 2 * L + g)]
            nx, ny, nz = IW[_ix(oi + 3 * L + g)], IW[_ix(oi + 4 * L + g)], IW[_ix(oi + 5 * L + g)]
            mu = IW[_ix(oi + 6 * L + g)]
            u0, u0e = _sub(IW[_ix(oj + g)], 0.0, ix, 0.0)
            u1, u1e = _sub(IW[_ix(oj + L + g)], 0.0, iy, 0.0)
            u2, u2e = _sub(IW[_ix(oj + 2 * L + g)], 0.0, iz, 0.0)
            v0, v0e = _sub(IW[_ix(ok_ + g)], 0.0, ix, 0.0)
            v1, v1e = _sub(IW[_ix(ok_ + L + g)], 0.0, iy, 0.0)
            v2, v2e = _sub(IW[_ix(ok_ + 2 * L + g)], 0.0, iz, 0.0)
            m2, m2e = _mul(mu, 0.0, mu, 0.0)
            w, we = _add(1.0, 0.0, m2, m2e)
            # the six `_dot3`s of `_wedges`
            nn, nne = _ldot(nx, 0.0, ny, 0.0, nz, 0.0, nx, 0.0, ny, 0.0, nz, 0.0)
            un, une = _ldot(u0, u0e, u1, u1e, u2, u2e, nx, 0.0, ny, 0.0, nz, 0.0)
            vn, vne = _ldot(v0, v0e, v1, v1e, v2, v2e, nx, 0.0, ny, 0.0, nz, 0.0)
            uu, uue = _ldot(u0, u0e, u1, u1e, u2, u2e, u0, u0e, u1, u1e, u2, u2e)
            vv, vve = _ldot(v0, v0e, v1, v1e, v2, v2e, v0, v0e, v1, v1e, v2, v2e)
            uv, uve = _ldot(u0, u0e, u1, u1e, u2, u2e, v0, v0e, v1, v1e, v2, v2e)
            A, Ae = _cone_form(nn, nne, uu, uue, un, une, un, une, w, we)
            B, Be = _cone_form(nn, nne, uv, uve, un, une, vn, vne, w, we)
            C, Ce = _cone_form(nn, nne, vv, vve, vn, vne, vn, vne, w, we)
            x, xe = _mul(B, Be, B, Be)
            y, ye = _mul(A, Ae, C, Ce)
            D, De = _sub(x, xe, y, ye)
            fine = _certain(A, Ae)
            r = math.sqrt(max(D, 0.0))
            prop = math.sqrt(De)
            q = De / r
            prop = min(prop, q) if r > 0.0 else prop
            re = prop * BATCH_SQRT_PROP + U2 * r + ETA
            x, xe = _mul(vv, vve, un, une)
            y, ye = _mul(uv, uve, vn, vne)
            yn0, yn0e = _sub(x, xe, y, ye)
            x, xe = _mul(uu, uue, vn, vne)
            y, ye = _mul(uv, uve, un, une)
            yn1, yn1e = _sub(x, xe, y, ye)
            # the two edges, h = 0 (B - r) and h = 1 (B + r), written out
            x, xe = _mul(A, Ae, yn0, yn0e)
            e0, e0e = _sub(B, Be, r, re)
            y, ye = _mul(e0, e0e, yn1, yn1e)
            s0, s0e = _add(x, xe, y, ye)
            e1, e1e = _add(B, Be, r, re)
            y, ye = _mul(e1, e1e, yn1, yn1e)
            s1, s1e = _add(x, xe, y, ye)
            fine = fine & _certain(s0, s0e) & _certain(s1, s1e)
            o0 = 1.0 if s0 > 0 else -1.0
            o1 = 1.0 if s1 > 0 else -1.0
            ha0, hl0, ha1, hl1 = A * o0, e0 * o0, A * o1, e1 * o1
            SW[_ix(a0 + g)], SW[_ix(l0 + g)], SW[_ix(a1 + g)], SW[_ix(l1 + g)] = ha0, hl0, ha1, hl1
            # `_relative_bounds` on the four entries
            fa0, fl0, fa1, fl1 = abs(ha0), abs(hl0), abs(ha1), abs(hl1)
            qa0, ql0, qa1, ql1 = Ae / fa0, e0e / fl0, Ae / fa1, e1e / fl1
            fine = fine & (fa0 >= RANGE_LO) & (fa0 <= RANGE_HI) & (qa0 <= RHO_MAX)
            fine = fine & (fl0 >= RANGE_LO) & (fl0 <= RANGE_HI) & (ql0 <= RHO_MAX)
            fine = fine & (fa1 >= RANGE_LO) & (fa1 <= RANGE_HI) & (qa1 <= RHO_MAX)
            fine = fine & (fl1 >= RANGE_LO) & (fl1 <= RANGE_HI) & (ql1 <= RHO_MAX)
            rho = max(SW[_ix(18 * L + g)], qa0)
            rho = max(rho, ql0)
            rho = max(rho, qa1)
            SW[_ix(18 * L + g)] = max(rho, ql1)
            SW[_ix(19 * L + g)] = SW[_ix(19 * L + g)] if fine else 0.0


def _cross_rows_table():
    """One row per candidate of two rows a < b of different contacts: (index in PAIRS, a, b, then the
    other four rows r, each with the two columns t1 < t2 other than its structural zero 2 - r // 2)."""
    out = []
    for p, (a, b) in enumerate(PAIRS):
        if a // 2 == b // 2:
            continue
        row = [p, a, b]
        for r in range(6):
            if r not in (a, b):
                z = 2 - r // 2
                row += [r, *[t for t in range(3) if t != z]]
        out.append(row)
    return np.array(out, dtype=np.int64)


CROSS3 = _cross_rows_table()


@njit(error_model="numpy", cache=True)
def _row_terms(r, t1, t2, L):
    """Where H[r, t1], H[r, t2], X[t1], X[t2] lie in `_lane_point_test_3d`'s work arrays (L: their row
    length)."""
    return (3 * r + t1) * L, (3 * r + t2) * L, (20 + t1) * L, (20 + t2) * L


@njit(cache=True, error_model="numpy")
def _lane_point_test_3d(SW, m, PW):
    """`_point_test` for m grasps at once, lane g = grasp g, on the rows and rho of `_lane_wedges_3d`:
    PW row 23 the code, row 24 ok (1.0, or 0.0: the scalar `_point_test` takes the lane, for its
    probe); rows 0-22 are work.

    The same candidates, values and bounds as `_point_test` (a 3-D grasp's rows have no identities
    like the planar ones of `_lane_point_test`, so all 60 signs are bounded): the candidate of a
    contact's own rows passes where its minor is certain and the other four rows' entries at its
    column agree in sign; a candidate of two contacts' rows passes where the other four rows' values
    T1 + T2 are certain and of one sign, and is unsure where one is unsure and no two certain ones
    differ. `_point_test` returns force closure as soon as the certain passing candidates make every
    row strict (a passing candidate makes every row but its own two strict), so wherever they do at
    the end; otherwise, where a candidate was unsure, it tries the probe (here: ok 0.0); otherwise
    equilibrium if a candidate passed, else no equilibrium."""
    L = QUEUE
    UNS, TOT, ST, K3, K2, X0, X1, X2 = 15 * L, 16 * L, 17 * L, 18 * L, 19 * L, 20 * L, 21 * L, 22 * L
    for g in range(m):
        rho = SW[_ix(18 * L + g)]
        PW[_ix(K3 + g)] = C3_REL * rho + C3_ABS * U2  # `roundoff.C3_REL`, `C2_REL`
        PW[_ix(K2 + g)] = C2_REL * rho + C2_ABS * U2
        PW[_ix(UNS + g)] = 0.0
    for i in range(3):  # rows 2i, 2i+1: the candidate is x e_z, z = 2 - i, x their minor
        z = 2 - i
        t1, t2 = (z + 1) % 3, (z + 2) % 3
        j = 1 if i == 0 else 0
        k = 1 if i == 2 else 2
        at1, bt2, at2, bt1 = (6 * i + t1) * L, (6 * i + 3 + t2) * L, (6 * i + t2) * L, (6 * i + 3 + t1) * L
        r0, r1, r2, r3 = (6 * j + z) * L, (6 * j + 3 + z) * L, (6 * k + z) * L, (6 * k + 3 + z) * L
        pi = OWN[i] * L
        for g in range(m):
            p1 = SW[_ix(at1 + g)] * SW[_ix(bt2 + g)]
            p2 = SW[_ix(at2 + g)] * SW[_ix(bt1 + g)]
            x = p1 - p2
            sure = abs(x) > PW[_ix(K2 + g)] * (abs(p1) + abs(p2)) * SAFETY
            h0, h1, h2, h3 = SW[_ix(r0 + g)], SW[_ix(r1 + g)], SW[_ix(r2 + g)], SW[_ix(r3 + g)]
            same = ((h0 > 0) & (h1 > 0) & (h2 > 0) & (h3 > 0)) | ((h0 < 0) & (h1 < 0) & (h2 < 0) & (h3 < 0))
            PW[_ix(pi + g)] = 1.0 if (sure & same) else 0.0  # the other rows' values x H[r, z] share a sign
            PW[_ix(UNS + g)] = max(PW[_ix(UNS + g)], 1.0 if (same & (not sure)) else 0.0)
    for q in range(CROSS3.shape[0]):
        pp, a, b = CROSS3[q, 0] * L, 3 * CROSS3[q, 1] * L, 3 * CROSS3[q, 2] * L
        # the other four rows r: T1 + T2 = H[r, t1] X[t1] + H[r, t2] X[t2], t1 < t2 not r's zero column
        ra1, ra2, xa1, xa2 = _row_terms(CROSS3[q, 3], CROSS3[q, 4], CROSS3[q, 5], L)
        rb1, rb2, xb1, xb2 = _row_terms(CROSS3[q, 6], CROSS3[q, 7], CROSS3[q, 8], L)
        rc1, rc2, xc1, xc2 = _row_terms(CROSS3[q, 9], CROSS3[q, 10], CROSS3[q, 11], L)
        rd1, rd2, xd1, xd2 = _row_terms(CROSS3[q, 12], CROSS3[q, 13], CROSS3[q, 14], L)
        for g in range(m):  # X = H[a] x H[b], as `_point_test` computes it
            A0, A1, A2 = SW[_ix(a + g)], SW[_ix(a + L + g)], SW[_ix(a + 2 * L + g)]
            B0, B1, B2 = SW[_ix(b + g)], SW[_ix(b + L + g)], SW[_ix(b + 2 * L + g)]
            PW[_ix(X0 + g)] = A1 * B2 - A2 * B1
            PW[_ix(X1 + g)] = A2 * B0 - A0 * B2
            PW[_ix(X2 + g)] = A0 * B1 - A1 * B0
        for g in range(m):
            c = PW[_ix(K3 + g)]
            T1, T2 = SW[_ix(ra1 + g)] * PW[_ix(xa1 + g)], SW[_ix(ra2 + g)] * PW[_ix(xa2 + g)]
            va = T1 + T2
            sa = abs(va) > c * (abs(T1) + abs(T2)) * SAFETY
            T1, T2 = SW[_ix(rb1 + g)] * PW[_ix(xb1 + g)], SW[_ix(rb2 + g)] * PW[_ix(xb2 + g)]
            vb = T1 + T2
            sb = abs(vb) > c * (abs(T1) + abs(T2)) * SAFETY
            T1, T2 = SW[_ix(rc1 + g)] * PW[_ix(xc1 + g)], SW[_ix(rc2 + g)] * PW[_ix(xc2 + g)]
            vc = T1 + T2
            sc = abs(vc) > c * (abs(T1) + abs(T2)) * SAFETY
            T1, T2 = SW[_ix(rd1 + g)] * PW[_ix(xd1 + g)], SW[_ix(rd2 + g)] * PW[_ix(xd2 + g)]
            vd = T1 + T2
            sd = abs(vd) > c * (abs(T1) + abs(T2)) * SAFETY
            allsure = sa & sb & sc & sd
            pos = allsure & (va > 0) & (vb > 0) & (vc > 0) & (vd > 0)
            neg = allsure & (va < 0) & (vb < 0) & (vc < 0) & (vd < 0)
            # a certain value on each side fails the candidate whatever the unsure ones are
            anypos = (sa & (va > 0)) | (sb & (vb > 0)) | (sc & (vc > 0)) | (sd & (vd > 0))
            anyneg = (sa & (va < 0)) | (sb & (vb < 0)) | (sc & (vc < 0)) | (sd & (vd < 0))
            unsure = (not allsure) & (not (anypos & anyneg))
            PW[_ix(UNS + g)] = max(PW[_ix(UNS + g)], 1.0 if unsure else 0.0)
            PW[_ix(pp + g)] = 1.0 if (pos | neg) else 0.0
    for g in range(m):
        t = 0.0
        for p in range(15):
            t += PW[_ix(p * L + g)]
        PW[_ix(TOT + g)] = t
        PW[_ix(ST + g)] = t
    for r in range(6):
        q0, q1, q2, q3, q4 = INVOLVES[r, 0] * L, INVOLVES[r, 1] * L, INVOLVES[r, 2] * L, INVOLVES[r, 3] * L, \
            INVOLVES[r, 4] * L
        for g in range(m):
            strict = PW[_ix(TOT + g)] - (PW[_ix(q0 + g)] + PW[_ix(q1 + g)] + PW[_ix(q2 + g)] + PW[_ix(q3 + g)]
                                         + PW[_ix(q4 + g)])  # > 0: a passing candidate not of row r's five
            PW[_ix(ST + g)] = min(PW[_ix(ST + g)], strict)
    for g in range(m):
        fc = PW[_ix(ST + g)] > 0  # every row strict by certain candidates: `_point_test` returns at once
        PW[_ix(23 * L + g)] = float(FC) if fc else (float(EQ) if PW[_ix(TOT + g)] > 0 else float(NO))
        PW[_ix(24 * L + g)] = 1.0 if (fc | (PW[_ix(UNS + g)] == 0.0)) else 0.0


#: planar grasps per pass of the vectorised point test (the work arrays stay in L1)
LANES = 128
#: calls of kernel_3d with fewer rows run the row loop alone (`kernel_3d`)
LANE_MIN = 16


def _cross_table():
    """One row per candidate of two rows a < b of different contacts i < j (k the third):
    (a, b, k, zi, zj, sxi, axi, bxi, sxj, axj, bxj, sa, sb, index in PAIRS).

    With X = H[a] x H[b]: X[zi] = sxi H[a, axi] H[b, bxi] and X[zj] = sxj H[a, axj] H[b, bxj]
    (each minor has one exactly zero term, as H[a, zi] = H[b, zj] = 0); the sibling rows'
    values are H[a ^ 1] . X = sa H[b, zi] m_i and H[b ^ 1] . X = sb H[a, zj] m_j, where m_i
    is the minor (H[2i] x H[2i+1])[zi] (expand the 3x3 determinant along column zi)."""
    out = []
    for a, b in PAIRS:
        i, j = a // 2, b // 2
        if i == j:
            continue
        zi, zj = 2 - i, 2 - j

        def component(t, zi=zi, zj=zj):  # X[t] = H[a, t+1] H[b, t+2] - H[a, t+2] H[b, t+1], the non-zero term
            t1, t2 = (t + 1) % 3, (t + 2) % 3
            return (1, t1, t2) if not (t1 == zi or t2 == zj) else (-1, t2, t1)

        out.append((a, b, 3 - i - j, zi, zj, *component(zi), *component(zj),
                    -1 if a % 2 == 0 else 1, 1 if b % 2 == 0 else -1, PAIRS.index((a, b))))
    return np.array(out, dtype=np.int64)


CROSS = _cross_table()
#: the candidates (indices into PAIRS) that row r generates: r is zero there
INVOLVES = np.array([[p for p, ab in enumerate(PAIRS) if r in ab] for r in range(6)], dtype=np.int64)
#: the candidate of contact i's own two rows
OWN = np.array([PAIRS.index((2 * i, 2 * i + 1)) for i in range(3)], dtype=np.int64)


@njit(cache=True, error_model="numpy")
def _lane_rows(IN, S, C3, SO, good, RHO, m):
    """The six point-test rows of m planar grasps, lane g = grasp g.

    IN[5 i + t, g], t = 0..4: x, y, n_x, n_y, mu of contact i. Fills S (6, 3,
    LANES) as `_rows_2d` fills H (structural zeros stay zero), C3 the lane's
    error constant of `_relative_bounds` (SAFETY folded in), SO the sign of
    the orientation o = (c1 - c0) x (c2 - c0), and good (1.0 or 0.0): 0 where
    the lane needs the scalar path (collinear or uncertain o, mu not in
    (0, inf), an entry out of range or too inexact, NaN anywhere).
    """
    cx0, cy0, cx1, cy1, cx2, cy2 = IN[0], IN[1], IN[5], IN[6], IN[10], IN[11]
    for g in range(m):
        ux, uxe = _sub(cx1[g], 0.0, cx0[g], 0.0)
        uy, uye = _sub(cy1[g], 0.0, cy0[g], 0.0)
        vx, vxe = _sub(cx2[g], 0.0, cx0[g], 0.0)
        vy, vye = _sub(cy2[g], 0.0, cy0[g], 0.0)
        a, ae = _mul(ux, uxe, vy, vye)
        b, be = _mul(uy, uye, vx, vxe)
        o, oe = _sub(a, ae, b, be)
        fine = abs(o) > oe * SAFETY  # certainly not collinear (False for NaN)
        for i in range(3):
            mu = IN[5 * i + 4, g]
            fine = fine and mu > 0.0 and mu < math.inf
        good[g] = 1.0 if fine else 0.0
        SO[g] = 1.0 if o > 0 else -1.0
        RHO[g] = 0.0
    for i in range(3):
        j = 1 if i == 0 else 0
        k = 1 if i == 2 else 2
        px, py, nx, ny, mu = IN[5 * i], IN[5 * i + 1], IN[5 * i + 2], IN[5 * i + 3], IN[5 * i + 4]
        for h in range(2):
            sg = 1.0 if h == 0 else -1.0  # edge normal mu n - sg perp(n), perp(x, y) = (-y, x)
            for q in range(2):
                other = j if q == 0 else k
                ox, oy = IN[5 * other], IN[5 * other + 1]
                out = S[2 * i + h, COORD[i, q]]
                for g in range(m):
                    mx, mxe = _mul(mu[g], 0.0, nx[g], 0.0)
                    my, mye = _mul(mu[g], 0.0, ny[g], 0.0)
                    ax, axe = _add(mx, mxe, sg * ny[g], 0.0)
                    ay, aye = _sub(my, mye, sg * nx[g], 0.0)
                    dx, dxe = _sub(ox[g], 0.0, px[g], 0.0)
                    dy, dye = _sub(oy[g], 0.0, py[g], 0.0)
                    s1, s1e = _mul(ax, axe, dx, dxe)
                    s2, s2e = _mul(ay, aye, dy, dye)
                    val, vale = _add(s1, s1e, s2, s2e)
                    out[g] = val
                    av = abs(val)
                    fine = av >= RANGE_LO and av <= RANGE_HI and vale <= RHO_MAX * av
                    good[g] = min(good[g], 1.0 if fine else 0.0)
                    RHO[g] = max(RHO[g], vale / av)
    for g in range(m):
        C3[g] = (C3_REL * RHO[g] + C3_ABS * U2) * SAFETY


@njit(cache=True, error_model="numpy")
def _lane_point_test(S, C3, SO, m, codes, oks, W):
    """The point test for m planar grasps at once, lane g = grasp g: codes, oks.

    The same candidates and rule as `_point_test`, with two facts of planar
    rows that leave most signs without a bound:

    * the minor of contact i's own rows is m_i = 2 mu_i |n_i|^2 o exactly
      (its edge normals mu n -+ perp(n) have determinant 2 mu |n|^2 > 0, and
      the triangle's orientation is the same from every vertex), so
      sign(m_i) = sign(o), already certain;
    * on the candidate of rows a, b of contacts i, j, the siblings' values are
      the single products sa H[b, zi] m_i and sb H[a, zj] m_j (`_cross_table`),
      exactly signed; only contact k's two rows are sums of two triple
      products T1 + T2, certain where |T1 + T2| > C3 (|T1| + |T2|).

    A certain passing candidate has every row but its own two strictly
    non-zero, so row r is strict iff some passing candidate is not one of
    the five r generates; force closure iff that holds for every row.
    Branch-free loops over the lanes, which the compiler vectorises.
    """
    PASS, uns, total, st = W[0:15], W[15], W[16], W[17]
    for g in range(m):
        uns[g] = 0.0
    for i in range(3):  # X = m_i e_zi: every other row's value is H[r, zi] m_i
        z = 2 - i
        j = 1 if i == 0 else 0
        k = 1 if i == 2 else 2
        r0, r1, r2, r3 = S[2 * j, z], S[2 * j + 1, z], S[2 * k, z], S[2 * k + 1, z]
        pi = PASS[OWN[i]]
        for g in range(m):
            s = SO[g]
            v0, v1, v2, v3 = r0[g] * s, r1[g] * s, r2[g] * s, r3[g] * s
            pos = v0 > 0 and v1 > 0 and v2 > 0 and v3 > 0
            neg = v0 < 0 and v1 < 0 and v2 < 0 and v3 < 0
            pi[g] = 1.0 if (pos or neg) else 0.0
    for p in range(CROSS.shape[0]):
        a, b, k, zi, zj = CROSS[p, 0], CROSS[p, 1], CROSS[p, 2], CROSS[p, 3], CROSS[p, 4]
        fxi, fxj, fsa, fsb = float(CROSS[p, 5]), float(CROSS[p, 8]), float(CROSS[p, 11]), float(CROSS[p, 12])
        a_xi, b_xi, a_xj, b_xj = S[a, CROSS[p, 6]], S[b, CROSS[p, 7]], S[a, CROSS[p, 9]], S[b, CROSS[p, 10]]
        bzi, azj = S[b, zi], S[a, zj]
        c0i, c0j, c1i, c1j = S[2 * k, zi], S[2 * k, zj], S[2 * k + 1, zi], S[2 * k + 1, zj]
        pp = PASS[CROSS[p, 13]]
        for g in range(m):
            xi = fxi * a_xi[g] * b_xi[g]
            xj = fxj * a_xj[g] * b_xj[g]
            va = fsa * bzi[g] * SO[g]
            vb = fsb * azj[g] * SO[g]
            T1, T2 = c0i[g] * xi, c0j[g] * xj
            v0 = T1 + T2
            s0 = abs(v0) > C3[g] * (abs(T1) + abs(T2))
            T1, T2 = c1i[g] * xi, c1j[g] * xj
            v1 = T1 + T2
            s1 = abs(v1) > C3[g] * (abs(T1) + abs(T2))
            pos = va > 0 and vb > 0 and s0 and v0 > 0 and s1 and v1 > 0
            neg = va < 0 and vb < 0 and s0 and v0 < 0 and s1 and v1 < 0
            # a certain value on each side fails the candidate whatever the unsure ones are
            anypos = va > 0 or vb > 0 or (s0 and v0 > 0) or (s1 and v1 > 0)
            anyneg = va < 0 or vb < 0 or (s0 and v0 < 0) or (s1 and v1 < 0)
            unsure = not (s0 and s1) and not (anypos and anyneg)
            uns[g] = max(uns[g], 1.0 if unsure else 0.0)
            pp[g] = 1.0 if (pos or neg) else 0.0
    for g in range(m):
        t = 0.0
        for p in range(15):
            t += PASS[p, g]
        total[g] = t
        st[g] = t
    for r in range(6):
        q0, q1, q2, q3, q4 = (PASS[INVOLVES[r, 0]], PASS[INVOLVES[r, 1]], PASS[INVOLVES[r, 2]],
                              PASS[INVOLVES[r, 3]], PASS[INVOLVES[r, 4]])
        for g in range(m):
            st[g] = min(st[g], total[g] - (q0[g] + q1[g] + q2[g] + q3[g] + q4[g]))
    for g in range(m):
        if st[g] > 0:  # certain candidates alone make every row strict: unsure ones cannot undo it
            codes[g], oks[g] = FC, True
        else:
            codes[g], oks[g] = (EQ if total[g] > 0 else NO), uns[g] == 0


@njit(cache=True, error_model="numpy", nogil=True)
def kernel_2d(P, N, M, codes, ok, bad):
    """Decide 2-D rows in place, as kernel_3d; LANES grasps at a time through `_lane_rows` and
    `_lane_point_test`, and the lanes they cannot take (bad, collinear, frictionless, huge or
    tiny) one at a time: huge or tiny rows exactly rescaled through `_point_test`. Serial, without
    the GIL, as kernel_3d."""
    n = P.shape[0]
    H, He = np.zeros((6, 3)), np.zeros((6, 3))
    sg, strict, probe = np.empty(6, dtype=np.int64), np.empty(6, dtype=np.bool_), np.zeros(3)
    IN = np.ones((15, LANES))
    S = np.zeros((6, 3, LANES))
    C3, SO = np.zeros(LANES), np.zeros(LANES)
    good, RHO = np.zeros(LANES), np.zeros(LANES)
    W = np.zeros((18, LANES))
    lc = np.zeros(LANES, dtype=np.int8)
    lok = np.zeros(LANES, dtype=np.bool_)
    cs, ns = np.empty((3, 2)), np.empty((3, 2))
    for start in range(0, n, LANES):
        m = min(LANES, n - start)
        for g in range(m):
            k = start + g
            for i in range(3):
                IN[5 * i, g] = P[k, i, 0]
                IN[5 * i + 1, g] = P[k, i, 1]
                IN[5 * i + 2, g] = N[k, i, 0]
                IN[5 * i + 3, g] = N[k, i, 1]
                IN[5 * i + 4, g] = M[k, i]
        _lane_rows(IN, S, C3, SO, good, RHO, m)
        _lane_point_test(S, C3, SO, m, lc, lok, W)
        for g in range(m):
            k = start + g
            if good[g] > 0:  # a valid row (NaN, inf, zero normals and mu < 0 are never good)
                bad[k] = False
                codes[k], ok[k] = lc[g], lok[g]
                if not lok[g]:  # unsure: the scalar test on the same rows, which tries the probe
                    for r in range(6):
                        for t in range(3):
                            H[r, t] = S[r, t, g]
                    codes[k], ok[k] = _point_test(H, RHO[g], sg, strict, probe)
                continue
            bad[k] = _invalid(P[k], N[k], M[k])
            codes[k], ok[k] = (-2 if bad[k] else NO), False
            if not bad[k] and _rescaled_row(P[k], N[k], cs, ns):
                if _rows_2d(cs, ns, M[k], H, He):  # huge or tiny: again, exactly rescaled
                    fine, rho = _relative_bounds(H, He)
                    if fine:
                        codes[k], ok[k] = _point_test(H, rho, sg, strict, probe)


# ---- the float certificates of NO_EQUILIBRIUM and FORCE_CLOSURE rows (`certify_3d`, `certify_2d`) -----
# `closure.batch.float_certificate`'s first stages for one row at a time, compiled: the same candidates
# in the same order and float operations as its numpy code (`_pure_forces`, `_planar`; `_fc`), screened
# the same way, then proved with the same error model as its `F` (`_mul`, `_add`, `_sub` here): a
# certificate is returned only where every claim of `closure.checker.claims` holds with
# |v| > e * SAFETY. A candidate that is not finite fails its screen or its proof, so it is never
# returned. Kept in this file for its cache (see the top).

BITS = 24  # `float_certificate.BITS`


@njit(cache=True)
def _fd(a, b):
    """a . b in plain floats, over len(a) terms. (No length argument: numba compiles a function once per
    literal value it is called with.)"""
    s = a[0] * b[0]
    for t in range(1, len(a)):
        s = s + a[t] * b[t]
    return s


@njit(cache=True)
def _fcross(a, b, out):
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]


@njit(cache=True)
def _funit(v):
    r = math.sqrt(_fd(v, v))
    for t in range(len(v)):
        v[t] = v[t] / r


@njit(cache=True)
def _fround(x):
    """x to BITS significant bits, ties to even; zeros and non-finite values kept (`float_certificate._round`)."""
    if not math.isfinite(x) or x == 0.0:
        return x
    m, e = math.frexp(x)
    return math.ldexp(np.rint(math.ldexp(m, BITS)), e - BITS)


@njit(cache=True)
def _moment(wt, c, d, out):
    """w_t x c (3-D) or w_t perp(c) = (-t c_1, t c_0) (2-D), plain floats."""
    if d == 2:
        out[0] = -(wt[0] * c[1])
        out[1] = wt[0] * c[0]
    else:
        _fcross(wt, c, out)


@njit(cache=True, error_model="numpy")
def _wrench_screen(c, n, mu, wf, wt, d, h, mom, u):
    for i in range(3):
        _moment(wt, c[i], d, mom)
        for t in range(d):
            h[t] = -(wf[t] + mom[t])
            u[t] = n[i, t]
        _funit(u)
        hn = _fd(h, u)
        if not hn - mu[i] * math.sqrt(max(_fd(h, h) - hn * hn, 0.0)) > 0:
            return False
    return True


@njit(cache=True, error_model="numpy")
def _wrench_proof(c, n, mu, wf, wt, d):
    """`float_certificate.wrench_proved` for one row: h_i = -(w_f + w_t x c_i) strictly inside every dual cone."""
    nz = False
    for t in range(d):
        nz = nz or wf[t] != 0.0
    for t in range(1 if d == 2 else 3):
        nz = nz or wt[t] != 0.0
    if not nz:
        return False
    hv, he = np.zeros(3), np.zeros(3)
    for i in range(3):
        ci = c[i]
        for t in range(d):
            if d == 2:  # -(w_f + (-(t c_1), t c_0))
                if t == 0:
                    m, me = _mul(wt[0], 0.0, ci[1], 0.0)
                    m = -m
                else:
                    m, me = _mul(wt[0], 0.0, ci[0], 0.0)
            else:
                t1, t2 = (t + 1) % 3, (t + 2) % 3
                a, ae = _mul(wt[t1], 0.0, ci[t2], 0.0)
                b, be = _mul(wt[t2], 0.0, ci[t1], 0.0)
                m, me = _sub(a, ae, b, be)
            s, se = _add(wf[t], 0.0, m, me)
            hv[t], he[t] = -s, se
        ni = n[i]
        hn, hne = _mul(hv[0], he[0], ni[0], 0.0)
        nn, nne = _mul(ni[0], 0.0, ni[0], 0.0)
        hh, hhe = _mul(hv[0], he[0], hv[0], he[0])
        for t in range(1, d):
            a, ae = _mul(hv[t], he[t], ni[t], 0.0)
            hn, hne = _add(hn, hne, a, ae)
            a, ae = _mul(ni[t], 0.0, ni[t], 0.0)
            nn, nne = _add(nn, nne, a, ae)
            a, ae = _mul(hv[t], he[t], hv[t], he[t])
            hh, hhe = _add(hh, hhe, a, ae)
        mm, mme = _mul(mu[i], 0.0, mu[i], 0.0)
        a, ae = _mul(mm, mme, nn, nne)
        a, ae = _mul(a, ae, hh, hhe)
        w, we = _add(1.0, 0.0, mm, mme)
        b, be = _mul(hn, hne, hn, hne)
        b, be = _mul(w, we, b, be)
        q, qe = _sub(a, ae, b, be)
        if not (_sign(hn, hne) == 1 and _sign(q, qe) == -1):
            return False
    return True


@njit(cache=True, error_model="numpy")
def _fpoint_test(R, nr, x):
    """`float_certificate._point_test_x` on the first nr rows of R (nr, 3): x = the sum of the
    normalised passing candidates (two rows or fewer: their sum)."""
    for t in range(3):
        x[t] = 0.0
    if nr <= 2:
        for r in range(nr):
            for t in range(3):
                x[t] = x[t] + R[r, t]
        return
    X = np.empty(3)
    for a in range(nr):
        for b in range(a + 1, nr):
            _fcross(R[a], R[b], X)
            allpos = allneg = True
            for r in range(nr):
                if r == a or r == b:
                    continue
                v = _fd(R[r], X)
                allpos = allpos and v >= 0
                allneg = allneg and v <= 0
            o = 1.0 if allpos else -1.0 if allneg else 0.0
            m = abs(X[0])
            for t in (1, 2):
                if abs(X[t]) > m:
                    m = abs(X[t])
            if o != 0.0 and m > 0:
                for t in range(3):
                    x[t] = x[t] + X[t] * (o / m)


@njit(cache=True)
def _normalise_row(R, r):
    m = abs(R[r, 0])
    for t in (1, 2):
        if abs(R[r, t]) > m:
            m = abs(R[r, t])
    if m > 0:
        for t in range(3):
            R[r, t] = R[r, t] / m


@njit(inline="always", cache=True)  # one call site
def _planar_2d_wrench(c, n, mu, wf, wt):
    """`float_certificate._planar_2d` for one row."""
    R = np.zeros((6, 3))
    u = np.empty(2)
    nr = np.int64(0)  # not a literal: see `_rescaled_row`
    for i in range(3):
        u[0], u[1] = n[i, 0], n[i, 1]
        _funit(u)
        p0, p1 = -u[1], u[0]
        d0, d1 = c[i, 0] - c[0, 0], c[i, 1] - c[0, 1]
        for sg in (-1.0, 1.0):
            e0 = u[0] + sg * mu[i] * p0
            e1 = u[1] + sg * mu[i] * p1
            R[nr, 0], R[nr, 1], R[nr, 2] = -e0, -e1, -(d0 * e1 - d1 * e0)
            _normalise_row(R, nr)
            nr += 1
    x = np.empty(3)
    _fpoint_test(R, nr, x)
    t = x[2]
    wf[0] = x[0] + t * c[0, 1]
    wf[1] = x[1] - t * c[0, 0]
    wt[0] = t


@njit(inline="always", cache=True)  # one call site
def _planar_lift_wrench(c, n, mu, wf3, wt3):
    """`float_certificate._planar_lift` for one row: the planar dual wrench, lifted per contact."""
    c0 = c[0]
    u0, v0, nu = np.empty(3), np.empty(3), np.empty(3)
    for t in range(3):
        u0[t] = c[1, t] - c0[t]
        v0[t] = c[2, t] - c0[t]
    _fcross(u0, v0, nu)
    R = np.zeros((6, 3))
    wedge = np.zeros(3, dtype=np.bool_)
    u, v, e, di, tmp = np.empty(3), np.empty(3), np.empty(3), np.empty(3), np.empty(3)
    nr = np.int64(0)  # not a literal: see `_rescaled_row`
    for i in range(3):
        j = 1 if i == 0 else 0
        k = 1 if i == 2 else 2
        for t in range(3):
            u[t] = c[j, t] - c[i, t]
            v[t] = c[k, t] - c[i, t]
        nv = n[i]
        w = 1 + mu[i] * mu[i]
        nn, un, vn = _fd(nv, nv), _fd(u, nv), _fd(v, nv)
        A = nn * _fd(u, u) - w * un * un
        B = nn * _fd(u, v) - w * un * vn
        C = nn * _fd(v, v) - w * vn * vn
        D = B * B - A * C
        wedge[i] = D > 0
        if not D > 0:
            continue
        r = math.sqrt(D)
        for t in range(3):
            di[t] = c[i, t] - c0[t]
        for h in range(2):
            L1 = B - r if h == 0 else B + r
            for t in range(3):
                e[t] = L1 * u[t] - A * v[t]
            if _fd(e, nv) < 0:
                for t in range(3):
                    e[t] = -e[t]
            _funit(e)
            _fcross(di, e, tmp)
            R[nr, 0], R[nr, 1], R[nr, 2] = -_fd(u0, e), -_fd(v0, e), -_fd(tmp, nu)
            _normalise_row(R, nr)
            nr += 1
    x = np.empty(3)
    _fpoint_test(R, nr, x)
    wf, wtq, h0 = np.empty(3), np.empty(3), np.empty(3)
    for t in range(3):
        wf[t] = x[0] * u0[t] + x[1] * v0[t]
        wtq[t] = x[2] * nu[t]
    nunu = _fd(nu, nu)
    s = np.empty(3)
    for i in range(3):
        nv, m = n[i], mu[i]
        for t in range(3):
            di[t] = c[i, t] - c0[t]
        _fcross(wtq, di, tmp)
        for t in range(3):
            h0[t] = -(wf[t] + tmp[t])
        mm, w, nn = m * m, 1 + m * m, _fd(nv, nv)
        hn, vn = _fd(h0, nv), _fd(nu, nv)
        a = mm * nn * nunu - w * vn * vn
        b = -2 * mm * nn * _fd(h0, nu) + 2 * w * hn * vn
        if wedge[i]:
            s[i] = -b / (2 * a)
            continue
        cq = mm * nn * _fd(h0, h0) - w * hn * hn
        side = -1.0 if vn > 0 else 1.0
        disc = math.sqrt(max(b * b - 4 * a * cq, 0.0))
        top = ((-b - disc) / (2 * a)) * side  # Python's max: the first unless a later one is greater
        t1 = ((-b + disc) / (2 * a)) * side
        if t1 > top:
            top = t1
        t2 = (hn / vn) * side
        if t2 > top:
            top = t2
        if 0.0 > top:
            top = 0.0
        base = math.sqrt(_fd(h0, h0) / nunu)
        s[i] = side * (2 * top + (base if base > 0 else 1.0))
    lam, al, be = s[0], s[2] - s[0], s[0] - s[1]
    for t in range(3):
        wf[t] = wf[t] + lam * nu[t]
        wt3[t] = wtq[t] + al * u0[t] + be * v0[t]
    _fcross(wt3, c0, tmp)
    for t in range(3):
        wf3[t] = wf[t] - tmp[t]


@njit(cache=True, error_model="numpy")
def _try_wrench(c, n, mu, wf, wt, out):
    """Round the candidate (w_f, w_t) to BITS bits, screen it in plain floats, prove it (see above):
    True, with out[:d] = w_f and out[d:] = w_t (one number in 2-D, three in 3-D), if proved."""
    d = c.shape[1]
    nt = 1 if d == 2 else 3
    for t in range(d):
        wf[t] = _fround(wf[t])
    for t in range(nt):
        wt[t] = _fround(wt[t])
    h, mom, u = np.empty(d), np.empty(d), np.empty(d)
    if not (_wrench_screen(c, n, mu, wf, wt, d, h, mom, u) and _wrench_proof(c, n, mu, wf, wt, d)):
        return False
    for t in range(d):
        out[t] = wf[t]
    for t in range(nt):
        out[d + t] = wt[t]
    return True


@njit(cache=True, error_model="numpy")
def _pure_wrench(c, n, mu, out):
    """The pure-force candidates of `float_certificate._pure_forces` in order (minus the sum of the
    unit normals, of each pair, and in 3-D the centre of their spherical triangle), each tried with
    `_try_wrench`: the number of the first proved (1, 2, ...), or 0."""
    d = c.shape[1]
    U = np.empty((3, d))
    for i in range(3):
        for t in range(d):
            U[i, t] = n[i, t]
        _funit(U[i])
    wf, wt = np.zeros(d), np.zeros(1 if d == 2 else 3)
    cc, a, b = np.empty(3), np.empty(3), np.empty(3)
    for q in range(5 if d == 3 else 4):
        for t in range(wt.shape[0]):
            wt[t] = 0.0
        if q == 0:
            for t in range(d):
                wf[t] = -(U[0, t] + U[1, t] + U[2, t])
        elif q <= 3:
            i = 0 if q <= 2 else 1
            j = 1 if q == 1 else 2
            for t in range(d):
                wf[t] = -(U[i, t] + U[j, t])
        else:
            for t in range(3):
                a[t] = U[1, t] - U[0, t]
                b[t] = U[2, t] - U[0, t]
            _fcross(a, b, cc)
            sg = -1.0 if _fd(cc, U[0]) < 0 else 1.0
            for t in range(3):
                wf[t] = -cc[t] * sg
        if _try_wrench(c, n, mu, wf, wt, out):
            return q + 1
    return 0


@njit(inline="always", cache=True)
def _fc_rows_2d(c, n, mu, H):
    """`float_certificate._fc_rows` for one planar row: the six edge rows in squeeze coordinates."""
    dj, dk, al = np.empty(2), np.empty(2), np.empty(2)
    for i in range(3):
        j = 1 if i == 0 else 0
        k = 1 if i == 2 else 2
        for t in range(2):
            dj[t] = c[j, t] - c[i, t]
            dk[t] = c[k, t] - c[i, t]
        nv, m = n[i], mu[i]
        pj, pk = COORD[i, 0], COORD[i, 1]
        nx, ny = nv[0], nv[1]
        for h in range(2):
            if h == 0:  # mu n - perp(n), perp(x, y) = (-y, x)
                al[0], al[1] = m * nx + ny, m * ny - nx
            else:
                al[0], al[1] = m * nx - ny, m * ny + nx
            H[2 * i + h, pj] = _fd(al, dj)
            H[2 * i + h, pk] = _fd(al, dk)


@njit(inline="always", cache=True)
def _fc_rows_3d(c, n, mu, H):
    """`float_certificate._fc_rows` for one 3-D row: the six edge rows of the planar cones."""
    dj, dk = np.empty(3), np.empty(3)
    for i in range(3):
        j = 1 if i == 0 else 0
        k = 1 if i == 2 else 2
        for t in range(3):
            dj[t] = c[j, t] - c[i, t]
            dk[t] = c[k, t] - c[i, t]
        nv, m = n[i], mu[i]
        pj, pk = COORD[i, 0], COORD[i, 1]
        w = 1 + m * m
        nn = _fd(nv, nv)
        un, vn = _fd(dj, nv), _fd(dk, nv)
        uu, vv, uv = _fd(dj, dj), _fd(dk, dk), _fd(dj, dk)
        A = nn * uu - w * un * un
        B = nn * uv - w * un * vn
        C = nn * vv - w * vn * vn
        r = math.sqrt(max(B * B - A * C, 0.0))
        yn0, yn1 = vv * un - uv * vn, uu * vn - uv * un
        for h in range(2):
            L1 = B - r if h == 0 else B + r
            sg = -1.0 if A * yn0 + L1 * yn1 < 0 else 1.0
            H[2 * i + h, pj] = A * sg
            H[2 * i + h, pk] = L1 * sg


@njit(cache=True, error_model="numpy")
def _fc_proof(c, n, mu, H, x):
    """The FORCE_CLOSURE evidence of one row from its edge rows H (6, 3) (`_fc_rows_2d`, `_fc_rows_3d`):
    squeeze coordinates x (3,) from `float_certificate._point_test_x` in the same float operations,
    rounded to BITS bits, with the forces f_i = sum_k x_k M[i][k] (`_squeeze_forces_F`) proved strictly
    inside their cones (`forces_proved`, `_mul` and friends). True if proved (the certificate's forces
    are then computed exactly from x)."""
    d = c.shape[1]
    # `_point_test_x`: the sum of the normalised passing candidates, in PAIRS order
    X = np.empty(3)
    for t in range(3):
        x[t] = 0.0
    for p in range(15):
        a, b = PA[p], PB[p]
        _fcross(H[a], H[b], X)
        allpos = allneg = True
        for r in range(6):
            if r == a or r == b:
                continue
            v = H[r, 0] * X[0] + H[r, 1] * X[1] + H[r, 2] * X[2]
            allpos = allpos and v >= 0
            allneg = allneg and v <= 0
        o = 1.0 if allpos else -1.0 if allneg else 0.0
        mx = max(abs(X[0]), max(abs(X[1]), abs(X[2])))
        s = o / (mx if mx > 0 else math.inf)
        for t in range(3):
            y = X[t] * s
            if math.isnan(y):
                y = 0.0
            elif math.isinf(y):  # np.nan_to_num
                y = 1.7976931348623157e308 if y > 0 else -1.7976931348623157e308
            x[t] = y if p == 0 else x[t] + y
    nz = False
    for t in range(3):
        x[t] = _fround(x[t])
        if not math.isfinite(x[t]):
            return False
        nz = nz or x[t] != 0.0
    if not nz:
        return False
    # `forces_proved(_squeeze_forces_F)`: f_i = x_a (c_j - c_i) + x_b (c_k - c_i), strictly in its cone
    fv, fe = np.empty(d), np.empty(d)
    for i in range(3):
        j = 1 if i == 0 else 0
        k = 1 if i == 2 else 2
        xa, xb = x[COORD[i, 0]], x[COORD[i, 1]]
        for t in range(d):
            g, ge = _sub(c[j, t], 0.0, c[i, t], 0.0)
            p1, p1e = _mul(xa, 0.0, g, ge)
            g, ge = _sub(c[k, t], 0.0, c[i, t], 0.0)
            p2, p2e = _mul(xb, 0.0, g, ge)
            fv[t], fe[t] = _add(p1, p1e, p2, p2e)
        nv = n[i]
        fn, fne = _mul(fv[0], fe[0], nv[0], 0.0)
        nn, nne = _mul(nv[0], 0.0, nv[0], 0.0)
        ff, ffe = _mul(fv[0], fe[0], fv[0], fe[0])
        for t in range(1, d):
            a_, ae = _mul(fv[t], fe[t], nv[t], 0.0)
            fn, fne = _add(fn, fne, a_, ae)
            a_, ae = _mul(nv[t], 0.0, nv[t], 0.0)
            nn, nne = _add(nn, nne, a_, ae)
            a_, ae = _mul(fv[t], fe[t], fv[t], fe[t])
            ff, ffe = _add(ff, ffe, a_, ae)
        mm, mme = _mul(mu[i], 0.0, mu[i], 0.0)
        w, we = _add(1.0, 0.0, mm, mme)
        q, qe = _cone_form(nn, nne, ff, ffe, fn, fne, fn, fne, w, we)
        if not (_sign(fn, fne) == 1 and _sign(q, qe) == -1):
            return False
    return True




@njit(cache=True, error_model="numpy")
def _fc_mu(mu):
    """Friction at every contact (`_fc_proof` needs it)."""
    return mu[0] > 0.0 and mu[1] > 0.0 and mu[2] > 0.0


@njit(cache=True, nogil=True, error_model="numpy")
def certify_3d(P, N, M, codes, found, vals):
    """The float certificates of 3-D rows whose verdict codes are known (exact): for a NO_EQUILIBRIUM
    row found[k] = the candidate proved (1-5 the pure forces of `_pure_wrench`, 6 the planar wrench
    lifted, `_planar_lift_wrench`; 0: none) with vals[k, :3] = w_f, vals[k, 3:] = w_t; for a
    FORCE_CLOSURE row found[k] = 1 where `_fc_proof` proved the squeeze coordinates vals[k, :3]; 0
    for every other row (the numpy stages of `closure.batch.float_certificate` try those). P, N
    (n, 3, 3), M (n, 3), vals (n, 6). Serial, without the GIL: the batch path and `closure.check`'s
    one row share it."""
    wf, wt, H = np.zeros(3), np.zeros(3), np.zeros((6, 3))
    for k in range(P.shape[0]):
        found[k] = 0
        if codes[k] == NO:
            q = _pure_wrench(P[k], N[k], M[k], vals[k])
            if q == 0:
                _planar_lift_wrench(P[k], N[k], M[k], wf, wt)
                q = 6 if _try_wrench(P[k], N[k], M[k], wf, wt, vals[k]) else 0
            found[k] = q
        elif codes[k] == FC and _fc_mu(M[k]):
            H[:, :] = 0.0
            _fc_rows_3d(P[k], N[k], M[k], H)
            found[k] = 1 if _fc_proof(P[k], N[k], M[k], H, vals[k]) else 0


@njit(cache=True, nogil=True, error_model="numpy")
def certify_2d(P, N, M, codes, found, vals):
    """`certify_3d` for planar rows: candidates 1-4 the pure forces, 5 the planar wrench
    (`_planar_2d_wrench`); vals[k, :2] = w_f, vals[k, 2] = w_t."""
    wf, wt, H = np.zeros(2), np.zeros(1), np.zeros((6, 3))
    for k in range(P.shape[0]):
        found[k] = 0
        if codes[k] == NO:
            q = _pure_wrench(P[k], N[k], M[k], vals[k])
            if q == 0:
                _planar_2d_wrench(P[k], N[k], M[k], wf, wt)
                q = 5 if _try_wrench(P[k], N[k], M[k], wf, wt, vals[k]) else 0
            found[k] = q
        elif codes[k] == FC and _fc_mu(M[k]):
            H[:, :] = 0.0
            _fc_rows_2d(P[k], N[k], M[k], H)
            found[k] = 1 if _fc_proof(P[k], N[k], M[k], H, vals[k]) else 0


# ---- the double-double stage of the 3-D rows (`_dd_3d`) -------------------------------------------
#
# Where the float bounds of `_one_3d` leave a sign undecided (an exactly marginal squeeze, a contact
# plane tangent to a cone, a planar edge along a triangle side, such inputs moved by a few ulps), the
# row is decided again from its inputs in double-double, with the rules of the scalar exact path
# (`closure.core.decide`, `friction_cone.plane_cone`, `point_test.run_point_test`): rays and zero
# cones, the A / C / axes forms, exact zeros. A value is a tuple (h, l, e) as `closure.exact.expansion.XF`
# holds it (h + l a double-double, the real value within e of it), with the same operations and bounds
# (derived in `closure.exact.roundoff`); e == 0 means h + l is the value, which decides the exact zeros
# of the polynomial values of float inputs wherever no rounding fell below the double-double. What
# this stage cannot decide (collinear contacts, exact zeros behind an irrational square root, values
# out of range) goes to the exact path as before. These functions are called, not inlined: their
# code is compiled once, and a row the float bounds decide never reaches them.

from closure.exact.roundoff import BIG as XF_BIG  # noqa: E402
from closure.exact.roundoff import SAFETY as XF_SAFETY  # noqa: E402  (the scalar factor, as XF.sign)
from closure.exact.roundoff import SPLIT as XF_SPLIT  # noqa: E402
from closure.exact.roundoff import SQRT_PROP as XF_SQRT_PROP  # noqa: E402
from closure.exact.roundoff import TINY as XF_TINY  # noqa: E402
from closure.exact.roundoff import XF_ADD, XF_LOWER, XF_MUL, XF_ROUND  # noqa: E402
from closure.exact.roundoff import U as XF_U  # noqa: E402

#: the constants of this section as Python holds them now (compared with `compiled_xf_constants`,
#: as CONSTANTS is with `compiled_constants`)
XF_CONSTANTS = (XF_BIG, XF_SAFETY, XF_SPLIT, XF_SQRT_PROP, XF_TINY, XF_ADD, XF_LOWER, XF_MUL, XF_ROUND, XF_U)


@njit(cache=True, error_model="numpy")
def compiled_xf_constants():
    """The double-double stage's constants as this module's compiled code holds them."""
    return (XF_BIG, XF_SAFETY, XF_SPLIT, XF_SQRT_PROP, XF_TINY, XF_ADD, XF_LOWER, XF_MUL, XF_ROUND, XF_U)


@njit(cache=True, error_model="numpy")
def _x(v):
    """A float as an exact double-double."""
    return (v, 0.0, 0.0)


@njit(cache=True, error_model="numpy")
def _xadd(a, b):
    """a + b (`XF.__add__`): TwoSum of the high parts and of the small parts; only the two
    remainders that fall below the double-double are charged, exactly known."""
    ah, al, ae = a
    bh, bl, be = b
    s = ah + bh
    bb = s - ah
    se = (ah - (s - bb)) + (bh - bb)
    e = ae + be
    if se == 0.0 and al == 0.0 and bl == 0.0:
        return (s, 0.0, e)
    t = al + bl
    bb = t - al
    te = (al - (t - bb)) + (bl - bb)
    v = se + t
    bb = v - se
    ve = (se - (v - bb)) + (t - bb)
    h = s + v
    bb = h - s
    lo = (s - (h - bb)) + (v - bb)
    if te != 0.0 or ve != 0.0:
        e = e + abs(te) + abs(ve)
    return (h, lo, e)


@njit(cache=True, error_model="numpy")
def _xneg(a):
    return (-a[0], -a[1], a[2])


@njit(cache=True, error_model="numpy")
def _xsub(a, b):
    return _xadd(a, _xneg(b))


@njit(cache=True, error_model="numpy")
def _xmul(a, b):
    """a * b (`XF.__mul__`): Dekker's TwoProduct of the high parts (Veltkamp splitting, no FMA), the
    cross terms rounded and charged XF_MUL, the propagated bounds; outside TwoProduct's range the
    product's rounding is charged as U |p| + eta."""
    ah, al, ae = a
    bh, bl, be = b
    if (ah == 0.0 and ae == 0.0) or (bh == 0.0 and be == 0.0):
        return (0.0, 0.0, 0.0)
    p = ah * bh
    if abs(ah) < XF_BIG and abs(bh) < XF_BIG and abs(p) >= XF_TINY:
        t = XF_SPLIT * ah
        x1 = t - (t - ah)
        x2 = ah - x1
        t = XF_SPLIT * bh
        y1 = t - (t - bh)
        y2 = bh - y1
        pe = ((x1 * y1 - p) + x1 * y2 + x2 * y1) + x2 * y2
        rnd = 0.0
    else:
        pe, rnd = 0.0, XF_U * abs(p) + ETA
    if al == 0.0 and bl == 0.0:
        if ae == 0.0 and be == 0.0:  # p + pe is the product: no error
            return (p, pe, rnd)
        s = pe
    else:
        t1, t2, t3 = ah * bl, al * bh, al * bl
        s = ((pe + t1) + t2) + t3
        rnd += XF_MUL * (abs(pe) + abs(t1) + abs(t2) + abs(t3)) + 4 * ETA
    h = p + s
    bb = h - p
    lo = (p - (h - bb)) + (s - bb)
    if ae != 0.0 or be != 0.0:
        rnd += (abs(ah) + abs(al)) * be + (abs(bh) + abs(bl)) * ae + ae * be + ETA
    return (h, lo, rnd)


@njit(cache=True, error_model="numpy")
def _xsqrt(x):
    """sqrt of a value whose sign is known to be >= 0 (`XF.sqrt`): one Newton step from sqrt(h)
    with its a-posteriori bound, and the propagated min(sqrt(e), e / sqrt(x))."""
    xh, xl, e = x
    if not (math.isfinite(xh) and math.isfinite(e)):
        return (math.nan, 0.0, math.inf)
    if xh <= 0.0:
        return (0.0, 0.0, math.sqrt(e) * XF_SQRT_PROP + ETA if e != 0.0 else 0.0)
    r = math.sqrt(xh)
    p = r * r
    if not (r < XF_BIG) or p < XF_TINY:  # TwoProduct of r r cannot be trusted
        return (r, 0.0, math.inf)
    t = XF_SPLIT * r
    x1 = t - (t - r)
    x2 = r - x1
    pe = ((x1 * x1 - p) + x1 * x2 + x2 * x1) + x2 * x2
    q = xh - p  # exact (Sterbenz)
    res = (q - pe) + xl
    res_err = XF_ADD * (abs(q) + abs(pe) + abs(xl))
    d = 0.0
    if res == 0.0 and res_err == 0.0:
        h, lo, err = r, 0.0, 0.0
    else:
        corr = res / (2.0 * r)
        h = r + corr
        bb = h - r
        lo = (r - (h - bb)) + (corr - bb)
        d = (abs(res) + res_err) / r
        err = d * d / (2.0 * r) + res_err / (2.0 * r) + XF_ROUND * abs(corr)
    if e != 0.0:
        lo_root = (r - d) * XF_LOWER if (res != 0.0 or res_err != 0.0) else r * XF_LOWER
        prop = math.sqrt(e) if lo_root <= 0.0 else min(math.sqrt(e), e / lo_root)
        err += prop * XF_SQRT_PROP + ETA
    return (h, lo, err)


@njit(cache=True, error_model="numpy")
def _xsign(a):
    """-1, 0 or 1 where the bound decides (`XF.sign`: e == 0 is the exact value), else UNDECIDED."""
    h, lo, e = a
    if not (math.isfinite(h) and math.isfinite(e) and math.isfinite(lo)):
        return UNDECIDED
    if e == 0.0:
        return (h > 0.0) - (h < 0.0)
    if abs(h) * XF_LOWER > e * XF_SAFETY:
        return 1 if h > 0.0 else -1
    return UNDECIDED


@njit(cache=True, error_model="numpy")
def _xdot3(a0, a1, a2, b0, b1, b2):
    return _xadd(_xadd(_xmul(a0, b0), _xmul(a1, b1)), _xmul(a2, b2))


@njit(cache=True, error_model="numpy")
def _xdiff(c, j, i, t):
    """c[j, t] - c[i, t], exact as a double-double (TwoSum)."""
    return _xsub(_x(c[j, t]), _x(c[i, t]))


@njit(cache=True, error_model="numpy")
def _xform(nn, aa, an, bn, w):
    """`_cone_form` in double-double: |n|^2 (a . b) - w (a . n)(b . n)."""
    return _xsub(_xmul(nn, aa), _xmul(w, _xmul(an, bn)))


@njit(cache=True, error_model="numpy")
def _xsq_dot(c, n, q, j, k, w):
    """(sign of d . n_q, sign of the cone form at d) for d = c_k - c_j, contact q (the squeeze)."""
    d0, d1, d2 = _xdiff(c, k, j, 0), _xdiff(c, k, j, 1), _xdiff(c, k, j, 2)
    n0, n1, n2 = _x(n[q, 0]), _x(n[q, 1]), _x(n[q, 2])
    fn = _xdot3(d0, d1, d2, n0, n1, n2)
    nn = _xdot3(n0, n1, n2, n0, n1, n2)
    ff = _xdot3(d0, d1, d2, d0, d1, d2)
    return _xsign(fn), _xsign(_xform(nn, ff, fn, fn, w))


@njit(cache=True, error_model="numpy")
def _dd_squeeze(c, n, zi, Wx):
    """Contact zi holds only zero force: the squeeze d = c_k - c_j between the other two, in the
    closed cones (a cone form <= 0 with f . n of the right sign; the form is 0 only on the cone's
    boundary, where f . n != 0 since d != 0). (code, good)."""
    j = 1 if zi == 0 else 0
    k = 1 if zi == 2 else 2
    sa0, sq0 = _xsq_dot(c, n, j, j, k, (Wx[j, 0], Wx[j, 1], Wx[j, 2]))
    sa1, sq1 = _xsq_dot(c, n, k, j, k, (Wx[k, 0], Wx[k, 1], Wx[k, 2]))
    if sq0 == UNDECIDED or sq1 == UNDECIDED:
        return NO, False
    if sq0 > 0 or sq1 > 0:
        return NO, True
    if sa0 == UNDECIDED or sa1 == UNDECIDED:
        return NO, False
    return (EQ, True) if sa0 * sa1 < 0 else (NO, True)


@njit(cache=True, error_model="numpy")
def _dd_rows(c, n, Wx, i, kind, Hh, Hl, He, base, gen, R):
    """Append contact i's point-test rows (in squeeze coordinates x, double-double) at row R: a wedge
    (kind -1) its two oriented edge rows, a ray (kind 0) L, -L and n . f as
    `friction_cone.plane_cone` does, from the A form where A != 0, else the C form, else the axes.
    Returns the new row count, or -1 where a sign stays undecided."""
    j = 1 if i == 0 else 0
    k = 1 if i == 2 else 2
    u0, u1, u2 = _xdiff(c, j, i, 0), _xdiff(c, j, i, 1), _xdiff(c, j, i, 2)
    v0, v1, v2 = _xdiff(c, k, i, 0), _xdiff(c, k, i, 1), _xdiff(c, k, i, 2)
    n0, n1, n2 = _x(n[i, 0]), _x(n[i, 1]), _x(n[i, 2])
    nn = _xdot3(n0, n1, n2, n0, n1, n2)
    un = _xdot3(u0, u1, u2, n0, n1, n2)
    vn = _xdot3(v0, v1, v2, n0, n1, n2)
    uu = _xdot3(u0, u1, u2, u0, u1, u2)
    vv = _xdot3(v0, v1, v2, v0, v1, v2)
    uv = _xdot3(u0, u1, u2, v0, v1, v2)
    w = (Wx[i, 0], Wx[i, 1], Wx[i, 2])
    A = _xform(nn, uu, un, un, w)
    B = _xform(nn, uv, un, vn, w)
    C = _xform(nn, vv, vn, vn, w)
    sA = _xsign(A)
    if sA == UNDECIDED:
        return -1
    which = 0  # 0: A form, 1: C form, 2: the axes y1, y2
    if sA == 0:
        sC = _xsign(C)
        if sC == UNDECIDED:
            return -1
        which = 1 if sC != 0 else 2
    t0, t1 = COORD[i, 0], COORD[i, 1]
    if kind == 0:  # a ray: D = 0
        if which == 2:
            return -1  # A = C = 0 with D = 0 makes Q vanish: not a cone (never reached)
        L0, L1 = (A, B) if which == 0 else (B, C)
        for h in range(3):
            r = R + h
            for t in range(3):
                Hh[r, t], Hl[r, t], He[r, t] = 0.0, 0.0, 0.0
            if h == 2:
                a0, a1 = un, vn
            elif h == 0:
                a0, a1 = L0, L1
            else:
                a0, a1 = _xneg(L0), _xneg(L1)
            Hh[r, t0], Hl[r, t0], He[r, t0] = a0
            Hh[r, t1], Hl[r, t1], He[r, t1] = a1
            base[r] = R if h < 2 else R + 2  # L and -L: one plane, zero together
            gen[r] = h != 1
        return R + 3
    D = _xsub(_xmul(B, B), _xmul(A, C))
    if _xsign(D) != 1:
        return -1  # D > 0 for a cut cone; a bound that cannot see it leaves the row
    rt = _xsqrt(D)
    yn0 = _xsub(_xmul(vv, un), _xmul(uv, vn))
    yn1 = _xsub(_xmul(uu, vn), _xmul(uv, un))
    for h in range(2):
        if which == 0:
            a0, a1 = A, (_xsub(B, rt) if h == 0 else _xadd(B, rt))
        elif which == 1:
            a0, a1 = (_xsub(B, rt) if h == 0 else _xadd(B, rt)), C
        else:
            a0, a1 = (_x(1.0), _x(0.0)) if h == 0 else (_x(0.0), _x(1.0))
        orient = _xsign(_xadd(_xmul(a0, yn0), _xmul(a1, yn1)))
        if orient != 1 and orient != -1:
            return -1
        if orient < 0:
            a0, a1 = _xneg(a0), _xneg(a1)
        r = R + h
        for t in range(3):
            Hh[r, t], Hl[r, t], He[r, t] = 0.0, 0.0, 0.0
        Hh[r, t0], Hl[r, t0], He[r, t0] = a0
        Hh[r, t1], Hl[r, t1], He[r, t1] = a1
        base[r] = r
        gen[r] = True
    return R + 2


@njit(cache=True, error_model="numpy")
def _xrow(Hh, Hl, He, r, t):
    return (Hh[r, t], Hl[r, t], He[r, t])


@njit(cache=True, error_model="numpy")
def _dd_point_test(Hh, Hl, He, base, gen, R, sg, strict):
    """`point_test.run_point_test` on R rows in double-double: every pair of generating rows gives
    a candidate (their cross product; one whose coordinates are all exactly zero is none), each row
    is signed on it (a row of the same plane as a generating one is zero there), a candidate with a
    row certainly of each sign fails; FORCE_CLOSURE where every row is strict on some passing
    candidate. Where a candidate stays unsure (an exact zero behind a square root), the candidates
    that may pass are summed into a probe point as `_point_test` does: every row certainly strict
    there is force closure whatever the unsure candidates are. (code, good): good is False where a
    sign that matters stays undecided."""
    passing = False
    unsure_seen = False
    probe = np.zeros(3)
    for r in range(R):
        strict[r] = False
    for a in range(R):
        if not gen[a]:
            continue
        for b in range(a + 1, R):
            if not gen[b]:
                continue
            a0, a1, a2 = _xrow(Hh, Hl, He, a, 0), _xrow(Hh, Hl, He, a, 1), _xrow(Hh, Hl, He, a, 2)
            b0, b1, b2 = _xrow(Hh, Hl, He, b, 0), _xrow(Hh, Hl, He, b, 1), _xrow(Hh, Hl, He, b, 2)
            X0 = _xsub(_xmul(a1, b2), _xmul(a2, b1))
            X1 = _xsub(_xmul(a2, b0), _xmul(a0, b2))
            X2 = _xsub(_xmul(a0, b1), _xmul(a1, b0))
            s0, s1, s2 = _xsign(X0), _xsign(X1), _xsign(X2)
            if s0 == 0 and s1 == 0 and s2 == 0:
                continue  # the zero vector: no candidate
            unsure = not (s0 == 1 or s0 == -1 or s1 == 1 or s1 == -1 or s2 == 1 or s2 == -1)
            npos = nneg = 0
            for r in range(R):
                sg[r] = 0
                if r == a or r == b or base[r] == base[a] or base[r] == base[b]:
                    continue
                s = _xsign(_xdot3(_xrow(Hh, Hl, He, r, 0), _xrow(Hh, Hl, He, r, 1), _xrow(Hh, Hl, He, r, 2),
                                  X0, X1, X2))
                if s == UNDECIDED:
                    unsure = True
                    continue
                sg[r] = s
                npos += s > 0
                nneg += s < 0
            if npos and nneg:
                continue
            _add_probe(probe, X0[0], X1[0], X2[0], -1.0 if nneg else 1.0)
            if unsure:
                unsure_seen = True
                continue
            if nneg == 0:
                passing = True
                for r in range(R):
                    if sg[r] > 0:
                        strict[r] = True
            if npos == 0:
                passing = True
                for r in range(R):
                    if sg[r] < 0:
                        strict[r] = True
    if unsure_seen:
        return (FC, True) if _dd_probe_is_interior(Hh, Hl, He, R, probe) else (NO, False)
    if not passing:
        return NO, True
    for r in range(R):
        if not strict[r]:
            return EQ, True
    return FC, True


@njit(cache=True, error_model="numpy")
def _dd_probe_is_interior(Hh, Hl, He, R, probe):
    """Is every row certainly of one strict sign at the float point probe (exact, as it is)? Then
    probe or -probe is a point strict on every row: force closure (`_probe_is_interior`; a ray's rows
    L and -L are never both strict, so a row set with a ray never passes)."""
    npos = nneg = 0
    p0, p1, p2 = _x(probe[0]), _x(probe[1]), _x(probe[2])
    for r in range(R):
        s = _xsign(_xdot3(_xrow(Hh, Hl, He, r, 0), _xrow(Hh, Hl, He, r, 1), _xrow(Hh, Hl, He, r, 2), p0, p1, p2))
        if s != 1 and s != -1:
            return False
        npos += s > 0
        nneg += s < 0
    return npos == R or nneg == R


#: zk bits beyond the zero cones' (bits 0-2), set only by `_dd_3d`: contact i's planar cone is a ray
#: (the contact plane touches the cone) at bit 3 + i; the contacts are collinear (no contact plane) at bit 6
ZK_RAY, ZK_COLLINEAR = 8, 64


@njit(cache=True, error_model="numpy")
def _dd_3d(c, n, mu):
    """Decide a 3-D row in double-double as the exact path does: (code, good, zk bits: the zero
    cones, and `ZK_RAY`, `ZK_COLLINEAR`)."""
    u0, u1, u2 = _xdiff(c, 1, 0, 0), _xdiff(c, 1, 0, 1), _xdiff(c, 1, 0, 2)
    v0, v1, v2 = _xdiff(c, 2, 0, 0), _xdiff(c, 2, 0, 1), _xdiff(c, 2, 0, 2)
    nu0 = _xsub(_xmul(u1, v2), _xmul(u2, v1))
    nu1 = _xsub(_xmul(u2, v0), _xmul(u0, v2))
    nu2 = _xsub(_xmul(u0, v1), _xmul(u1, v0))
    s0, s1, s2 = _xsign(nu0), _xsign(nu1), _xsign(nu2)
    if not (s0 == 1 or s0 == -1 or s1 == 1 or s1 == -1 or s2 == 1 or s2 == -1):
        if s0 == 0 and s1 == 0 and s2 == 0:  # collinear or coincident contacts, exactly:
            return NO, False, ZK_COLLINEAR  # `kernel_dd_collinear_3d`'s
        return NO, False, 0  # unsure: the exact path
    nn2 = _xdot3(nu0, nu1, nu2, nu0, nu1, nu2)
    Wx = np.zeros((3, 3))  # 1 + mu_i^2 as (h, l, e)
    kinds = np.zeros(3, dtype=np.int64)  # -1 a wedge, 0 a ray (the plane touches the cone), 1 zero
    nzero = 0
    zi = np.int64(-1)
    zmask = 0
    for i in range(3):
        m2 = _xmul(_x(mu[i]), _x(mu[i]))
        w = _xadd(_x(1.0), m2)
        Wx[i, 0], Wx[i, 1], Wx[i, 2] = w
        n0, n1, n2 = _x(n[i, 0]), _x(n[i, 1]), _x(n[i, 2])
        nd = _xdot3(n0, n1, n2, nu0, nu1, nu2)
        nn = _xdot3(n0, n1, n2, n0, n1, n2)
        z = _xsub(_xmul(w, _xmul(nd, nd)), _xmul(_xmul(m2, nn), nn2))
        sz = _xsign(z)
        if sz == UNDECIDED:
            return NO, False, 0
        kinds[i] = sz
        if sz == 0:
            zmask |= ZK_RAY << i
        if sz > 0:
            nzero += 1
            zi = i
            zmask |= 1 << i
    if nzero >= 2:
        return NO, True, zmask
    if nzero == 1:
        code, good = _dd_squeeze(c, n, zi, Wx)
        return code, good, zmask
    Hh, Hl, He = np.zeros((9, 3)), np.zeros((9, 3)), np.zeros((9, 3))
    base = np.zeros(9, dtype=np.int64)
    gen = np.zeros(9, dtype=np.bool_)
    R = 0
    for i in range(3):
        R = _dd_rows(c, n, Wx, i, kinds[i], Hh, Hl, He, base, gen, R)
        if R < 0:
            return NO, False, 0
    code, good = _dd_point_test(Hh, Hl, He, base, gen, R, np.zeros(9, dtype=np.int64), np.zeros(9, dtype=np.bool_))
    return code, good, zmask


@njit(cache=True, nogil=True, error_model="numpy")
def kernel_dd_3d(P, N, M, rows, codes, ok, zk):
    """The double-double stage over the rows `kernel_3d` left undecided (indices `rows` into the
    same arrays): codes[k], ok[k] where `_dd_3d` decides row k (the others are left as they are, ok[k]
    False: the exact path), and zk[k] for every row given. Compiled on its first call, so a batch the float bounds
    decide never compiles it. Serial, without the GIL."""
    cs, ns = np.empty((3, 3)), np.empty((3, 3))
    for q in range(rows.shape[0]):
        k = rows[q]
        c, nk = P[k], N[k]
        for attempt in range(2):
            code, good, z = _dd_3d(c, nk, M[k])
            if good or attempt == 1 or not _rescaled_row(P[k], N[k], cs, ns):
                break
            c, nk = cs, ns  # far from 1: again, exactly rescaled, as `kernel_3d` does
        zk[k] = z  # ZK_COLLINEAR on an undecided row: `kernel_dd_collinear_3d` takes it
        if good:
            codes[k], ok[k] = code, True


@njit(cache=True, nogil=True, error_model="numpy")
def kernel_dd_collinear_3d(P, N, M, rows, codes, ok):
    """`_dd_collinear` over the rows `kernel_dd_3d` found collinear (zk bit `ZK_COLLINEAR`): codes[k],
    ok[k] where it decides. A kernel of its own, compiled on the first batch with such rows."""
    cs, ns = np.empty((3, 3)), np.empty((3, 3))
    for q in range(rows.shape[0]):
        k = rows[q]
        c, nk = P[k], N[k]
        for attempt in range(2):
            code, good = _dd_collinear(c, nk, M[k])
            if good or attempt == 1 or not _rescaled_row(P[k], N[k], cs, ns):
                break
            c, nk = cs, ns  # far from 1: again, exactly rescaled, as `kernel_dd_3d` does
        if good:
            codes[k], ok[k] = code, True


@njit(cache=True, error_model="numpy")
def _xin_cone(f0, f1, f2, n, mu, i):
    """Is the double-double force f in contact i's closed friction cone (`cone.in_cone`): 1 yes,
    0 no, -1 unsure."""
    n0, n1, n2 = _x(n[i, 0]), _x(n[i, 1]), _x(n[i, 2])
    fn = _xdot3(f0, f1, f2, n0, n1, n2)
    s = _xsign(fn)
    if s == UNDECIDED:
        return -1
    if s < 0:
        return 0
    w = _xadd(_x(1.0), _xmul(_x(mu[i]), _x(mu[i])))
    q = _xsign(_xform(_xdot3(n0, n1, n2, n0, n1, n2), _xdot3(f0, f1, f2, f0, f1, f2), fn, fn, w))
    if q == UNDECIDED:
        return -1
    return 1 if q <= 0 else 0


@njit(cache=True, error_model="numpy")
def _unit_axes(n, mu):
    """(U, sa, ca): the unit normals (3, 3), and sin(alpha_i), cos(alpha_i) of the cones' half-angles
    (mu >= 1e150: a half-space, sin 1 and cos 0, where 1 + mu^2 would overflow)."""
    U = np.empty((3, 3))
    sa, ca = np.empty(3), np.empty(3)
    for i in range(3):
        for t in range(3):
            U[i, t] = n[i, t]
        _funit(U[i])
        big = mu[i] >= 1e150
        r = 1.0 if big else math.sqrt(1.0 + mu[i] * mu[i])
        sa[i] = 1.0 if big else mu[i] / r
        ca[i] = 0.0 if big else 1.0 / r
    return U, sa, ca


@njit(cache=True, error_model="numpy")
def _line_frame(ell, e1, e2):
    """The unit direction of ell (returned) and unit e1, e2 orthogonal to it and to each other (out)."""
    lh = ell.copy()
    _funit(lh)
    k = 0
    if abs(lh[1]) < abs(lh[k]):
        k = 1
    if abs(lh[2]) < abs(lh[k]):
        k = 2
    ek = np.zeros(3)
    ek[k] = 1.0
    _fcross(lh, ek, e1)
    _funit(e1)
    _fcross(lh, e1, e2)
    return lh


@njit(cache=True, error_model="numpy")
def _walked_wrench(c, n, mu, ell, s, coincident, out):
    """A separating wrench for collinear (or coincident) contacts by a perceptron walk: h_i = a +
    s_i b (b orthogonal to ell; b = 0 for contacts at one point) moved, in shrinking steps, towards
    the dual cone axis of the contact whose margin h_i . U_i / |h_i| - sin(alpha_i) is the least;
    the point of largest least margin is rounded and proved (`_try_wrench`), as soon as the margin
    is positive and again each time it has doubled, and at the end. A float heuristic: what it finds
    is proved on its own, and True only then."""
    U, sa, ca = _unit_axes(n, mu)
    a, b, h = np.zeros(3), np.zeros(3), np.zeros(3)
    ba, bb = np.zeros(3), np.zeros(3)
    for t in range(3):
        a[t] = U[0, t] + U[1, t] + U[2, t]
    ll = ell[0] * ell[0] + ell[1] * ell[1] + ell[2] * ell[2]
    best, tried = -math.inf, 0.0
    for it in range(WALK_STEPS):
        worst, wi = math.inf, 0
        for i in range(3):
            for t in range(3):
                h[t] = a[t] + s[i] * b[t]
            hh = math.sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2])
            m = (h[0] * U[i, 0] + h[1] * U[i, 1] + h[2] * U[i, 2]) / hh - sa[i] if hh > 0.0 else -1.0
            if m < worst:
                worst, wi = m, i
        if worst > best:
            best = worst
            for t in range(3):
                ba[t], bb[t] = a[t], b[t]
            if best > 0.0 and (tried == 0.0 or best >= 2.0 * tried):
                tried = best
                if _walk_wrench_proved(c, n, mu, ell, ll, coincident, ba, bb, out):
                    return True
        for t in range(3):
            h[t] = a[t] + s[wi] * b[t]
        hh = math.sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2])
        eta = (0.5 * hh if hh > 0.0 else 1.0) / math.sqrt(it + 1.0)
        for t in range(3):
            g = U[wi, t] - (sa[wi] * h[t] / hh if hh > 0.0 else 0.0)
            a[t] += eta * g / (1.0 + s[wi] * s[wi])
            if not coincident:
                b[t] += eta * g * s[wi] / (1.0 + s[wi] * s[wi])
        if not coincident:
            bl = (b[0] * ell[0] + b[1] * ell[1] + b[2] * ell[2]) / ll
            for t in range(3):
                b[t] -= bl * ell[t]
        m = math.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2] + b[0] * b[0] + b[1] * b[1] + b[2] * b[2])
        for t in range(3):
            a[t] /= m
            b[t] /= m
    return best > tried and _walk_wrench_proved(c, n, mu, ell, ll, coincident, ba, bb, out)


#: Newton steps of `_barrier_wrench` in all (a heuristic's budget, as WALK_STEPS), and the square of
#: its smoothing of |h| (|x| <= 1, so |h_i| is O(1): it moves margins by at most 1e-8)
BARRIER_STEPS = 120
BARRIER_SMOOTH = 1e-16
#: `_barrier_wrench` says "none" where every separator is thinner than this (|x| <= 1): a margin the
#: proof's rounding to 24 bits (6e-8 relative) would not keep
BARRIER_NONE = 1e-7


@njit(cache=True, error_model="numpy")
def _barrier_eval(z, D, A, U, sa, tau, grad, H):
    """F(z) = tau t + sum_i log(g_i(x) - t) + log(1 - |x|^2) at z = (x, t) (x: D values), with
    g_i(x) = y_i . U_i - sa_i |y_i|, y_i = A_i x; its gradient and Hessian into grad, H (D + 1).
    -inf outside the domain."""
    m = D + 1
    for p in range(m):
        grad[p] = 0.0
        for q in range(m):
            H[p, q] = 0.0
    t = z[D]
    xx = 0.0
    for p in range(D):
        xx += z[p] * z[p]
    if not xx < 1.0:
        return -math.inf
    F = tau * t + math.log(1.0 - xx)
    grad[D] += tau
    for p in range(D):
        grad[p] += -2.0 * z[p] / (1.0 - xx)
        H[p, p] += -2.0 / (1.0 - xx)
        for q in range(D):
            H[p, q] += -4.0 * z[p] * z[q] / ((1.0 - xx) * (1.0 - xx))
    y = np.empty(3)
    gy = np.empty(3)
    gx = np.empty(6)
    for i in range(3):
        for r in range(3):
            acc = 0.0
            for p in range(D):
                acc += A[i, r, p] * z[p]
            y[r] = acc
        # |y| smoothed (a convex upper bound: g only shrinks, so g >= t stays a true margin): at y
        # = 0 the plain norm has no derivative and the Newton steps stall there
        ny = math.sqrt(y[0] * y[0] + y[1] * y[1] + y[2] * y[2] + BARRIER_SMOOTH)
        g = y[0] * U[i, 0] + y[1] * U[i, 1] + y[2] * U[i, 2] - sa[i] * ny
        d = g - t
        if not d > 0.0:
            return -math.inf
        F += math.log(d)
        for r in range(3):
            gy[r] = U[i, r] - sa[i] * y[r] / ny
        for p in range(D):
            acc = 0.0
            for r in range(3):
                acc += A[i, r, p] * gy[r]
            gx[p] = acc
        for p in range(D):
            grad[p] += gx[p] / d
        grad[D] += -1.0 / d
        # Hessian of g: -sa (A^T (I - yy^T/|y|^2) A) / |y|
        for p in range(D):
            for q in range(D):
                aa = 0.0
                ay_p = 0.0
                ay_q = 0.0
                for r in range(3):
                    aa += A[i, r, p] * A[i, r, q]
                    ay_p += A[i, r, p] * y[r]
                    ay_q += A[i, r, q] * y[r]
                hg = -sa[i] * (aa - ay_p * ay_q / (ny * ny)) / ny
                H[p, q] += hg / d - gx[p] * gx[q] / (d * d)
            H[p, D] += gx[p] / (d * d)
            H[D, p] += gx[p] / (d * d)
        H[D, D] += -1.0 / (d * d)
    return F


@njit(cache=True, error_model="numpy")
def _neg_solve(H, g, m, out):
    """out = (-H)^-1 g for the negative definite m x m matrix H (Cholesky of -H); False if not."""
    L = np.zeros((6, 6))
    for p in range(m):
        for q in range(p + 1):
            acc = -H[p, q]
            for r in range(q):
                acc -= L[p, r] * L[q, r]
            if p == q:
                if not acc > 0.0:
                    return False
                L[p, p] = math.sqrt(acc)
            else:
                L[p, q] = acc / L[q, q]
    w = np.empty(6)
    for p in range(m):
        acc = g[p]
        for r in range(p):
            acc -= L[p, r] * w[r]
        w[p] = acc / L[p, p]
    for p in range(m - 1, -1, -1):
        acc = w[p]
        for r in range(p + 1, m):
            acc -= L[r, p] * out[r]
        out[p] = acc / L[p, p]
    return True


@njit(cache=True, error_model="numpy")
def _barrier_wrench(c, n, mu, ell, s, coincident, out):
    """A separating wrench for collinear (or coincident) contacts as `_walked_wrench` seeks it, by
    a barrier method: maximise t subject to g_i(x) = h_i . U_i - sin(alpha_i) |h_i| >= t (h_i = a +
    s_i b, b = b1 e1 + b2 e2 across the line; b absent for contacts at one point) and |x| <= 1, x =
    (a, b1, b2): Newton steps on tau t + sum log(g_i - t) + log(1 - |x|^2) for growing tau. Each
    g_i is concave, so the steps converge to the widest margin, however thin, where the walk's
    shrinking steps stall. Each point with a positive, doubled margin is rounded and proved
    (`_walk_wrench_proved`); a float heuristic whose find is proved on its own. 1: proved; 0: the
    centred point bounds every margin below BARRIER_NONE (in floats: no separator the walk could
    prove); -1: neither (the walk may try)."""
    U, sa, ca = _unit_axes(n, mu)
    smax = max(sa[0], sa[1], sa[2])
    D = 3 if coincident else 5
    A = np.zeros((3, 3, 5))
    e1, e2 = np.zeros(3), np.zeros(3)
    ll = ell[0] * ell[0] + ell[1] * ell[1] + ell[2] * ell[2]
    if not coincident:
        _line_frame(ell, e1, e2)
    for i in range(3):
        for r in range(3):
            A[i, r, r] = 1.0
            if not coincident:
                A[i, r, 3] = s[i] * e1[r]
                A[i, r, 4] = s[i] * e2[r]
    z = np.zeros(6)
    for t in range(3):
        z[t] = U[0, t] + U[1, t] + U[2, t]
    nz = math.sqrt(z[0] * z[0] + z[1] * z[1] + z[2] * z[2])
    if not nz > 0.0:
        z[0], nz = 1.0, 1.0
    for t in range(3):
        z[t] *= 0.5 / nz
    gmin = math.inf
    na = math.sqrt(z[0] * z[0] + z[1] * z[1] + z[2] * z[2])  # at x = (a, 0) every y_i is a
    for i in range(3):
        gmin = min(gmin, z[0] * U[i, 0] + z[1] * U[i, 1] + z[2] * U[i, 2] - sa[i] * na)
    z[D] = gmin - 1.0
    m = D + 1
    grad, H = np.empty(6), np.empty((6, 6))
    g2, H2 = np.empty(6), np.empty((6, 6))
    step, zn = np.zeros(6), np.zeros(6)
    ba, bb = np.zeros(3), np.zeros(3)
    tau, tried = 10.0, 0.0
    F = _barrier_eval(z, D, A, U, sa, tau, grad, H)
    for _it in range(BARRIER_STEPS):
        if not _neg_solve(H, grad, m, step):
            return -1
        dec = 0.0
        for p in range(m):
            dec += grad[p] * step[p]
        if dec < 1e-2:  # nearly centred: the widest smoothed margin is below about t + 4 / tau (four
            # barrier terms; twice that for the centring left), and the true one below that plus
            # max sa_i sqrt(BARRIER_SMOOTH) (sqrt(|y|^2 + s) <= |y| + sqrt(s)). x = 0 has margin 0, so
            # "none" means: no separator wider than BARRIER_NONE, which the walk's 24-bit rounding
            # could not keep either
            if z[D] + 8.0 / tau + smax * math.sqrt(BARRIER_SMOOTH) < BARRIER_NONE:
                return 0
            if tau > 1e14:
                break
            tau *= 16.0
            F = _barrier_eval(z, D, A, U, sa, tau, grad, H)
            continue
        a = 1.0
        moved = False
        for _ls in range(60):
            for p in range(m):
                zn[p] = z[p] + a * step[p]
            Fn = _barrier_eval(zn, D, A, U, sa, tau, g2, H2)
            if Fn >= F + 0.25 * a * dec:
                moved = True
                break
            a *= 0.5
        if not moved:
            break
        for p in range(m):
            z[p] = zn[p]
        F = Fn
        for p in range(m):
            grad[p] = g2[p]
            for q in range(m):
                H[p, q] = H2[p, q]
        if z[D] > BARRIER_NONE and z[D] >= 4.0 * tried:  # thinner would not survive the rounding
            tried = z[D]
            if _barrier_proved(c, n, mu, ell, ll, coincident, z, e1, e2, ba, bb, out):
                return 1
    if z[D] > tried and _barrier_proved(c, n, mu, ell, ll, coincident, z, e1, e2, ba, bb, out):
        return 1
    return -1


@njit(cache=True, error_model="numpy")
def _barrier_proved(c, n, mu, ell, ll, coincident, z, e1, e2, ba, bb, out):
    """`_walk_wrench_proved` at the barrier's point z = (a, b1, b2): b = b1 e1 + b2 e2 (e1 = e2 = 0
    and b1 = b2 = 0 for contacts at one point); ba, bb are work space."""
    for t in range(3):
        ba[t] = z[t]
        bb[t] = z[3] * e1[t] + z[4] * e2[t]
    return _walk_wrench_proved(c, n, mu, ell, ll, coincident, ba, bb, out)


@njit(cache=True, error_model="numpy")
def _walk_wrench_proved(c, n, mu, ell, ll, coincident, ba, bb, out):
    """The wrench of `_walked_wrench`'s point (a, b) = (ba, bb), rounded and proved (`_try_wrench`)."""
    wf, wt = np.empty(3), np.zeros(3)
    if coincident:
        for t in range(3):
            wf[t] = -ba[t]
    else:
        _fcross(bb, ell, wt)
        for t in range(3):
            wt[t] /= ll
        m3 = np.empty(3)
        _fcross(wt, c[0], m3)
        for t in range(3):
            wf[t] = -ba[t] - m3[t]
    return _try_wrench(c, n, mu, wf, wt, out)


#: steps of `_walked_wrench` (a heuristic's budget: only rows no other evidence settles take it)
WALK_STEPS = 2000


@njit(cache=True, error_model="numpy")
def _line_forces(c, j, r, g0, g1, g2, lam):
    """The internal forces of contacts on a line with c_j - c_0 = ell, from g (3 floats) and lam:
    F_r = |ell|^2 g, F_j = lam |ell|^2 ell - t g, F_0 = (t - |ell|^2) g - lam |ell|^2 ell, t = (c_r - c_0) . ell,
    in double-double: sum F = 0 and sum (c_i - c_0) x F_i = ell x (F_j + (t / |ell|^2) F_r) = 0
    hold exactly for the exact values the bounds hold (a (9,) array of (h, l, e) triples, out)."""
    e0, e1, e2 = _xdiff(c, j, 0, 0), _xdiff(c, j, 0, 1), _xdiff(c, j, 0, 2)
    ll = _xdot3(e0, e1, e2, e0, e1, e2)
    t = _xdot3(_xdiff(c, r, 0, 0), _xdiff(c, r, 0, 1), _xdiff(c, r, 0, 2), e0, e1, e2)
    G = (_x(g0), _x(g1), _x(g2))
    E = (e0, e1, e2)
    lm = _xmul(_x(lam), ll)
    out = np.empty((9, 3))
    for q in range(3):
        fr = _xmul(ll, G[q])
        fj = _xsub(_xmul(lm, E[q]), _xmul(t, G[q]))
        f0 = _xsub(_xmul(_xsub(t, ll), G[q]), _xmul(lm, E[q]))
        out[r * 3 + q, 0], out[r * 3 + q, 1], out[r * 3 + q, 2] = fr
        out[j * 3 + q, 0], out[j * 3 + q, 1], out[j * 3 + q, 2] = fj
        out[q, 0], out[q, 1], out[q, 2] = f0
    return out


@njit(cache=True, error_model="numpy")
def _walked_forces(c, n, mu, j, r, s_r):
    """Equilibrium forces for contacts on a line by a perceptron walk over (g, lam) of `_line_forces`
    (scaled by 1 / |ell|^2: F_r = g, F_j = lam ell - s_r g, F_0 = (s_r - 1) g - lam ell), towards the
    cone axis of the contact whose margin F_i . n_i / |F_i| - cos(alpha_i) is the least; the point of
    largest least margin is checked in double-double (`_xin_cone`): True where every force is certainly
    in its cone. A float heuristic whose find is proved on its own."""
    ell = np.empty(3)
    for t in range(3):
        ell[t] = c[j, t] - c[0, t]
    U, sa, ca = _unit_axes(n, mu)
    x = np.zeros(4)
    for t in range(3):
        x[t] = U[r, t]
    bx = x.copy()
    F = np.empty((3, 3))
    best = -math.inf
    # F_i = A_i x with A_r = [I | 0], A_j = [-s_r I | ell], A_0 = [(s_r - 1) I | -ell]
    kg = np.empty(3)
    kl = np.empty(3)
    kg[r], kl[r] = 1.0, 0.0
    kg[j], kl[j] = -s_r, 1.0
    kg[0], kl[0] = s_r - 1.0, -1.0
    ee = ell[0] * ell[0] + ell[1] * ell[1] + ell[2] * ell[2]
    for it in range(WALK_STEPS):
        worst, wi = math.inf, 0
        for i in range(3):
            for t in range(3):
                F[i, t] = kg[i] * x[t] + kl[i] * x[3] * ell[t]
            ff = math.sqrt(F[i, 0] * F[i, 0] + F[i, 1] * F[i, 1] + F[i, 2] * F[i, 2])
            m = (F[i, 0] * U[i, 0] + F[i, 1] * U[i, 1] + F[i, 2] * U[i, 2]) / ff - ca[i] if ff > 0.0 else -1.0
            if m < worst:
                worst, wi = m, i
        if worst > best:
            best = worst
            bx[:] = x
        ff = math.sqrt(F[wi, 0] * F[wi, 0] + F[wi, 1] * F[wi, 1] + F[wi, 2] * F[wi, 2])
        eta = (0.5 * ff if ff > 0.0 else 1.0) / math.sqrt(it + 1.0)
        norm2 = kg[wi] * kg[wi] + kl[wi] * kl[wi] * ee
        if not norm2 > 0.0:
            break
        gl = 0.0
        for t in range(3):
            gt = U[wi, t] - (ca[wi] * F[wi, t] / ff if ff > 0.0 else 0.0)
            x[t] += eta * kg[wi] * gt / norm2
            gl += gt * ell[t]
        x[3] += eta * kl[wi] * gl / norm2
        m = math.sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2] + x[3] * x[3] * ee)
        for t in range(4):
            x[t] /= m
    if not best > 0.0:
        return False
    return _line_forces_proved(c, n, mu, j, r, bx[0], bx[1], bx[2], bx[3])


@njit(cache=True, error_model="numpy")
def _line_forces_proved(c, n, mu, j, r, g0, g1, g2, lam):
    """The forces of `_line_forces` from (g, lam) rounded (`_fround`): True where each is certainly
    in its closed cone (`_xin_cone`) and one is certainly nonzero."""
    Fx = _line_forces(c, j, r, _fround(g0), _fround(g1), _fround(g2), _fround(lam))
    nonzero = False
    for i in range(3):
        f0 = (Fx[3 * i, 0], Fx[3 * i, 1], Fx[3 * i, 2])
        f1 = (Fx[3 * i + 1, 0], Fx[3 * i + 1, 1], Fx[3 * i + 1, 2])
        f2 = (Fx[3 * i + 2, 0], Fx[3 * i + 2, 1], Fx[3 * i + 2, 2])
        if _xin_cone(f0, f1, f2, n, mu, i) != 1:
            return False
        for f in (f0, f1, f2):
            sf = _xsign(f)
            nonzero = nonzero or sf == 1 or sf == -1
    return nonzero


#: planes through the contact line sampled by `_plane_forces`, and its refinement steps around the best
PLANE_SAMPLES = 96
PLANE_REFINE = 40


@njit(cache=True, error_model="numpy")
def _plane_interval(A, B, ca, gam):
    """{x : x l + gam u in K} for unit l, u orthogonal, K the cone of unit axis U (A = U . l,
    B = U . u) and cosine ca: (lo, hi, miss). Ends are +-inf where a cone edge lies along l or -l;
    miss > 0 (an angle) where the set is empty: how far the cone's section of the plane misses the
    half-plane of the forces with that part gam across l (0 where it meets it)."""
    if gam == 0.0:
        lo = -math.inf if -A >= ca else 0.0
        hi = math.inf if A >= ca else 0.0
        return lo, hi, 0.0
    g = abs(gam)
    Bs = B if gam > 0.0 else -B  # mirrored across l: the force's u part is then +|gam|
    rho = math.sqrt(A * A + Bs * Bs)
    off = 0.0  # the angle by which the cone misses the plane
    if rho >= ca and rho > 0.0:
        beta = math.acos(min(1.0, ca / rho))
    else:
        beta = 0.0
        off = math.acos(min(1.0, rho)) - math.acos(min(1.0, ca))
    phi0 = math.atan2(Bs, A) if rho > 0.0 else 0.5 * math.pi
    miss = math.inf
    for shift in (0.0, 2.0 * math.pi, -2.0 * math.pi):
        pa = phi0 + shift - beta
        pb = phi0 + shift + beta
        if off == 0.0 and max(pa, 0.0) < min(pb, math.pi):
            pa, pb = max(pa, 0.0), min(pb, math.pi)
            hi = math.inf if pa <= 0.0 else g * math.cos(pa) / math.sin(pa)
            lo = -math.inf if pb >= math.pi else g * math.cos(pb) / math.sin(pb)
            return lo, hi, 0.0
        miss = min(miss, max(pa - math.pi, -pb, 0.0))
    return 0.0, 0.0, off + miss + 1e-300


@njit(cache=True, error_model="numpy")
def _plane_try(th, W, ca, gam, x):
    """Forces x_i l + gam_i u(th), u(th) = cos(th) e1 + sin(th) e2, with sum x_i = 0, each x_i the
    same fraction of its interval (`_plane_interval`; x: (6,), out); W[i] = (U_i . l, U_i . e1,
    U_i . e2). Returns a merit: the forces' least margin f . U_i / |f| - cos(alpha_i) (>= 0) where the
    plane holds such forces, else how far it is from holding them (in (-1, 0): the sums of the ends
    miss 0; below -2: an interval is empty), which guides the search to a thin window of planes."""
    ct, st = math.cos(th), math.sin(th)
    lo0, hi0, m0 = _plane_interval(W[0, 0], ct * W[0, 1] + st * W[0, 2], ca[0], gam[0])
    lo1, hi1, m1 = _plane_interval(W[1, 0], ct * W[1, 1] + st * W[1, 2], ca[1], gam[1])
    lo2, hi2, m2 = _plane_interval(W[2, 0], ct * W[2, 1] + st * W[2, 2], ca[2], gam[2])
    if m0 > 0.0 or m1 > 0.0 or m2 > 0.0:
        return -2.0 - (m0 + m1 + m2)
    scale = 1.0 + abs(gam[0]) + abs(gam[1]) + abs(gam[2])
    for v in (lo0, hi0, lo1, hi1, lo2, hi2):
        if math.isfinite(v):
            scale += abs(v)
    lo = (lo0, lo1, lo2)
    hi = (hi0, hi1, hi2)
    slo = wid = 0.0
    for i in range(3):  # an unbounded end: any point far along it will do
        a, b = lo[i], hi[i]
        if not math.isfinite(a):
            a = (b if math.isfinite(b) else 0.0) - 4.0 * scale
        if not math.isfinite(b):
            b = a + 8.0 * scale
        x[i] = a
        slo += a
        wid += b - a
        x[3 + i] = b - a
    if not wid > 0.0:
        return -1.0
    f = -slo / wid
    if not (f >= 0.0 and f <= 1.0):
        ex = -f if f < 0.0 else f - 1.0
        return -ex / (1.0 + ex) if ex == ex else -1.0
    worst = math.inf
    for i in range(3):
        x[i] = x[i] + f * x[3 + i]
        # the force in the frame (l, u): |f|^2 = x^2 + gam^2, f . U = x W0 + gam (U . u)
        ff = math.sqrt(x[i] * x[i] + gam[i] * gam[i])
        if ff > 0.0:
            fu = x[i] * W[i, 0] + gam[i] * (ct * W[i, 1] + st * W[i, 2])
            worst = min(worst, fu / ff - ca[i])
    return max(worst, 0.0)


@njit(cache=True, error_model="numpy")
def _plane_forces(c, n, mu, j, r, s_r):
    """Equilibrium forces for contacts on a line, from the planes through it: every internal force
    with a part off the line lies in one plane through the line, its parts across the line in the
    ratios gam_i = s_(i+1) - s_(i+2) (s_i the contacts' places on the line), so one angle th and the
    forces' parts along the line (`_plane_try`) remain. Samples th, refines around the best, and
    proves the forces it finds as `_walked_forces` does (rounded (g, lam) into `_line_forces`,
    `_xin_cone`). A float heuristic whose find is proved on its own: (proved, best margin)."""
    ell = np.empty(3)
    for t in range(3):
        ell[t] = c[j, t] - c[0, t]
    ee = ell[0] * ell[0] + ell[1] * ell[1] + ell[2] * ell[2]
    if not (ee > 0.0 and ee < math.inf):
        return False, -math.inf
    U, sa, ca = _unit_axes(n, mu)
    e1, e2 = np.empty(3), np.empty(3)
    lh = _line_frame(ell, e1, e2)
    sp = np.zeros(3)
    sp[j], sp[r] = 1.0, s_r
    gam = np.empty(3)
    for i in range(3):
        gam[i] = sp[(i + 1) % 3] - sp[(i + 2) % 3]
    W = np.empty((3, 3))
    for i in range(3):
        W[i, 0] = U[i, 0] * lh[0] + U[i, 1] * lh[1] + U[i, 2] * lh[2]
        W[i, 1] = U[i, 0] * e1[0] + U[i, 1] * e1[1] + U[i, 2] * e1[2]
        W[i, 2] = U[i, 0] * e2[0] + U[i, 1] * e2[1] + U[i, 2] * e2[2]
    x = np.empty(6)
    best, bth = -math.inf, 0.0
    step = 2.0 * math.pi / PLANE_SAMPLES
    for q in range(PLANE_SAMPLES):
        m = _plane_try(q * step, W, ca, gam, x)
        if m > best:
            best, bth = m, q * step
    lo_t, hi_t = bth - step, bth + step  # golden-section search of the margin around the best sample
    gr = 0.6180339887498949
    a1, a2 = hi_t - gr * (hi_t - lo_t), lo_t + gr * (hi_t - lo_t)
    m1, m2 = _plane_try(a1, W, ca, gam, x), _plane_try(a2, W, ca, gam, x)
    for _it in range(PLANE_REFINE):
        if m1 >= m2:
            hi_t, a2, m2 = a2, a1, m1
            a1 = hi_t - gr * (hi_t - lo_t)
            m1 = _plane_try(a1, W, ca, gam, x)
        else:
            lo_t, a1, m1 = a1, a2, m2
            a2 = lo_t + gr * (hi_t - lo_t)
            m2 = _plane_try(a2, W, ca, gam, x)
    if m1 > best:
        best, bth = m1, a1
    if m2 > best:
        best, bth = m2, a2
    if not best > 0.0:
        return False, best
    _plane_try(bth, W, ca, gam, x)
    u = np.empty(3)
    for t in range(3):
        u[t] = math.cos(bth) * e1[t] + math.sin(bth) * e2[t]
    # (g, lam) of `_line_forces` (which scales every force by |ell|^2): g = F_r, lam from F_j, or from
    # F_0 when c_r = c_j (gam_0 = 0, s_r = 1 exactly), so that a zero F_0 stays exactly zero
    g = np.empty(3)
    lam = 0.0
    for t in range(3):
        g[t] = (x[r] * lh[t] + gam[r] * u[t]) / ee
    for t in range(3):
        if gam[0] == 0.0:
            lam += ((s_r - 1.0) * g[t] * ee - x[0] * lh[t]) * ell[t]
        else:
            lam += (x[j] * lh[t] + gam[j] * u[t] + s_r * g[t] * ee) * ell[t]
    lam /= ee * ee
    return _line_forces_proved(c, n, mu, j, r, g[0], g[1], g[2], lam), best


@njit(cache=True, error_model="numpy")
def _walked_point_forces(n, mu):
    """`_walked_forces` for three contacts at one point: F_0 = g, F_1 = h, F_2 = -(g + h) (every
    such triple is an internal force), the best point checked in double-double."""
    U, sa, ca = _unit_axes(n, mu)
    x, bx = np.zeros(6), np.zeros(6)
    for t in range(3):
        x[t], x[3 + t] = U[0, t], U[1, t]
    F = np.empty((3, 3))
    best = -math.inf
    for it in range(WALK_STEPS):
        worst, wi = math.inf, 0
        for i in range(3):
            for t in range(3):
                F[i, t] = x[t] if i == 0 else (x[3 + t] if i == 1 else -(x[t] + x[3 + t]))
            ff = math.sqrt(F[i, 0] * F[i, 0] + F[i, 1] * F[i, 1] + F[i, 2] * F[i, 2])
            m = (F[i, 0] * U[i, 0] + F[i, 1] * U[i, 1] + F[i, 2] * U[i, 2]) / ff - ca[i] if ff > 0.0 else -1.0
            if m < worst:
                worst, wi = m, i
        if worst > best:
            best = worst
            bx[:] = x
        ff = math.sqrt(F[wi, 0] * F[wi, 0] + F[wi, 1] * F[wi, 1] + F[wi, 2] * F[wi, 2])
        eta = (0.5 * ff if ff > 0.0 else 1.0) / math.sqrt(it + 1.0)
        for t in range(3):
            gt = U[wi, t] - (ca[wi] * F[wi, t] / ff if ff > 0.0 else 0.0)
            if wi == 0:
                x[t] += eta * gt
            elif wi == 1:
                x[3 + t] += eta * gt
            else:
                x[t] -= 0.5 * eta * gt
                x[3 + t] -= 0.5 * eta * gt
        m = 0.0
        for t in range(6):
            m += x[t] * x[t]
        m = math.sqrt(m)
        for t in range(6):
            x[t] /= m
    if not best > 0.0:
        return False
    g = (_x(_fround(bx[0])), _x(_fround(bx[1])), _x(_fround(bx[2])))
    h = (_x(_fround(bx[3])), _x(_fround(bx[4])), _x(_fround(bx[5])))
    k = (_xneg(_xadd(g[0], h[0])), _xneg(_xadd(g[1], h[1])), _xneg(_xadd(g[2], h[2])))
    nonzero = False
    for i in range(3):
        f = g if i == 0 else (h if i == 1 else k)
        if _xin_cone(f[0], f[1], f[2], n, mu, i) != 1:
            return False
        for q in range(3):
            sf = _xsign(f[q])
            nonzero = nonzero or sf == 1 or sf == -1
    return nonzero


@njit(cache=True, error_model="numpy")
def _touches(n, mu, i, si, k, sk):
    """Do the cones of axes a = si n_i and b = sk n_k touch along one ray, the angle between
    the axes equal to the sum of the half-angles? cos(alpha_a + alpha_b) = (1 - mu_a mu_b) /
    sqrt((1 + mu_a^2)(1 + mu_b^2)), so exactly where (a . b)^2 (1 + mu_a^2)(1 + mu_b^2) =
    (1 - mu_a mu_b)^2 |a|^2 |b|^2 and a . b has the sign of 1 - mu_a mu_b (cos is one-to-one on
    [0, pi]): a polynomial identity, decided only where double-double holds it exactly."""
    a0, a1, a2 = _x(si * n[i, 0]), _x(si * n[i, 1]), _x(si * n[i, 2])
    b0, b1, b2 = _x(sk * n[k, 0]), _x(sk * n[k, 1]), _x(sk * n[k, 2])
    ab = _xdot3(a0, a1, a2, b0, b1, b2)
    wa = _xadd(_x(1.0), _xmul(_x(mu[i]), _x(mu[i])))
    wb = _xadd(_x(1.0), _xmul(_x(mu[k]), _x(mu[k])))
    cm = _xsub(_x(1.0), _xmul(_x(mu[i]), _x(mu[k])))
    lhs = _xmul(_xmul(ab, ab), _xmul(wa, wb))
    rhs = _xmul(_xmul(cm, cm), _xmul(_xdot3(a0, a1, a2, a0, a1, a2), _xdot3(b0, b1, b2, b0, b1, b2)))
    if _xsign(_xsub(lhs, rhs)) != 0:
        return False
    s1, s2 = _xsign(ab), _xsign(cm)
    return s1 != UNDECIDED and s1 == s2


@njit(cache=True, error_model="numpy")
def _touching_system(n, mu, gam, i, k):
    """The parallel force system f_j = gamma_j d along the ray d = mu_k r1 a + mu_i r2 b where the
    cones of a = s_i n_i and b = s_k n_k touch (`collinear._touching`: r1 = sqrt((1 + mu_i^2)|b|^2),
    r2 = sqrt((1 + mu_k^2)|a|^2)): is every gamma_j d in its cone, certainly? d lies on both
    boundaries when the cones touch (`_touches`), which no approximation of d can see."""
    si, sk = float(gam[i]), float(gam[k])
    a0, a1, a2 = _x(si * n[i, 0]), _x(si * n[i, 1]), _x(si * n[i, 2])
    b0, b1, b2 = _x(sk * n[k, 0]), _x(sk * n[k, 1]), _x(sk * n[k, 2])
    r1 = _xsqrt(_xmul(_xadd(_x(1.0), _xmul(_x(mu[i]), _x(mu[i]))), _xdot3(b0, b1, b2, b0, b1, b2)))
    r2 = _xsqrt(_xmul(_xadd(_x(1.0), _xmul(_x(mu[k]), _x(mu[k]))), _xdot3(a0, a1, a2, a0, a1, a2)))
    p, q = _xmul(_x(mu[k]), r1), _xmul(_x(mu[i]), r2)
    d0 = _xadd(_xmul(p, a0), _xmul(q, b0))
    d1 = _xadd(_xmul(p, a1), _xmul(q, b1))
    d2 = _xadd(_xmul(p, a2), _xmul(q, b2))
    nz = False
    for t in range(3):
        st = _xsign(d0 if t == 0 else (d1 if t == 1 else d2))
        nz = nz or st == 1 or st == -1
    if not nz:
        return False
    touch = -1  # not yet known
    for jj in range(3):
        if gam[jj] == 0:
            continue
        sg = _x(float(gam[jj]))
        got = _xin_cone(_xmul(sg, d0), _xmul(sg, d1), _xmul(sg, d2), n, mu, jj)
        if got == -1 and (jj == i or jj == k):
            if touch == -1:
                touch = 1 if _touches(n, mu, i, si, k, sk) else 0
            got = touch
        if got != 1:
            return False
    return True


@njit(cache=True, error_model="numpy")
def _dd_collinear(c, n, mu):
    """Collinear (or coincident) contacts, never force closure (`closure.core.collinear`): EQUILIBRIUM
    from the exact evidence of its first two steps where double-double decides it (forces along the
    line; parallel force systems along a cone axis; two fingers at one point pressing along an
    axis), NO_EQUILIBRIUM from a proved strictly separating wrench (the pure forces of
    `_pure_wrench`, then `_walked_wrench`). (code, good)."""
    coincident = True
    j = 0
    for q in (1, 2):
        if c[q, 0] != c[0, 0] or c[q, 1] != c[0, 1] or c[q, 2] != c[0, 2]:
            coincident = False
            if j == 0:
                j = q
    gam = np.zeros(3, dtype=np.int64)  # signs of gamma_i (parallel force systems)
    if not coincident:
        l0, l1, l2 = _xdiff(c, j, 0, 0), _xdiff(c, j, 0, 1), _xdiff(c, j, 0, 2)
        for i in range(3):
            p = _xin_cone(l0, l1, l2, n, mu, i)
            if p != 1:
                continue
            for k in range(3):
                if k != i and _xin_cone(_xneg(l0), _xneg(l1), _xneg(l2), n, mu, k) == 1:
                    return EQ, True
        tt = np.zeros((3, 3))
        for i in range(3):
            tt[i, 0], tt[i, 1], tt[i, 2] = _xdot3(_xdiff(c, i, 0, 0), _xdiff(c, i, 0, 1), _xdiff(c, i, 0, 2),
                                                 l0, l1, l2)
        known = True
        for i in range(3):
            a, b = (i + 1) % 3, (i + 2) % 3
            g = _xsign(_xsub((tt[a, 0], tt[a, 1], tt[a, 2]), (tt[b, 0], tt[b, 1], tt[b, 2])))
            if g == UNDECIDED:
                known = False
            gam[i] = g
    else:
        known = True
    if known:
        for i in range(3):
            for k in range(i + 1, 3):
                if coincident:
                    for t in range(3):
                        gam[t] = 1 if t == i else (-1 if t == k else 0)
                elif gam[i] == 0 or gam[k] == 0:
                    continue
                for h in range(2):
                    q = i if h == 0 else k
                    sq = gam[q]
                    all_in = True
                    for jj in range(3):
                        if gam[jj] == 0:
                            continue
                        sgn = float(gam[jj] * sq)
                        if _xin_cone(_x(sgn * n[q, 0]), _x(sgn * n[q, 1]), _x(sgn * n[q, 2]), n, mu, jj) != 1:
                            all_in = False
                            break
                    if all_in:
                        return EQ, True
                if _touching_system(n, mu, gam, i, k):
                    return EQ, True
    if not coincident:
        r = 3 - j if j == 1 else 1  # the third contact (j = 2: c_1 = c_0)
        ell = np.empty(3)
        for t in range(3):
            ell[t] = c[j, t] - c[0, t]
        ee = ell[0] * ell[0] + ell[1] * ell[1] + ell[2] * ell[2]
        s_r = ((c[r, 0] - c[0, 0]) * ell[0] + (c[r, 1] - c[0, 1]) * ell[1] + (c[r, 2] - c[0, 2]) * ell[2]) / ee
        if ee > 0.0 and math.isfinite(s_r):
            proved, best = _plane_forces(c, n, mu, j, r, s_r)
            # the walk only where some plane holds forces the search could not prove: where none
            # does (best <= 0) the walk finds none either (measured: 0 of 2,797 such rows)
            if proved or (best > 0.0 and _walked_forces(c, n, mu, j, r, s_r)):
                return EQ, True
    elif _walked_point_forces(n, mu):
        return EQ, True
    out = np.zeros(6)
    if _pure_wrench(c, n, mu, out) != 0:
        return NO, True
    if coincident:
        got = _barrier_wrench(c, n, mu, np.ones(3), np.zeros(3), True, out)
        if got == 1 or (got == -1 and _walked_wrench(c, n, mu, np.ones(3), np.zeros(3), True, out)):
            return NO, True
        return NO, False
    ell, s = np.empty(3), np.zeros(3)
    for t in range(3):
        ell[t] = c[j, t] - c[0, t]
    ll = ell[0] * ell[0] + ell[1] * ell[1] + ell[2] * ell[2]
    if not (ll > 0.0 and ll < math.inf):
        return NO, False
    for i in range(3):
        s[i] = ((c[i, 0] - c[0, 0]) * ell[0] + (c[i, 1] - c[0, 1]) * ell[1] + (c[i, 2] - c[0, 2]) * ell[2]) / ll
    got = _barrier_wrench(c, n, mu, ell, s, False, out)
    if got == 1 or (got == -1 and _walked_wrench(c, n, mu, ell, s, False, out)):
        return NO, True
    return NO, False
