"""check_batch's compiled kernels for k != 3 contacts (closure/batch/many.py): planar grasps of any
k (`kernel_planar`) and 3-D pairs (`kernel_pair`, many.py's `pair_kernel` one row at a time).

docs/design.md, section "The decision procedure", "2-D, k contacts". The decision of
`closure.core.planar_many` and of many.py's numpy `planar_kernel`, one row per loop iteration:
the primitive wrenches ``w_j = (e_j, c_i x e_j)`` with running absolute error bounds (`_mul`,
`_add`, `_sub`: the conventions of `closure.batch.numba_kernel`, ``e += 2^-52 |v|`` per operation,
products also ``|a| e_b + |b| e_a + e_a e_b + eta``), every candidate ``X = w_a x w_b`` (a < b)
with its bound, and the signs ``X . w_j`` with the bound of `roundoff.DOT3_REL`: first one bound
per candidate from the row's largest wrench entries and bounds (it serves most signs), then,
where that one is unsure, the bound of the sign's own wrench. A frictionless contact's ray is
written once: planar_kernel's two equal edges under its dedup rule (the second edge's candidates
dropped, its sign column the first's) are exactly this one wrench. Without the rule the
candidate of the two equal edges is an exact zero and its repeated column a zero the bound cannot
see, so no such row would be decided here.

A sign is taken only where ``|v| > bound``, never a zero: the only zeros are the structural
``X . w_a = X . w_b = 0``. A candidate stops at its first certain signs of both kinds (neither
orientation passes, whatever its other signs, and it makes the rank 3); a row stops once its
passing candidates make every wrench strict (NO_EQUILIBRIUM: candidates not yet seen can only add
strict signs). A candidate left with an unsure sign and no signs of both kinds might pass: its row
is decided only by that rule, else left to the exact path, as is a row without a candidate with a
certain nonzero sign (rank below 3). So every code is planar_kernel's and planar_many's; which
rows each kernel leaves to the exact path differs (their bounds and stopping rules differ).

Self-contained on purpose: numba keys its on-disk cache by the file that defines each compiled
function, so nothing compiled in numba_kernel is called from here (`_mul` ... `_rescaled` are
copies); the constants come from `closure.exact.roundoff`, and `compiled_constants` guards the
cache against stale ones (`closure.batch.driver._refresh_stale_cache`). Serial and nogil: the
driver spreads a chunk's rows over threads (`driver._on_threads`). Compile time: one argument type
(float64, C-contiguous, writable: `driver._chunk`), no IR inlining, no literal arguments.
"""

from __future__ import annotations

import math

import numpy as np
from numba import config, njit

if config.DISABLE_JIT:  # NUMBA_DISABLE_JIT: no compiled kernel; the loader treats this as numba absent
    raise ImportError("numba's JIT is disabled (NUMBA_DISABLE_JIT=1)")

# numba freezes these module globals as compile-time constants (`closure.exact.roundoff` holds
# their derivations); SAFETY is the batch kernels' factor
from closure.exact.roundoff import BATCH_SAFETY as SAFETY
from closure.exact.roundoff import DOT3_ETA, DOT3_REL, ETA, U2

#: the constants above as Python holds them now (compared with `compiled_constants`)
CONSTANTS = (SAFETY, DOT3_ETA, DOT3_REL, ETA, U2)


@njit(cache=True)
def compiled_constants():
    """The constants as this module's compiled code holds them (see `numba_kernel.compiled_constants`:
    numba's cache is keyed by this file's source, not by `closure.exact.roundoff`)."""
    return (SAFETY, DOT3_ETA, DOT3_REL, ETA, U2)


FC, EQ, NO, INVALID = 2, 1, 0, -2


@njit(cache=True)
def _mul(a, ae, b, be):
    v = a * b
    return v, abs(a) * be + abs(b) * ae + ae * be + U2 * abs(v) + ETA


@njit(cache=True)
def _add(a, ae, b, be):
    v = a + b
    return v, ae + be + U2 * abs(v)


@njit(cache=True)
def _sub(a, ae, b, be):
    v = a - b
    return v, ae + be + U2 * abs(v)


@njit(cache=True)
def _invalid(c, n, mu):
    """Non-finite values, a zero normal, or a negative friction coefficient (any k)."""
    for i in range(c.shape[0]):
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
#: [2^-SCALE_AT, 2^SCALE_AT] are rescaled by a power of two first (as in numba_kernel)
SCALE_AT = 2.0 ** 100


@njit(cache=True)
def _rescaled(A, out, per_contact):
    """Copy A (k, d) into out, scaled by powers of two to magnitudes near 1 (one factor, or one per
    contact) where an entry is far from 1 and the scaling is exact; True if it scaled. Verdicts do
    not change under positive scaling of the points or of each normal; exactness is checked by
    scaling back, so a group whose entries would leave the normal range is copied as given."""
    k = A.shape[0]
    need = False
    for i in range(k):
        for t in range(A.shape[1]):
            a = abs(A[i, t])
            out[i, t] = A[i, t]
            if a > SCALE_AT or (a < 1.0 / SCALE_AT and a != 0.0):
                need = True
    if not need:
        return False
    scaled = False
    for g in range(k if per_contact else 1):
        lo, hi = (g, g + 1) if per_contact else (0, k)
        m = 0.0
        for i in range(lo, hi):
            for t in range(A.shape[1]):
                m = max(m, abs(A[i, t]))
        if not (m > 0.0 and m < math.inf):
            continue
        e = math.frexp(m)[1]
        # ldexp, not a product with 2.0**-e: for subnormal rows 2^-e is no float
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


@njit(cache=True)
def _rescaled_row(c, n, cs, ns):
    """`_rescaled` of a row's points (one factor) into cs and of its normals (one per contact) into
    ns; True if either scaled. The flag is a loop value, not a literal (a literal argument would be
    a specialisation of its own, compiled separately)."""
    scaled = False
    for which in range(2):
        scaled |= _rescaled(c, cs, which == 1) if which == 0 else _rescaled(n, ns, which == 1)
    return scaled


@njit(cache=True)
def _wrenches(c, n, mu, W, We):
    """The row's primitive wrenches into W (m, 3), their absolute error bounds into We; returns m.
    Contact i gives its edges ``n + mu perp(n)``, ``n - mu perp(n)``, or its ray n once where mu = 0
    (exact: no bound)."""
    m = 0
    for i in range(c.shape[0]):
        cx, cy, nx, ny, u = c[i, 0], c[i, 1], n[i, 0], n[i, 1], mu[i]
        for h in range(2):
            if u == 0.0:
                if h == 1:
                    break
                ex, exe, ey, eye = nx, 0.0, ny, 0.0
            else:
                s = u if h == 0 else -u
                p, pe = _mul(s, 0.0, ny, 0.0)
                ex, exe = _sub(nx, 0.0, p, pe)
                q, qe = _mul(s, 0.0, nx, 0.0)
                ey, eye = _add(ny, 0.0, q, qe)
            p, pe = _mul(cx, 0.0, ey, eye)
            q, qe = _mul(cy, 0.0, ex, exe)
            t, te = _sub(p, pe, q, qe)
            W[m, 0], W[m, 1], W[m, 2] = ex, ey, t
            We[m, 0], We[m, 1], We[m, 2] = exe, eye, te
            m += 1
    return m


@njit(cache=True)
def _row(W, We, A, B, m, sg, strict):
    """(code, ok) of one row's m wrenches (module docstring). A, B (m, 3), sg, strict (m,): scratch.

    The bound of ``v = (X0 w0 + X1 w1) + X2 w2`` (`roundoff.DOT3_REL`) is
    ``sum_t |X_t| A_t + Xe_t B_t + DOT3_ETA`` with ``A = We + DOT3_REL |W|`` and ``B = |W| + We``
    of the wrench w; the candidate's bound takes the row's largest A_t and B_t instead."""
    ma0 = ma1 = ma2 = mb0 = mb1 = mb2 = 0.0
    for j in range(m):
        for t in range(3):
            A[j, t] = We[j, t] + DOT3_REL * abs(W[j, t])
            B[j, t] = abs(W[j, t]) + We[j, t]
        ma0, ma1, ma2 = max(ma0, A[j, 0]), max(ma1, A[j, 1]), max(ma2, A[j, 2])
        mb0, mb1, mb2 = max(mb0, B[j, 0]), max(mb1, B[j, 1]), max(mb2, B[j, 2])
        strict[j] = False
    nstrict = 0
    passing = unsure = live = False
    for a in range(m):
        xa, ya, ta = W[a, 0], W[a, 1], W[a, 2]
        xae, yae, tae = We[a, 0], We[a, 1], We[a, 2]
        for b in range(a + 1, m):
            xb, yb, tb = W[b, 0], W[b, 1], W[b, 2]
            xbe, ybe, tbe = We[b, 0], We[b, 1], We[b, 2]
            p, pe = _mul(ya, yae, tb, tbe)
            q, qe = _mul(ta, tae, yb, ybe)
            X0, X0e = _sub(p, pe, q, qe)
            p, pe = _mul(ta, tae, xb, xbe)
            q, qe = _mul(xa, xae, tb, tbe)
            X1, X1e = _sub(p, pe, q, qe)
            p, pe = _mul(xa, xae, yb, ybe)
            q, qe = _mul(ya, yae, xb, xbe)
            X2, X2e = _sub(p, pe, q, qe)
            a0, a1, a2 = abs(X0), abs(X1), abs(X2)
            bound = (((a0 * ma0 + a1 * ma1) + a2 * ma2) + ((X0e * mb0 + X1e * mb1) + X2e * mb2) + DOT3_ETA) * SAFETY
            npos = nneg = nund = 0
            for j in range(m):
                if j == a or j == b:
                    sg[j] = 0  # det(w_a, w_b, w_a) and det(w_a, w_b, w_b): zero by construction
                    continue
                v = (X0 * W[j, 0] + X1 * W[j, 1]) + X2 * W[j, 2]
                sure = abs(v) > bound
                if not sure:  # the wrench's own bound (NaN anywhere: unsure)
                    e = (((a0 * A[j, 0] + a1 * A[j, 1]) + a2 * A[j, 2])
                         + ((X0e * B[j, 0] + X1e * B[j, 1]) + X2e * B[j, 2]) + DOT3_ETA) * SAFETY
                    sure = abs(v) > e
                if not (sure and math.isfinite(v)):
                    nund += 1
                    sg[j] = 0
                    continue
                if v > 0:
                    npos += 1
                    sg[j] = 1
                else:
                    nneg += 1
                    sg[j] = -1
                if npos > 0 and nneg > 0:
                    break  # fails both orientations whatever the other signs are
            if npos > 0 or nneg > 0:
                live = True  # a certain nonzero sign: the wrenches have rank 3
            if (npos > 0 and nneg > 0) or (npos + nneg == 0 and nund == 0):
                continue  # fails, or no candidate (w_a, w_b parallel, or m = 2)
            if nund > 0:
                unsure = True  # might pass
                continue
            passing = True
            want = -1 if nneg > 0 else 1  # X passes (every sign <= 0): strict where < 0; -X: where > 0
            for j in range(m):
                if sg[j] == want and not strict[j]:
                    strict[j] = True
                    nstrict += 1
            if nstrict == m:
                return NO, True  # every wrench strict on a passing candidate: the rest cannot undo it
    if unsure or not live:
        return NO, False
    return (EQ, True) if passing else (FC, True)


@njit(cache=True, nogil=True)
def kernel_planar(P, N, M, codes, ok, bad):
    """Decide planar rows P, N (n, k, 2), M (n, k) in place: codes[r], ok[r] (False: leave row r to
    the exact path), bad[r] (an invalid row). Serial, without the GIL (`driver._on_threads`)."""
    n, k = P.shape[0], P.shape[1]
    W, We = np.empty((2 * k, 3)), np.empty((2 * k, 3))
    A, B = np.empty((2 * k, 3)), np.empty((2 * k, 3))
    sg, strict = np.empty(2 * k, dtype=np.int64), np.empty(2 * k, dtype=np.bool_)
    cs, ns = np.empty((k, 2)), np.empty((k, 2))
    for r in range(n):
        bad[r] = _invalid(P[r], N[r], M[r])
        if bad[r]:
            codes[r], ok[r] = INVALID, False
            continue
        c, nk = P[r], N[r]
        if _rescaled_row(P[r], N[r], cs, ns):  # huge or tiny: exactly rescaled
            c, nk = cs, ns
        m = _wrenches(c, nk, M[r], W, We)
        codes[r], ok[r] = _row(W, We, A, B, m, sg, strict)


# ---- 3-D pairs: many.py's `pair_kernel`, compiled -------------------------------------------------

UNSURE = 2


@njit(cache=True)
def _sign(v, e):
    """-1 or 1 where |v| > e * SAFETY (a zero is never certain here), else UNSURE."""
    if not (math.isfinite(v) and math.isfinite(e)):
        return UNSURE
    if abs(v) > e * SAFETY:
        return 1 if v > 0 else -1
    return UNSURE


@njit(cache=True)
def _side(d, de, dd, dde, n, mu):
    """Where d = c_1 - c_0 lies against the cone of normal n (3,) and friction mu: 1 (d in K),
    -1 (-d in K), 0 (neither: d outside the double cone), or UNSURE. The double cone is
    ``q = |n|^2 |d|^2 - (1+mu^2)(d . n)^2 <= 0``; where q < 0, d . n != 0 picks the side (d != 0)."""
    p, pe = _mul(d[0], de[0], n[0], 0.0)
    t, te = _mul(d[1], de[1], n[1], 0.0)
    fn, fne = _add(p, pe, t, te)
    t, te = _mul(d[2], de[2], n[2], 0.0)
    fn, fne = _add(fn, fne, t, te)
    p, pe = _mul(n[0], 0.0, n[0], 0.0)
    t, te = _mul(n[1], 0.0, n[1], 0.0)
    nn, nne = _add(p, pe, t, te)
    t, te = _mul(n[2], 0.0, n[2], 0.0)
    nn, nne = _add(nn, nne, t, te)
    m2, m2e = _mul(mu, 0.0, mu, 0.0)
    w, we = _add(1.0, 0.0, m2, m2e)
    a, ae = _mul(nn, nne, dd, dde)
    f2, f2e = _mul(fn, fne, fn, fne)
    b, be = _mul(w, we, f2, f2e)
    q, qe = _sub(a, ae, b, be)
    sq = _sign(q, qe)
    if sq == 1:
        return 0  # whatever d . n is (it may be exactly zero)
    if sq == UNSURE:
        return UNSURE
    return _sign(fn, fne)


@njit(cache=True, nogil=True)
def kernel_pair(P, N, M, codes, ok, bad):
    """Decide 3-D pairs P, N (n, 2, 3), M (n, 2) in place, as kernel_planar: EQUILIBRIUM iff d lies in
    K_0 and -d in K_1, or the reverse (`closure.core.pair`); a cone that holds neither settles
    NO_EQUILIBRIUM whatever the other's signs are. Coincident points go to the exact path."""
    d, de = np.empty(3), np.empty(3)
    cs, ns = np.empty((2, 3)), np.empty((2, 3))
    for r in range(P.shape[0]):
        bad[r] = _invalid(P[r], N[r], M[r])
        codes[r], ok[r] = NO, False
        if bad[r]:
            codes[r] = INVALID
            continue
        if P[r, 0, 0] == P[r, 1, 0] and P[r, 0, 1] == P[r, 1, 1] and P[r, 0, 2] == P[r, 1, 2]:
            continue  # coincident points: `pair.decide`
        c, nk = P[r], N[r]
        if _rescaled_row(P[r], N[r], cs, ns):
            c, nk = cs, ns
        for t in range(3):
            d[t], de[t] = _sub(c[1, t], 0.0, c[0, t], 0.0)
        p, pe = _mul(d[0], de[0], d[0], de[0])
        t2, t2e = _mul(d[1], de[1], d[1], de[1])
        dd, dde = _add(p, pe, t2, t2e)
        t2, t2e = _mul(d[2], de[2], d[2], de[2])
        dd, dde = _add(dd, dde, t2, t2e)
        s0 = _side(d, de, dd, dde, nk[0], M[r, 0])
        if s0 == 0:
            ok[r] = True
            continue
        s1 = _side(d, de, dd, dde, nk[1], M[r, 1])
        if s1 == 0:
            ok[r] = True
        elif s0 != UNSURE and s1 != UNSURE:
            codes[r], ok[r] = (EQ if s0 == -s1 else NO), True
