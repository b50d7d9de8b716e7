"""Certified batch checking: `check_batch` decides (N, 3, d) grasps at once.

A vectorised float kernel decides each row or marks it uncertain; only
uncertain rows go to the exact path (`closure.check`'s decision, without
building a certificate), so the codes equal ``closure.check(...).verdict``
row for row, exactly, wherever check returns one. (check raises ExactnessLimit on a few thin
collinear 3-D grasps whose certificate its searches cannot build; the kernel's double-double
stage may still prove such a grasp's separating wrench and give its verdict, where the exact
path would raise the same ExactnessLimit.) The kernel covers what random workloads are made of:

* 3-D, non-collinear contacts whose planar cones are wedges or only zero:
  two or three zero cones give NO_EQUILIBRIUM; one zero cone leaves the
  two-finger squeeze between the others, tested against their 3-D cones;
  three wedges go through the point test on the six edge rows (15
  candidates, as in `point_test`);
* 2-D, non-collinear contacts with friction: the same point test.

Everything else (collinear or coincident contacts, frictionless contacts, a
cone the plane only touches, any sign the bound cannot fix) is uncertain. The
compiled kernel also settles some rows with an exactly zero sign: where every
row is certainly strict at a probe point (the sum of the candidates that may
pass), the grasp is in force closure whatever the zero is.

Each value carries an absolute error bound (``e += 2^-52 |v|`` per
operation, products add ``|a| e_b + |b| e_a + e_a e_b``; square roots as in
`filtered`): a sign is taken only where ``|v| > e``. This bound is looser
than `filtered`'s (no error-free transformations), which only sends more
rows to the exact path. Work proceeds in chunks, so memory stays bounded:
inputs keep their dtype and each chunk is converted to float64 on its own
(`_chunk`; values float64 does not hold exactly are invalid rows, as in
`closure.check`), which also gives the compiled kernel one argument type.
The same kernel is compiled with numba (`closure.batch.numba_kernel`, the default when
numba is installed); there the planar cones of a 3-D grasp are classified
first from the contact plane's normal nu,
``Z = (1+mu^2)(n.nu)^2 - mu^2|n|^2|nu|^2`` (> 0: only zero force; its sign is
minus the discriminant's), so most random grasps finish after a few
products.
"""

from __future__ import annotations

import math
import os
import sys
import threading
import time
from fractions import Fraction
from itertools import combinations

import numpy as np

from closure.contact import MAX_CONTACTS, MIN_CONTACTS, as_grasp
from closure.core.cone import cone_form
from closure.core.internal_force import PAIR
from closure.errors import InvalidArgument, InvalidGrasp
from closure.exact.roundoff import BATCH_SAFETY as SAFETY
from closure.exact.roundoff import BATCH_SQRT_PROP, ETA, U2
from closure.exact.vector import cross3, dot
from closure.verdict import Verdict

__all__ = ["check_batch", "INVALID", "plain_float"]

#: code of a row rejected with on_invalid="code" (not a Verdict)
INVALID = -2
PAIRS = list(combinations(range(6), 2))
FC, EQ, NO = int(Verdict.FORCE_CLOSURE), int(Verdict.EQUILIBRIUM), int(Verdict.NO_EQUILIBRIUM)


class F:
    """float64 arrays with absolute error bounds (cheap, conservative)."""

    __slots__ = ("v", "e")

    def __init__(self, v, e=0.0):
        self.v = v
        self.e = e

    def __add__(self, o):
        v = self.v + o.v
        return F(v, self.e + o.e + U2 * np.abs(v))

    def __sub__(self, o):
        v = self.v - o.v
        return F(v, self.e + o.e + U2 * np.abs(v))

    def __neg__(self):
        return F(-self.v, self.e)

    def __mul__(self, o):
        v = self.v * o.v
        return F(v, np.abs(self.v) * o.e + np.abs(o.v) * self.e + self.e * o.e + U2 * np.abs(v) + ETA)

    def scale(self, s):
        """times an exact +-1 array"""
        return F(self.v * s, self.e)

    def sqrt(self):
        v = np.sqrt(np.maximum(self.v, 0.0))
        with np.errstate(divide="ignore", invalid="ignore"):
            prop = np.minimum(np.sqrt(self.e), np.where(v > 0, self.e / v, np.inf))
        return F(v, prop * BATCH_SQRT_PROP + U2 * v + ETA)

    def sign(self):
        """(sign, certain): the face-value sign in {-1, 0, 1}, certain where |v| > e.

        Not `UNDECIDED`-coded like the other filters: the kernels compute a code
        for every row from the face-value signs (`plain_float` reports exactly
        those) and the certain masks say for which rows that code is certified.
        """
        with np.errstate(invalid="ignore"):
            ok = np.isfinite(self.v) & np.isfinite(self.e) & (np.abs(self.v) > self.e * SAFETY)
        return np.sign(np.nan_to_num(self.v)).astype(np.int8), ok


def _col(a, *idx):
    return F(a[(slice(None),) + idx])


def _row(L, i, zero):
    """Embed a covector on (y1, y2) of contact i into the squeeze coordinates."""
    j, k = [t for t in range(3) if t != i]
    out = [zero, zero, zero]
    out[PAIR[(i, j)]] = L[0]
    out[PAIR[(i, k)]] = L[1]
    return out


def _point_test(H, n):
    """The 6-row point test. H: 6 rows of 3 F-arrays (n,). Returns (codes, ok)."""
    X = [cross3(H[a], H[b]) for a, b in PAIRS]  # 15 candidates
    ok = np.ones(n, dtype=bool)
    passing_any = np.zeros(n, dtype=bool)
    strict = np.zeros((n, 6), dtype=bool)
    for p, (a, b) in enumerate(PAIRS):
        nz = np.zeros(n, dtype=bool)
        for comp in X[p]:
            s, c = comp.sign()
            nz |= c & (s != 0)
        ok &= nz  # an unsure (or genuinely zero) candidate: exact path
        sg = np.zeros((n, 6), dtype=np.int8)
        for r in range(6):
            if r in (a, b):
                continue  # a row is zero on the candidate it generates
            s, c = dot(H[r], X[p]).sign()
            ok &= c
            sg[:, r] = s
        plus = np.all(sg >= 0, axis=1) & nz
        minus = np.all(sg <= 0, axis=1) & nz
        passing_any |= plus | minus
        strict |= (plus[:, None] & (sg > 0)) | (minus[:, None] & (sg < 0))
    codes = np.where(passing_any & strict.all(axis=1), FC, np.where(passing_any, EQ, NO)).astype(np.int8)
    return codes, ok


def _kernel_2d(c, nrm, mu):
    n = len(c)
    C = [[_col(c, i, t) for t in range(2)] for i in range(3)]
    Nn = [[_col(nrm, i, t) for t in range(2)] for i in range(3)]
    M = [F(mu[:, i]) for i in range(3)]
    zero = F(np.zeros(n))
    u = [C[1][t] - C[0][t] for t in range(2)]
    v = [C[2][t] - C[0][t] for t in range(2)]
    s, ok = (u[0] * v[1] - u[1] * v[0]).sign()
    ok &= s != 0
    ok &= np.all(mu > 0, axis=1)
    H = []
    for i in range(3):
        nx, ny = Nn[i]
        mn = [M[i] * nx, M[i] * ny]
        alphas = [[mn[0] + ny, mn[1] - nx], [mn[0] - ny, mn[1] + nx]]  # mu n -+ perp(n)
        j, k = [t for t in range(3) if t != i]
        dj = [C[j][t] - C[i][t] for t in range(2)]
        dk = [C[k][t] - C[i][t] for t in range(2)]
        for al in alphas:
            H.append(_row([dot(al, dj), dot(al, dk)], i, zero))
    codes, ok2 = _point_test(H, n)
    return codes, ok & ok2


def _in_cone(f, n, mu1):
    """(f.n sign, q sign, (certain f.n, certain q)) with q = |n|^2|f|^2 - (1+mu^2)(f.n)^2
    (`closure.core.cone.cone_form` on F arrays; mu1 = 1 + mu^2)."""
    fn, q = cone_form(f, n, mu1)
    s1, c1 = fn.sign()
    s2, c2 = q.sign()
    return s1, s2, (c1, c2)


def _kernel_3d(c, nrm, mu):
    n = len(c)
    C = [[_col(c, i, t) for t in range(3)] for i in range(3)]
    Nn = [[_col(nrm, i, t) for t in range(3)] for i in range(3)]
    one = F(np.ones(n))
    W = [one + F(mu[:, i]) * F(mu[:, i]) for i in range(3)]
    zero = F(np.zeros(n))
    ok = np.zeros(n, dtype=bool)
    nu = cross3([C[1][t] - C[0][t] for t in range(3)], [C[2][t] - C[0][t] for t in range(3)])
    for comp in nu:
        s, cert = comp.sign()
        ok |= cert & (s != 0)  # certainly not collinear
    kinds = np.zeros((n, 3), dtype=np.int8)  # 1 wedge, -1 zero
    H = []
    for i in range(3):
        j, k = [t for t in range(3) if t != i]
        u = [C[j][t] - C[i][t] for t in range(3)]
        v = [C[k][t] - C[i][t] for t in range(3)]
        nn_ = dot(Nn[i], Nn[i])
        un, vn = dot(u, Nn[i]), dot(v, Nn[i])
        uu, vv, uv = dot(u, u), dot(v, v), dot(u, v)
        A = nn_ * uu - W[i] * (un * un)
        B = nn_ * uv - W[i] * (un * vn)
        Cq = nn_ * vv - W[i] * (vn * vn)
        D = B * B - A * Cq
        sD, cD = D.sign()
        ok &= cD & (sD != 0)
        kinds[:, i] = sD
        sA, cA = A.sign()
        wedge = sD > 0
        ok &= ~wedge | (cA & (sA != 0))
        r = D.sqrt()
        yn = [vv * un - uv * vn, uu * vn - uv * un]
        for Lsgn in (-1, 1):  # L-+ = (A, B -+ r)
            L = [A, B - r] if Lsgn < 0 else [A, B + r]
            s, cs = (L[0] * yn[0] + L[1] * yn[1]).sign()
            ok &= ~wedge | (cs & (s != 0))
            sig = np.where(s == 0, 1, s).astype(np.float64)
            H.append(_row([L[0].scale(sig), L[1].scale(sig)], i, zero))
    codes = np.full(n, NO, dtype=np.int8)
    nzero = np.sum(kinds < 0, axis=1)
    # three wedges: the point test
    all_w = nzero == 0
    if all_w.any():
        pc, pok = _point_test(H, n)
        codes = np.where(all_w, pc, codes)
        ok &= ~all_w | pok
    # one zero cone: the two-finger squeeze between the others
    for i in range(3):
        one_zero = (nzero == 1) & (kinds[:, i] < 0)
        if not one_zero.any():
            continue
        j, k = [t for t in range(3) if t != i]
        d = [C[k][t] - C[j][t] for t in range(3)]
        aj, qj, cj = _in_cone(d, Nn[j], W[j])
        ak, qk, ck = _in_cone(d, Nn[k], W[k])
        eq = (qj < 0) & (qk < 0) & (aj * ak < 0)
        codes = np.where(one_zero, np.where(eq, EQ, NO), codes).astype(np.int8)
        # a direction outside a double cone (q > 0) settles it whatever f.n is (it may be exactly 0)
        out_j, out_k = cj[1] & (qj > 0), ck[1] & (qk > 0)
        known = out_j | out_k | (cj[0] & cj[1] & ck[0] & ck[1] & (aj != 0) & (ak != 0))
        ok &= ~one_zero | known
    return codes, ok


def plain_float(P, N, M):
    """The batch algorithm in floats, every sign taken at face value: fast, and sometimes wrong.

    Covers what the kernel covers (non-collinear contacts; in 2-D, friction
    at every contact); elsewhere the code is UNKNOWN (-1), since this
    algorithm has no answer there. A reference for what the error bounds buy.
    """
    P, N, M = (np.asarray(a, dtype=np.float64) for a in (P, N, M))
    with np.errstate(all="ignore"):
        codes, _ = (_kernel_2d if P.shape[2] == 2 else _kernel_3d)(P, N, M)
        u, v = P[:, 1] - P[:, 0], P[:, 2] - P[:, 0]
        if P.shape[2] == 2:
            covered = (u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0] != 0) & np.all(M > 0, axis=1)
        else:
            covered = np.any(np.cross(u, v) != 0, axis=1)
    return np.where(covered, codes, np.int8(Verdict.UNKNOWN)).astype(np.int8)


def _as_batch(points, normals, mu):
    """The inputs as arrays of their own dtype (no float64 copy: chunks convert, see `_chunk`),
    shapes and dtypes checked; mu broadcast to (N, k) as a view."""
    for name, a in (("points", points), ("normals", normals), ("mu", mu)):
        if np.ma.isMaskedArray(a):  # np.asarray would decide from the hidden values
            raise InvalidGrasp(f"{name} is a masked array: give a plain array with every entry set")
    try:
        P = np.asarray(points)
        Nn = np.asarray(normals)
    except ValueError:
        raise InvalidGrasp("points or normals are ragged (rows of different lengths, or 2-D and 3-D mixed): "
                           "give (N, 3, d) arrays") from None
    for name, a in (("points", P), ("normals", Nn)):
        _check_dtype(name, a)
        if a.ndim != 3 or not MIN_CONTACTS <= a.shape[1] <= MAX_CONTACTS or a.shape[2] not in (2, 3):
            raise InvalidGrasp(f"{name} has shape {a.shape}: expected (N, k, 2) or (N, k, 3), "
                               f"{MIN_CONTACTS} <= k <= {MAX_CONTACTS} contacts")
    if P.shape != Nn.shape:
        raise InvalidGrasp(f"normals has shape {Nn.shape} but points has shape {P.shape}")
    M = np.asarray(mu)
    _check_dtype("mu", M)
    N, K = P.shape[0], P.shape[1]
    if M.ndim == 0:
        M = np.broadcast_to(M, (N, K))
    elif M.shape == (N,):
        M = np.broadcast_to(M[:, None], (N, K))
    elif M.shape != (N, K):
        raise InvalidGrasp(f"mu has shape {M.shape}: give a scalar, (N,) or (N, {K}) for N = {N}")
    return P, Nn, M


def _check_dtype(name, a):
    if a.dtype.kind not in "fiu":
        hint = (" (mixed 2-D and 3-D rows are ragged; Python ints beyond 2^63 or mixed types make an object "
                "array: convert them to floats, or check such grasps one by one with closure.check)"
                if a.dtype.kind == "O" else "")
        raise InvalidGrasp(f"{name} has dtype {a.dtype}: give real numbers{hint}")


def _chunk(a, buf):
    """a (a slice of the caller's array) as float64 for the kernels, and the rows it
    cannot give exactly (bool, one per row).

    numba compiles one machine-code version per argument type (a read-only array is a type
    of its own, and compiling one takes minutes): every chunk reaches the kernel as
    C-contiguous, aligned, writable float64. Such slices pass through as views; anything else (float32,
    ints, longdouble, read-only or strided memory) is copied into `buf`, one chunk at a
    time, so memory stays bounded by the chunk size. Integers above 2^53 and longdouble
    values that float64 does not hold are flagged, not rounded (closure.check rejects them).
    """
    if a.dtype == np.float64:
        if all(a.flags[f] for f in ("C_CONTIGUOUS", "ALIGNED", "WRITEABLE")):
            return a, None
        out = buf[: len(a)]
        np.copyto(out, a)
        return out, None
    out = buf[: len(a)]
    np.copyto(out, a, casting="unsafe")
    if a.dtype.kind == "f" and a.dtype.itemsize <= 8:
        return out, None  # float16 and float32 are subsets of float64
    if a.dtype.kind in "iu" and a.dtype.itemsize <= 4:
        return out, None
    with np.errstate(all="ignore"):
        if a.dtype.kind in "iu":
            # casting back is defined only inside the integer type's range (2^63 - 1 rounds up to 2^63)
            bits = 8 * a.dtype.itemsize
            lo, hi = (-(2.0 ** (bits - 1)), 2.0 ** (bits - 1)) if a.dtype.kind == "i" else (0.0, 2.0 ** bits)
            inside = (out >= lo) & (out < hi)
            same = inside & (np.where(inside, out, 0.0).astype(a.dtype) == a)
        else:
            same = (out.astype(a.dtype) == a) | (np.isnan(out) & np.isnan(a))
    inexact = ~same.reshape(len(a), -1).all(axis=1)
    return out, (inexact if inexact.any() else None)


def _rescale(P, Nn):
    """Scale each row's points, and each normal, by a power of two to magnitudes near 1.

    A verdict does not change when the points are scaled by a positive factor
    or a normal by its own, and a power of two is exact in floats unless an
    entry leaves the normal range: rows where scaling back does not give the
    inputs bit for bit keep their values. This keeps huge (1e150) and tiny
    (1e-150) grasps inside the kernels' bounds instead of the exact path.
    """
    with np.errstate(all="ignore"):
        mp = np.max(np.abs(P), axis=(1, 2))
        ep = np.where(np.isfinite(mp) & (mp > 0), np.frexp(mp)[1], 0)
        mn = np.max(np.abs(Nn), axis=2)
        en = np.where(np.isfinite(mn) & (mn > 0), np.frexp(mn)[1], 0)
        Ps = np.ldexp(P, -ep[:, None, None])
        Ns = np.ldexp(Nn, -en[:, :, None])
        exact = ((np.ldexp(Ps, ep[:, None, None]) == P).all(axis=(1, 2))
                 & (np.ldexp(Ns, en[:, :, None]) == Nn).all(axis=(1, 2)))
    return np.where(exact[:, None, None], Ps, P), np.where(exact[:, None, None], Ns, Nn)


def _bad_rows(P, Nn, M):
    with np.errstate(invalid="ignore"):
        bad = ~(np.isfinite(P).all(axis=(1, 2)) & np.isfinite(Nn).all(axis=(1, 2)) & np.isfinite(M).all(axis=1))
        bad |= (M < 0).any(axis=1)
        bad |= ~np.any(Nn != 0, axis=2).all(axis=1)
    return bad


def _numba_kernel(dim):
    try:
        from closure.batch import numba_kernel as nb
    except ImportError:  # numba not installed: the numpy kernel serves
        return None

    _refresh_stale_cache(nb)
    fn = nb.kernel_2d if dim == 2 else nb.kernel_3d

    def run(P, N, M):
        """(codes, ok, bad) for the rows of one chunk (float64, C-contiguous, writable: `_chunk`)."""
        n = len(P)
        codes = np.empty(n, dtype=np.int8)
        ok = np.empty(n, dtype=np.bool_)
        bad = np.empty(n, dtype=np.bool_)
        args = (P, N, M, codes, ok, bad) if dim == 2 else (P, N, M, codes, ok, bad, np.empty(n, dtype=np.int8))
        _say_if_compiling(fn, args, dim)
        _on_threads(fn, args, n)
        if dim == 3:
            _double_double_3d(nb, P, N, M, codes, ok, bad, args[6])
        return codes, ok, bad

    return run


#: rows each stage of the compiled 3-D kernel decided in this process: the float bounds (`kernel_3d`)
#: and the double-double stage (`numba_kernel.kernel_dd_3d`); the bench and scaling reports read it
KERNEL_STAGES = {"float": 0, "double_double": 0}


#: CPU seconds the exact path may spend, in this process, on rows a double-double stage would take
#: before that stage compiles: about what each costs to compile from an empty cache (docs/design.md,
#: section "The filter and its error model", "The kernel's double-double stage"). The ski-rental rule
#: of `closure.batch.single`: a batch with a few degenerate rows never waits for a compile (they cost
#: milliseconds each on the exact path); a process that keeps meeting them compiles once it has paid
#: about as much. `prepare_stages` compiles at once.
DD_COMPILE_COST = {"dd": 15.0, "collinear": 27.0}
_DD_SPENT = {"dd": 0.0, "collinear": 0.0}
_DD_READY: set = set()  # the stages loaded, cached, or judged worth compiling
_CALL = threading.local()  # .deferred: the stages the current check_batch call deferred (per thread)


def _stage_runs(name, fn, args, rows) -> bool:
    """Run the double-double stage `name` on `rows` rows now? Yes once it is compiled, cached or paid
    for; else it is deferred (its rows go to the exact path, whose CPU time check_batch charges to it)."""
    if name not in _DD_READY:
        if _DD_SPENT[name] < DD_COMPILE_COST[name] and _would_compile(fn, args):
            deferred = getattr(_CALL, "deferred", None)
            if deferred is not None:
                deferred[name] = deferred.get(name, 0) + rows
            return False
        _DD_READY.add(name)
    _say_if_compiling(fn, args, 3, what=" (the double-double stage)" if name == "dd" else " (collinear contacts)")
    return True


def _would_compile(fn, args) -> bool:
    """Would fn(*args) compile (not loaded in this process, not in numba's on-disk cache)?"""
    return not fn.signatures and _cache_is_cold(fn, args)


def prepare_stages() -> None:
    """Compile (or load) the 3-D kernel's double-double stages now, for a caller that knows it will
    meet many degenerate rows (the bench, the tests)."""
    _DD_READY.update(DD_COMPILE_COST)
    fn = _numba_kernel(3)
    if fn is None:
        return
    P = np.array([[[0.0, 0, 0], [1, 0, 0], [2, 0, 0]], [[0.0, 0, 0], [1, 0, 0], [0, 1, 0]]])
    N = np.array([[[1.0, 0, 0], [-1, 0, 0], [0, 1, 0]], [[1.0, -0.75, 1], [-1, 0.75, 1], [0, -1, 0]]])
    M = np.array([[0.5, 0.5, 0.5], [1.25, 1.25, 0.5]])
    rows = np.arange(2)
    from closure.batch import numba_kernel as nb

    codes, ok, zk = np.empty(2, dtype=np.int8), np.zeros(2, dtype=np.bool_), np.zeros(2, dtype=np.int8)
    nb.kernel_dd_3d(P, N, M, rows, codes, ok, zk)
    nb.kernel_dd_collinear_3d(P, N, M, rows[:1], codes, ok)  # row 0 has collinear contacts


def _double_double_3d(nb, P, N, M, codes, ok, bad, zk) -> None:
    """The rows `kernel_3d` left undecided through the double-double stage (`numba_kernel.kernel_dd_3d`,
    then `kernel_dd_collinear_3d` for collinear contacts; each compiled once it has paid, `_stage_runs`),
    serially on this thread."""
    rows = np.flatnonzero(~(ok | bad))
    KERNEL_STAGES["float"] += len(ok) - len(rows) - int(np.count_nonzero(bad))
    if len(rows) and _stage_runs("dd", nb.kernel_dd_3d, (P, N, M, rows, codes, ok, zk), len(rows)):
        nb.kernel_dd_3d(P, N, M, rows, codes, ok, zk)
        left = rows[~ok[rows] & (zk[rows] & nb.ZK_COLLINEAR != 0)]
        args = (P, N, M, left, codes, ok)
        if len(left) and _stage_runs("collinear", nb.kernel_dd_collinear_3d, args, len(left)):
            nb.kernel_dd_collinear_3d(P, N, M, left, codes, ok)  # collinear contacts: a kernel of their own
        KERNEL_STAGES["double_double"] += int(np.count_nonzero(ok[rows]))


#: rows per part at least (below twice this a chunk runs on the calling thread)
BLOCK = 4096
_POOL: list = []  # [ThreadPoolExecutor], made on first use


def _on_threads(fn, args, n) -> None:
    """fn(*args) over rows 0..n-1 on up to numba.get_num_threads() threads (the kernels release the
    GIL; `numba.set_num_threads` limits them as before): each thread takes the next part of 4 BLOCK
    rows until none is left, so a thread slowed by other work takes fewer. Slices along the rows of
    C-contiguous arrays are C-contiguous: one compiled specialisation serves."""
    threads = 1
    if n >= 2 * BLOCK:
        import numba

        threads = max(1, min(numba.get_num_threads(), n // BLOCK))
    if threads == 1:
        fn(*args)
        return
    if not _POOL:
        from concurrent.futures import ThreadPoolExecutor

        _POOL.append(ThreadPoolExecutor(max_workers=os.cpu_count() or 1, thread_name_prefix="closure-kernel"))
    step = 4 * BLOCK
    starts = iter(range(0, n, step))
    lock = threading.Lock()

    def work():
        while True:
            with lock:
                lo = next(starts, None)
            if lo is None:
                return
            fn(*(a[lo:lo + step] for a in args))

    for f in [_POOL[0].submit(work) for _ in range(threads)]:
        f.result()


_checked: set = set()  # the kernel modules whose constants this process compared
STALE_NOTE = ("closure: numba's cache holds batch kernels compiled with other error-bound constants than "
              "closure.exact.roundoff has now: they are recompiled\n")


def _refresh_stale_cache(nb) -> None:
    """Make sure the kernels of module nb (`numba_kernel`, `numba_many`) that this process runs
    hold the error-bound constants of `closure.exact.roundoff`. numba's cache is keyed by the
    kernel module's own source, so an edit of roundoff alone would leave the old constants in
    cached kernels: if the cached `compiled_constants` differ from the module's, clear every
    kernel's cache entry of nb before any kernel is loaded, so that the first call compiles them
    from the current constants. Once per process and module."""
    if nb.__name__ in _checked:
        return
    _checked.add(nb.__name__)
    # (guard, constants): every module has `compiled_constants`; numba_kernel also guards its
    # double-double stage's constants (`compiled_xf_constants`)
    guards = [(nb.compiled_constants, nb.CONSTANTS)]
    if hasattr(nb, "compiled_xf_constants"):
        guards.append((nb.compiled_xf_constants, nb.XF_CONSTANTS))
    if all(tuple(g()) == tuple(c) for g, c in guards):
        return
    sys.stderr.write(STALE_NOTE)
    for fn in vars(nb).values():
        cache = getattr(fn, "_cache", None)
        if all(fn is not g for g, _ in guards) and cache is not None and hasattr(cache, "flush"):
            cache.flush()
    for g, _ in guards:
        g.recompile()  # from the current constants, saved: the next process agrees


COMPILE_NOTE = "closure: compiling the batch kernels for {d}-D grasps{what}, once, about 20 seconds...\n"
_noted: set = set()  # the dimensions (or (dimension, what)) whose note this process has written


def _say_if_compiling(fn, args, d, what="") -> None:
    """Write COMPILE_NOTE to stderr before a call that will compile `fn` (numba's on-disk cache has
    no entry for these argument types): once per process and kernel, and only then (a warm
    cache loads in about a second and says nothing). what: words after the dimension, for the
    kernels of k != 3 contacts (closure/batch/many.py)."""
    key = (d, what) if what else d
    if key in _noted or fn.signatures:
        return
    if _cache_is_cold(fn, args):
        _noted.add(key)
        sys.stderr.write(COMPILE_NOTE.format(d=d, what=what))
        sys.stderr.flush()


def _cache_is_cold(fn, args) -> bool:
    """Will calling fn(*args) compile? Asks numba's cache index the way the dispatcher does
    (the argument types, the CPU, the source's hash). numba internals: if they change, say
    nothing rather than something wrong."""
    try:
        from numba import typeof

        sig = tuple(typeof(a) for a in args)
        cache = fn._cache
        if not getattr(cache, "_enabled", True):
            return True
        key = cache._index_key(sig, fn.targetctx.codegen())
        return key not in cache._cache_file._load_index()
    except Exception:  # pragma: no cover (a numba whose internals differ)
        return False


KERNELS = ("auto", "numba", "numpy")


def check_batch(points, normals, mu, *, on_invalid="raise", return_filter=False, kernel="auto", chunk=262144):
    """Verdict codes (int8, Verdict values) of N grasps, exactly equal to closure.check's.

    points, normals: (N, k, d), d = 2 or 3, 2 <= k <= 16 (k != 3: closure/batch/many.py);
    mu: scalar, (N,) or (N, k); any
    real dtype, converted chunk by chunk (values float64 does not hold, such as
    ints above 2^53, are invalid rows, as in closure.check).
    kernel: "numba" (compiled, parallel; the first call compiles it, then it
    is cached on disk), "numpy" (vectorised), or "auto" (numba if
    installed). Both give the same codes, exactly; the compiled kernel leaves
    fewer rows to the exact path (see `closure.batch.numba_kernel`).
    on_invalid="raise" raises InvalidGrasp naming the first bad row;
    "code" returns INVALID (-2) for every bad row and decides the rest.
    return_filter=True also returns a bool array: True where the float
    kernel decided the row, False where the exact path did (or the row is invalid).
    """
    from closure.core.decide import decide

    if on_invalid not in ("raise", "code"):
        raise InvalidArgument(f"on_invalid is {on_invalid!r}: choose 'raise' or 'code'")
    if isinstance(chunk, bool) or not isinstance(chunk, (int, np.integer)) or chunk < 1:
        raise InvalidArgument(f"chunk is {chunk!r}: give a positive integer")
    if kernel not in KERNELS:
        raise InvalidArgument(f"kernel is {kernel!r}: choose one of {', '.join(map(repr, KERNELS))}")
    P, Nn, M = _as_batch(points, normals, mu)
    if P.shape[1] != 3:  # k contacts: closure/batch/many.py
        from closure.batch.many import check_batch_k

        return check_batch_k(P, Nn, M, on_invalid=on_invalid, return_filter=return_filter, chunk=chunk,
                             kernel=kernel)
    N, d = P.shape[0], P.shape[2]
    codes = np.empty(N, dtype=np.int8)
    decided = np.zeros(N, dtype=bool)
    run = None if kernel == "numpy" else _numba_kernel(d)
    if run is None:
        if kernel == "numba":
            raise InvalidArgument("kernel is 'numba' but numba is not installed: pip install numba, "
                                  "or use kernel='numpy'")
        numpy_kernel = _kernel_2d if d == 2 else _kernel_3d

        def run(P, N, M):
            bad = _bad_rows(P, N, M)
            with np.errstate(all="ignore"):
                kc, ok = numpy_kernel(*_rescale(P, N), M)
            return kc, ok & ~bad, bad

    m = min(N, chunk)
    # one buffer each, allocated once (fresh memory per chunk costs page faults); P and N
    # need theirs only when they are not float64 C-contiguous writable already
    pbuf, nbuf, mbuf = np.empty((m, 3, d)), np.empty((m, 3, d)), np.empty((m, 3))
    pending = []
    deferred = _CALL.deferred = {}
    for s in range(0, N, chunk):
        sl = slice(s, min(N, s + chunk))
        Pc, ip = _chunk(P[sl], pbuf)
        Nc, inn = _chunk(Nn[sl], nbuf)
        Mc, im = _chunk(M[sl], mbuf)
        kc, ok, bad = run(Pc, Nc, Mc)
        for inexact in (ip, inn, im):
            if inexact is not None:
                bad = bad | inexact
        ok = ok & ~bad
        if bad.any() and on_invalid == "raise":
            k = int(np.flatnonzero(bad)[0]) + s
            raise _row_error(k, P[k], Nn[k], M[k])
        codes[sl] = np.where(bad, np.int8(INVALID), kc)
        decided[sl] = ok
        pending.append(np.flatnonzero(~ok & ~bad) + s)
    t = time.process_time()
    try:
        exact_rows(pending, P, Nn, M, codes, on_invalid, lambda g: int(decide(g, certify=False)[0]))
    finally:  # also when a row raises: the time was spent
        if deferred:  # the exact path's CPU time, charged to each deferred stage in proportion to
            # the rows it would have taken (a row costs the exact path milliseconds whatever it is)
            spent = time.process_time() - t
            total = sum(len(r) for r in pending)
            for name, rows in deferred.items():
                _DD_SPENT[name] += spent * rows / max(total, 1)
    return (codes, decided) if return_filter else codes


def exact_rows(pending, P, Nn, M, codes, on_invalid, code_of) -> None:
    """codes[k] = code_of(grasp) for every row k in the index arrays `pending` (the rows a kernel left
    undecided), after every chunk has been checked for bad rows; shared with closure/batch/many.py."""
    for rows in pending:
        for k in rows:
            try:
                grasp = as_grasp(P[k], Nn[k], M[k])
            except InvalidGrasp as exc:  # pragma: no cover (the chunk checks catch these first)
                if on_invalid == "raise":
                    raise InvalidGrasp(f"row {k}: {exc}") from None
                codes[k] = INVALID
                continue
            codes[k] = code_of(grasp)


def _row_error(k, p, n, m) -> InvalidGrasp:
    """The InvalidGrasp of bad row k: closure.check's message, prefixed with the row."""
    try:
        as_grasp(p, n, m)
    except InvalidGrasp as exc:
        return InvalidGrasp(f"row {k}: {exc}")
    for name, a in (("points", p), ("normals", n), ("mu", m)):
        for idx in np.ndindex(a.shape):  # a value the chunk could not convert exactly
            if a.dtype != np.float64 and not _float64_holds(a[idx]):
                where = name + "".join(f"[{t}]" for t in idx)
                return InvalidGrasp(f"row {k}: {where} is {a[idx]!r} of dtype {a.dtype}, which no float64 holds "
                                    "exactly: closure decides exactly for float64 inputs, give float64")
    return InvalidGrasp(f"row {k} is invalid")  # pragma: no cover


def _float64_holds(x) -> bool:
    """Is the numpy scalar x (int or float of any width) exactly a float64? Compared in Python
    integers and Fractions: numpy compares an int64 with a float64 after rounding it."""
    if isinstance(x, np.integer):
        f = float(x)
        return math.isfinite(f) and int(f) == int(x)
    if not np.isfinite(x):
        return True  # inf and nan are float64 values (as_grasp rejects them with its own message)
    return Fraction(*x.as_integer_ratio()) == Fraction(float(x))
