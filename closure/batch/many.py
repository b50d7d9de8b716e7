"""check_batch for grasps of k != 3 contacts: (N, k, d) arrays, codes equal to closure.check's.

docs/design.md, section "The decision procedure", "2-D, k contacts". Planar rows go through
`closure.batch.numba_many.kernel_planar` where numba is installed (kernel "auto" or "numba": the
same test compiled, one row at a time, on the driver's threads; the rows it leaves go through the
numpy kernel next, whose bound proves exact zeros), else (or with kernel="numpy") through a numpy
kernel: the test of `closure.core.planar_many` on whole chunks at once (the primitive
wrenches, every candidate ``w_a x w_b`` and every sign ``(w_a x w_b) . w_j`` as error-bounded
arrays, `closure.exact.filtered.AA`), with a frictionless contact's ray written as two equal
edges so that every row has m = 2k wrenches (a repeated wrench changes neither the cone nor the
candidates' verdict). A row whose signs the bound leaves undecided, or whose wrenches do not
have rank 3, goes to `planar_many.verdict_only` (exact). 3-D pairs go through
`numba_many.kernel_pair` where numba is installed, then (or with kernel="numpy" only) through
`pair_kernel` (the four cone tests of `closure.core.pair` on error-bounded arrays; coincident
points and undecided signs to `pair.decide`), 3-D rows of k >= 4 contacts through `closure.core.spatial_many`
one by one.
"""

from __future__ import annotations

import numpy as np

from closure.exact.filtered import AA, UNDECIDED
from closure.verdict import Verdict

__all__ = ["check_batch_k", "pair_kernel", "planar_kernel"]

#: sign entries per chunk of the planar kernel (rows * pairs * wrenches): bounds its memory
_CELLS = 1 << 18


def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def planar_kernel(P, Nn, M):
    """(codes int8, ok bool) for planar rows (n, k, 2), mu (n, k): ok where the float bound decided
    every sign and the wrenches have rank 3 (the codes of the other rows are meaningless)."""
    n, k, _ = P.shape
    m = 2 * k
    # contact i gives wrenches 2i (edge +) and 2i + 1 (edge -); mu = 0: both the normal
    sgn = np.tile(np.array([1.0, -1.0]), k)
    own = np.repeat(np.arange(k), 2)
    cx, cy = AA(P[:, own, 0]), AA(P[:, own, 1])
    nx, ny = AA(Nn[:, own, 0]), AA(Nn[:, own, 1])
    smu = AA(M[:, own] * sgn)
    ex = nx - smu * ny
    ey = ny + smu * nx
    W = (ex, ey, cx * ey - cy * ex)
    ia, ib = np.triu_indices(m, 1)
    X = _cross([w[:, ia] for w in W], [w[:, ib] for w in W])
    S = ((X[0][:, :, None] * W[0][:, None, :] + X[1][:, :, None] * W[1][:, None, :])
         + X[2][:, :, None] * W[2][:, None, :])
    s = S.signs()  # (n, pairs, m), small integers: the reductions below are exact
    pr = np.arange(len(ia))
    s[:, pr, ia] = 0  # det(w_a, w_b, w_a) and det(w_a, w_b, w_b) are zero by construction
    s[:, pr, ib] = 0
    # a frictionless contact's two wrenches are equal (the bound cannot see the zeros that
    # makes when products round): a candidate built on the second one repeats one built on
    # the first (or its opposite; both orientations are tried), so it is dropped, and the
    # second's sign column is the first's wherever either is decided
    fr = M == 0  # (n, k)
    dup = (ia % 2 == 1)[None, :] & fr[:, ia // 2] | (ib % 2 == 1)[None, :] & fr[:, ib // 2]
    s = np.where(dup[:, :, None], np.int8(0), s)
    even, odd = s[:, :, 0::2], s[:, :, 1::2]
    merged = np.where(even != UNDECIDED, even, odd)
    s[:, :, 0::2] = np.where(fr[:, None, :], merged, even)
    s[:, :, 1::2] = np.where(fr[:, None, :], merged, odd)
    ok = ~np.any(s == UNDECIDED, axis=(1, 2))
    live = np.any(s != 0, axis=2)
    ok &= np.any(live, axis=1)  # rank 3 (else the exact path: rank 2 or 1)
    pos = np.all(s <= 0, axis=2) & live
    neg = np.all(s >= 0, axis=2) & live
    nonempty = np.any(pos | neg, axis=1)
    strict_rows = np.any((s < 0) & pos[:, :, None], axis=1) | np.any((s > 0) & neg[:, :, None], axis=1)
    strict = nonempty & np.all(strict_rows, axis=1)
    codes = np.where(~nonempty, np.int8(Verdict.FORCE_CLOSURE),
                     np.where(strict, np.int8(Verdict.NO_EQUILIBRIUM), np.int8(Verdict.EQUILIBRIUM)))
    return codes.astype(np.int8), ok


def pair_kernel(P, Nn, M):
    """(codes int8, ok bool) for 3-D pairs (n, 2, 3), mu (n, 2): EQUILIBRIUM iff d = c_1 - c_0
    lies in K_0 and -d in K_1, or the reverse; ok where every sign is decided and d != 0."""
    d = [AA(P[:, 1, j]) - AA(P[:, 0, j]) for j in range(3)]
    dd = (d[0] * d[0] + d[1] * d[1]) + d[2] * d[2]
    inside, outside = [], []
    ok = np.any(P[:, 1] != P[:, 0], axis=1)
    for i in range(2):
        n = [AA(Nn[:, i, j]) for j in range(3)]
        fn = (d[0] * n[0] + d[1] * n[1]) + d[2] * n[2]
        nn = (n[0] * n[0] + n[1] * n[1]) + n[2] * n[2]
        m = AA(M[:, i])
        q = nn * dd - (AA(np.ones(len(P))) + m * m) * (fn * fn)
        sf, sq = fn.signs(), q.signs()
        ok &= (sf != UNDECIDED) & (sq != UNDECIDED)
        inside.append((sf >= 0) & (sq <= 0) & (sf != UNDECIDED))  # d in K_i
        outside.append((sf <= 0) & (sq <= 0))  # -d in K_i (read only where ok)
    eq = (inside[0] & outside[1]) | (outside[0] & inside[1])
    return np.where(eq, np.int8(Verdict.EQUILIBRIUM), np.int8(Verdict.NO_EQUILIBRIUM)).astype(np.int8), ok


def _planar_numpy(P, Nn, M, bad):
    """planar_kernel on rows (n, k, 2) that are not bad, rescaled, in parts that bound its memory."""
    from closure.batch.driver import _rescale

    n, k, _ = P.shape
    step = max(1, _CELLS // (k * (2 * k - 1) * 2 * k))
    codes, ok = np.zeros(n, dtype=np.int8), np.zeros(n, dtype=bool)
    for s in range(0, n, step):
        sl = slice(s, s + step)
        b = bad[sl]
        with np.errstate(all="ignore"):
            codes[sl], ok[sl] = planar_kernel(*_rescale(np.where(b[:, None, None], 1.0, P[sl]),
                                                        np.where(b[:, None, None], 1.0, Nn[sl])),
                                              np.where(b[:, None], 0.0, M[sl]))
    return codes, ok & ~bad


def _exact_code(grasp) -> int:
    if grasp.dim == 2:
        from closure.core.planar_many import verdict_only

        return int(verdict_only(grasp))
    if grasp.k == 2:
        from closure.core.pair import decide

        return int(decide(grasp, certify=False)[0])
    from closure.core.spatial_many import decide

    return int(decide(grasp)[0])


def _compiled(d):
    """run(P, N, M) -> (codes, ok, bad) of one chunk by `numba_many.kernel_planar` (d = 2) or
    `kernel_pair` (3-D pairs), or None without numba (or with NUMBA_DISABLE_JIT=1)."""
    try:
        from closure.batch import numba_many as nm
    except ImportError:
        return None
    from closure.batch.driver import _on_threads, _refresh_stale_cache, _say_if_compiling

    _refresh_stale_cache(nm)
    fn, what = (nm.kernel_planar, " of k != 3 contacts") if d == 2 else (nm.kernel_pair, " of two contacts")

    def run(P, N, M):
        n = len(P)
        codes, ok, bad = np.empty(n, dtype=np.int8), np.empty(n, dtype=np.bool_), np.empty(n, dtype=np.bool_)
        args = (P, N, M, codes, ok, bad)
        _say_if_compiling(fn, args, d, what)
        _on_threads(fn, args, n)
        return codes, ok, bad

    return run


def _pair_numpy(P, Nn, M, bad):
    """pair_kernel on rows (n, 2, 3) that are not bad, rescaled."""
    from closure.batch.driver import _rescale

    with np.errstate(all="ignore"):
        codes, ok = pair_kernel(*_rescale(np.where(bad[:, None, None], 1.0, P), np.where(bad[:, None, None], 1.0, Nn)),
                                np.where(bad[:, None], 0.0, M))
    return codes, ok & ~bad


def check_batch_k(P, Nn, M, *, on_invalid="raise", return_filter=False, chunk=262144, kernel="auto"):
    """codes (and the filter mask) of grasps (N, k, d), k != 3; arguments as `check_batch` (checked there)."""
    from closure.batch.driver import INVALID, _bad_rows, _chunk, _row_error, exact_rows
    from closure.errors import InvalidArgument

    N, k, d = P.shape
    codes = np.empty(N, dtype=np.int8)
    decided = np.zeros(N, dtype=bool)
    fast = d == 2 or k == 2  # the kinds with kernels; 3-D rows of k >= 4 go one by one
    run = _compiled(d) if fast and kernel != "numpy" else None
    numpy_kernel = _planar_numpy if d == 2 else _pair_numpy
    if run is None and fast and kernel == "numba":
        raise InvalidArgument("kernel is 'numba' but numba is not installed: pip install numba, "
                              "or use kernel='numpy'")
    chunk = max(1, min(chunk, 3 * 262144 // k))  # buffers no larger than the three-contact driver's
    m = min(N, chunk) if N else 1
    pbuf, nbuf, mbuf = np.empty((m, k, d)), np.empty((m, k, d)), np.empty((m, k))
    pending = []
    for s in range(0, N, chunk):
        sl = slice(s, min(N, s + chunk))
        Pc, ip = _chunk(P[sl], pbuf)
        Nc, inn = _chunk(Nn[sl], nbuf)
        Mc, im = _chunk(M[sl], mbuf)
        if run is not None:
            kc, ok, bad = run(Pc, Nc, Mc)
        else:
            bad = _bad_rows(Pc, Nc, Mc)
        for inexact in (ip, inn, im):
            if inexact is not None:
                bad = bad | inexact
        if bad.any() and on_invalid == "raise":
            r = int(np.flatnonzero(bad)[0]) + s
            raise _row_error(r, P[r], Nn[r], M[r])
        if run is not None:
            ok = ok & ~bad
            left = np.flatnonzero(~ok & ~bad)
            if len(left):
                # the numpy kernel's bound (`AA`) proves exact zeros (dyadic marginal rows), which
                # the compiled kernel's bound never does: it takes these rows before the exact path
                kl, okl = numpy_kernel(Pc[left], Nc[left], Mc[left], np.zeros(len(left), dtype=bool))
                kc[left[okl]] = kl[okl]
                ok[left[okl]] = True
        elif fast:
            kc, ok = numpy_kernel(Pc, Nc, Mc, bad)
        else:
            kc, ok = np.zeros(len(Pc), dtype=np.int8), np.zeros(len(Pc), dtype=bool)
        codes[sl] = np.where(bad, np.int8(INVALID), kc)
        decided[sl] = ok
        pending.append(np.flatnonzero(~ok & ~bad) + s)
    exact_rows(pending, P, Nn, M, codes, on_invalid, _exact_code)
    return (codes, decided) if return_filter else codes
