"""Certificates found in floating point, accepted exactly (docs/design.md, section "Certificates").

`certificates(P, N, M, codes)` builds the certificate of many rows at once, for rows whose verdict
is already known (`check_batch`'s codes, exact): P, N (n, 3, d) and M (n, 3) float64, codes (n,)
Verdict values. Each row gets a certificate dict or None (declined: the scalar path builds it).

The candidates are found in plain floats, vectorised over the batch, and have float (dyadic)
coordinates, so their evidence is exact rational data:

* NO_EQUILIBRIUM: a wrench (w_f, w_t) with ``h_i = -(w_f + w_t x c_i)`` strictly inside each
  dual cone (the convention of `closure.verify`). Tried in stages (`STAGES`), each on the rows
  still open: pure forces (the sum of the unit normals, pairwise bisectors, the centre of the
  normals' spherical triangle); the exact path's dual test in floats (a planar wrench from the
  point test on the wedges' edge rows, lifted out of the contact plane as `closure.core.wrench`
  does); least-squares wrenches fitting ``h_i`` to the unit normals, reweighted towards the
  contacts that failed. A stage's candidates are screened in plain floats all at once and only
  those that look inside go to the proof.
* FORCE_CLOSURE (friction at every contact): squeeze coordinates x from a float point test on the
  planar cones' edge rows (the sum of the normalised passing candidates, as
  `closure.core.certificate.interior_point`); the forces ``f_i = sum_k x_k M[i][k]`` are then
  computed exactly from the input points (so sum f = 0 and sum c x f = 0 hold exactly).
* EQUILIBRIUM (3-D): the two-finger squeeze ``f_j = s (c_k - c_j)``, ``f_k = -f_j``, ``f_i = 0``
  with the pure torque about the line c_j c_k (``w_t = t (c_k - c_j)``, ``w_f = -w_t x c_j``:
  ``g_j = g_k = 0`` exactly, and ``-g_i`` along the contact plane's normal).

Where numba is installed, the pure forces, the planar wrench and the FORCE_CLOSURE squeeze run
compiled first, one row at a time (`numba_kernel.certify_3d`, `certify_2d`: the same candidates and
float operations, the same proof), for a batch and for `closure.check`'s one row (`one_row`); the
numpy stages take the rows they decline, and everything with kernel="numpy" or without numba.

Acceptance: every claim the certificate makes is evaluated in float arithmetic with a proved
absolute error bound (`closure.batch.driver.F`, the batch kernels' model: 2^-52 relative per
operation, products with the propagated bounds and the underflow term ETA; constants in
`closure.exact.roundoff`) from the input floats and the candidate's floats, which are the exact
certificate numbers; a sign is taken only where ``|v| > e``. A row whose claims are not all
proved (overflow, underflow, marginal or degenerate grasps, poor candidates) is declined, never
emitted. The checks are exactly those of `closure.checker.claims`: f.n > 0 and
``|n|^2 |f|^2 - (1+mu^2)(f.n)^2 < 0`` (closed: >= 0, <= 0 for EQUILIBRIUM), and for the wrench
``h.n > 0`` and ``mu^2 |n|^2 |h|^2 - (1+mu^2)(h.n)^2 < 0``. Internal-force identities and a
nonzero wrench hold by construction (checked exactly where cheap). Nothing about the grasp's
geometry is assumed beyond what the verdict says: a collinear or coincident grasp's wrench is
kept if it is proved like any other. Not tried: forces at a frictionless contact (FORCE_CLOSURE
and EQUILIBRIUM rows with some mu = 0) and 2-D equilibria.
"""

from __future__ import annotations

import contextlib
import gc
import math
import threading
from itertools import combinations

import numpy as np

from closure.batch.driver import F
from closure.checker.format import FORMAT
from closure.core.certificate import rational_str
from closure.core.cone import cone_form
from closure.core.internal_force import PAIR
from closure.exact.roundoff import BATCH_SAFETY as SAFETY
from closure.exact.roundoff import ETA, U2
from closure.exact.vector import cross3, dot
from closure.verdict import Verdict

__all__ = ["certificates", "certificate_of", "wrench_proved", "forces_proved", "BITS"]

FC, EQ, NO = int(Verdict.FORCE_CLOSURE), int(Verdict.EQUILIBRIUM), int(Verdict.NO_EQUILIBRIUM)
#: candidates are rounded to this many significant bits (short certificates, cheap to verify)
BITS = 24
_PAIRS6 = list(combinations(range(6), 2))


# ---- proved float tests (F: values with absolute error bounds) ------------------------------

class SF:
    """`F` for one row: a Python float with its absolute error bound, the same error model
    (2^-52 |v| per operation, products with the propagated bounds and ETA), without numpy's
    per-call cost (`closure.check` builds one certificate at a time)."""

    __slots__ = ("v", "e")

    def __init__(self, v, e=0.0):
        self.v = v
        self.e = e

    def __add__(self, o):
        v = self.v + o.v
        return SF(v, self.e + o.e + U2 * abs(v))

    def __sub__(self, o):
        v = self.v - o.v
        return SF(v, self.e + o.e + U2 * abs(v))

    def __neg__(self):
        return SF(-self.v, self.e)

    def __mul__(self, o):
        v = self.v * o.v  # Python floats overflow to inf (never raise) in + - *
        return SF(v, abs(self.v) * o.e + abs(o.v) * self.e + self.e * o.e + U2 * abs(v) + ETA)

    def sign(self):
        v, e = self.v, self.e
        ok = math.isfinite(v) and math.isfinite(e) and abs(v) > e * SAFETY
        return (v > 0) - (v < 0), ok


def _F(a):
    """A float array (n,) as an exact value with error 0: `SF` for one row, else `F`."""
    if len(a) == 1:
        return SF(float(a[0]))
    return F(np.ascontiguousarray(a, dtype=np.float64))


def _Fs(a):
    """The columns of a (n, k) float array as exact values (error 0)."""
    return [_F(a[:, t]) for t in range(a.shape[1])]


def _pos(x: F):
    s, ok = x.sign()
    return ok & (s > 0)


def _neg(x: F):
    s, ok = x.sign()
    return ok & (s < 0)


def _moment(wt, c, d):
    """w_t x c (3-D) or w_t perp(c) = (-t c_1, t c_0) (2-D), as F lists."""
    if d == 2:
        t = wt[0]
        return [-(t * c[1]), t * c[0]]
    return cross3(wt, c)


def wrench_proved(P, N, M, wf, wt):
    """(n,) bool: rows where the wrench is nonzero and h_i = -(w_f + w_t x c_i) is proved in the
    interior of every dual cone (so also in the closed cone, for an EQUILIBRIUM's claim).

    P, N (n, 3, d), M (n, 3), wf (n, d), wt (n, 1) in 2-D or (n, 3): the exact certificate numbers.
    """
    n, _, d = P.shape
    Wf, Wt = _Fs(wf), _Fs(wt)
    ok = np.any(wf != 0, axis=1) | np.any(wt != 0, axis=1)
    one = _F(np.ones(n))
    for i in range(3):
        c, nv = _Fs(P[:, i]), _Fs(N[:, i])
        mu = _F(M[:, i])
        g = [a + b for a, b in zip(Wf, _moment(Wt, c, d))]
        h = [-x for x in g]
        hn = dot(h, nv)
        mm = mu * mu
        q = mm * dot(nv, nv) * dot(h, h) - (one + mm) * (hn * hn)
        ok &= _pos(hn) & _neg(q)
    return ok


def _squeeze_forces_F(P, x):
    """f_i = sum_k x_k M[i][k] (squeeze coordinates, `internal_force.squeeze`) as F lists."""
    d = P.shape[2]
    C = [_Fs(P[:, i]) for i in range(3)]
    X = _Fs(x)
    out = []
    for i in range(3):
        f = None
        for j in range(3):
            if j == i:
                continue
            term = [X[PAIR[(i, j)]] * (C[j][t] - C[i][t]) for t in range(d)]
            f = term if f is None else [a + b for a, b in zip(f, term)]
        out.append(f)
    return out


def forces_proved(N, M, forces):
    """(n,) bool: rows where each f_i (F lists, d components) is proved inside its cone (relative
    interior; the same strict proof serves the closed claim). Needs mu > 0 (checked)."""
    n = N.shape[0]
    one = _F(np.ones(n))
    ok = np.all(M > 0, axis=1)
    for i in range(3):
        nv = _Fs(N[:, i])
        mu = _F(M[:, i])
        fn, q = cone_form(forces[i], nv, one + mu * mu)
        ok &= _pos(fn) & _neg(q)
    return ok


# ---- float candidates ------------------------------------------------------------------------

def _round(x):
    """x rounded to BITS significant bits (zeros, infinities and NaN kept)."""
    m, e = np.frexp(x)
    return np.ldexp(np.rint(np.ldexp(m, BITS)), e - BITS)


def _unit(v):
    with np.errstate(all="ignore"):
        nrm = np.sqrt(sum(v[..., t] ** 2 for t in range(v.shape[-1])))
        return v / nrm[..., None]


def _cross(a, b):
    return np.stack([a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1],
                     a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
                     a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]], axis=-1)


def _dot(a, b):
    return sum(a[..., t] * b[..., t] for t in range(a.shape[-1]))


def _lsq_wrench(P, U, wgt):
    """The wrench minimising sum_i wgt_i |h_i - U_i|^2, h_i = -(w_f + w_t x c_i) (floats)."""
    n, _, d = P.shape
    W = wgt[:, 0] + wgt[:, 1] + wgt[:, 2]
    cbar = sum(wgt[:, i, None] * P[:, i] for i in range(3)) / W[:, None]
    ubar = sum(wgt[:, i, None] * U[:, i] for i in range(3)) / W[:, None]
    D = P - cbar[:, None, :]
    Mres = U - ubar[:, None, :]
    # v = w_f + w_t x cbar = -ubar; w_t solves the weighted normal equations of the moment part
    if d == 2:
        # g_i = v + t perp(d_i); minimise sum wgt |t perp(d_i) + m_i|^2
        perp = np.stack([-D[..., 1], D[..., 0]], axis=-1)
        num = sum(wgt[:, i] * _dot(perp[:, i], Mres[:, i]) for i in range(3))
        den = sum(wgt[:, i] * _dot(D[:, i], D[:, i]) for i in range(3))
        t = -num / den
        v = -ubar
        wf = v - t[:, None] * np.stack([-cbar[:, 1], cbar[:, 0]], axis=-1)
        return wf, t[:, None]
    # minimise sum wgt |m_i - [d_i]x w|^2: A w = b, A = sum wgt (|d|^2 I - d d^T), b = sum wgt m_i x d_i
    A = np.zeros((n, 3, 3))
    b = np.zeros((n, 3))
    for i in range(3):
        di, w = D[:, i], wgt[:, i]
        dd = _dot(di, di)
        for r in range(3):
            for s in range(3):
                A[:, r, s] += w * ((dd if r == s else 0.0) - di[:, r] * di[:, s])
        b += w[:, None] * _cross(Mres[:, i], di)
    adj = np.stack([_cross(A[:, 1], A[:, 2]), _cross(A[:, 2], A[:, 0]), _cross(A[:, 0], A[:, 1])], axis=-1)
    det = _dot(A[:, 0], adj[:, :, 0])
    wt = sum(adj[:, :, r] * b[:, r, None] for r in range(3)) / det[:, None]
    v = -ubar
    wf = v - _cross(wt, cbar)
    return wf, wt


def _dual_margin(P, N, M, wf, wt):
    """(n, 3) plain-float margins of h_i in the dual cones, > 0 inside: the screen before the proof
    and the weights of `_least_squares`, never a proof."""
    d = P.shape[2]
    out = np.empty(M.shape)
    for i in range(3):
        c = P[:, i]
        mom = (np.stack([-wt[:, 0] * c[:, 1], wt[:, 0] * c[:, 0]], axis=-1) if d == 2 else _cross(wt, c))
        h = -(wf + mom)
        u = _unit(N[:, i])
        hn = _dot(h, u)
        tang = np.sqrt(np.maximum(_dot(h, h) - hn * hn, 0.0))
        out[:, i] = (hn - M[:, i] * tang) / np.sqrt(np.maximum(_dot(h, h), 1e-300))
    return out


def _pure_forces(P, N, M):
    """Pure forces (torque 0): minus the sum of the unit normals, of each pair of them, and the centre
    of their spherical triangle (3-D). Most random grasps without equilibrium have one."""
    n, _, d = P.shape
    U = _unit(N)
    zt = np.zeros((n, 1 if d == 2 else 3))
    yield -(U[:, 0] + U[:, 1] + U[:, 2]), zt
    for i, j in ((0, 1), (0, 2), (1, 2)):
        yield -(U[:, i] + U[:, j]), zt
    if d == 3:
        cc = _cross(U[:, 1] - U[:, 0], U[:, 2] - U[:, 0])
        sg = np.where(_dot(cc, U[:, 0]) < 0, -1.0, 1.0)
        yield -cc * sg[:, None], zt


def _planar(P, N, M):
    yield _planar_lift(P, N, M) if P.shape[2] == 3 else _planar_2d(P, N, M)


def _least_squares(P, N, M):
    """Wrenches fitting h_i to the unit normals, reweighted towards the contacts that fail."""
    U = _unit(N)
    wgt = np.ones(M.shape)
    for _ in range(4):
        wf, wt = _lsq_wrench(P, U, wgt)
        yield wf, wt
        wgt = wgt * np.where(_dual_margin(P, N, M, wf, wt) > 0.05, 1.0, 4.0)


#: the candidate builders, cheapest first; each is run on the rows still without a certificate
STAGES = (_pure_forces, _planar, _least_squares)


def _planar_lift(P, N, M):
    """The scalar path's dual wrench in floats (`closure.core.wrench`): a planar wrench (p, q, tau)
    strictly inside the rows of the wedges' edges, lifted out of the contact plane per contact
    (the parabola's vertex for a wedge, far on the cone's side for a cone the plane misses)."""
    c0 = P[:, 0]
    u0, v0 = P[:, 1] - c0, P[:, 2] - c0
    nu = _cross(u0, v0)
    rows, kinds = [], []
    for i in range(3):
        j, k = [t for t in range(3) if t != i]
        u, v = P[:, j] - P[:, i], P[:, k] - P[:, i]
        nv, mu = N[:, i], M[:, i]
        w = 1 + mu * mu
        nn = _dot(nv, nv)
        un, vn = _dot(u, nv), _dot(v, nv)
        A = nn * _dot(u, u) - w * un * un
        B = nn * _dot(u, v) - w * un * vn
        C = nn * _dot(v, v) - w * vn * vn
        D = B * B - A * C
        kinds.append(D > 0)
        r = np.sqrt(np.maximum(D, 0.0))
        di = P[:, i] - c0
        for L1 in (B - r, B + r):  # the edge y with (A, L1) . y = 0
            e = L1[:, None] * u - A[:, None] * v
            e = e * np.where(_dot(e, nv) < 0, -1.0, 1.0)[:, None]
            e = _unit(e)
            row = np.stack([-_dot(u0, e), -_dot(v0, e), -_dot(_cross(di, e), nu)], axis=-1)
            rows.append(np.where((D > 0)[:, None], row, 0.0))
    R = np.stack(rows, axis=1)
    R = R / np.maximum(np.max(np.abs(R), axis=2, keepdims=True), 1e-300)
    x = _point_test_x(R)
    # two rows or fewer (one wedge): their normalised sum is inside
    few = (kinds[0].astype(int) + kinds[1] + kinds[2]) <= 1
    x = np.where(few[:, None], sum(R[:, r] for r in range(6)), x)  # written out: a fixed order
    p, q, tau = x[:, 0], x[:, 1], x[:, 2]
    wf = p[:, None] * u0 + q[:, None] * v0
    wtq = tau[:, None] * nu
    nunu = _dot(nu, nu)
    s = []
    for i in range(3):
        nv, mu = N[:, i], M[:, i]
        h0 = -(wf + _cross(wtq, P[:, i] - c0))
        mm, w, nn = mu * mu, 1 + mu * mu, _dot(nv, nv)
        hn, vn = _dot(h0, nv), _dot(nu, nv)
        a = mm * nn * nunu - w * vn * vn
        b = -2 * mm * nn * _dot(h0, nu) + 2 * w * hn * vn
        cq = mm * nn * _dot(h0, h0) - w * hn * hn
        vertex = -b / (2 * a)
        # a cone the plane misses: h = h0 - s nu with s far on the side where h.n > 0, beyond q's roots
        side = np.where(vn > 0, -1.0, 1.0)
        disc = np.sqrt(np.maximum(b * b - 4 * a * cq, 0.0))
        roots = np.stack([(-b - disc) / (2 * a), (-b + disc) / (2 * a), hn / vn], axis=-1)
        m = np.max(roots * side[:, None], axis=1)
        base = np.sqrt(_dot(h0, h0) / nunu)
        far = side * (2 * np.maximum(m, 0.0) + np.where(base > 0, base, 1.0))  # h0 = 0: any s on that side
        s.append(np.where(kinds[i], vertex, far))
    lam, al, be = s[0], s[2] - s[0], s[0] - s[1]
    wf3 = wf + lam[:, None] * nu
    wt3 = wtq + al[:, None] * u0 + be[:, None] * v0
    return wf3 - _cross(wt3, c0), wt3


def _planar_2d(P, N, M):
    """The scalar path's 2-D dual wrench in floats: (w_f, w_t) about c_0 strictly inside the rows
    ``[-e, -(d x e)]`` of every cone edge e (`closure.core.wrench.dual_rows_2d`), moved to the origin."""
    c0 = P[:, 0]
    rows = []
    for i in range(3):
        nv, mu = _unit(N[:, i]), M[:, i]
        perp = np.stack([-nv[:, 1], nv[:, 0]], axis=-1)
        di = P[:, i] - c0
        for sg in (-1.0, 1.0):
            e = nv + (sg * mu)[:, None] * perp
            rows.append(np.stack([-e[:, 0], -e[:, 1], -(di[:, 0] * e[:, 1] - di[:, 1] * e[:, 0])], axis=-1))
    R = np.stack(rows, axis=1)
    R = R / np.maximum(np.max(np.abs(R), axis=2, keepdims=True), 1e-300)
    x = _point_test_x(R)
    wt = x[:, 2]
    wf = np.stack([x[:, 0] + wt * c0[:, 1], x[:, 1] - wt * c0[:, 0]], axis=-1)
    return wf, wt[:, None]


_PA = np.array([a for a, _ in _PAIRS6])
_PB = np.array([b for _, b in _PAIRS6])
#: (15, 6): True where row r generates candidate p (it is zero there by construction)
_GEN = np.zeros((15, 6), dtype=bool)
_GEN[np.arange(15), _PA] = True
_GEN[np.arange(15), _PB] = True


def _point_test_x(H):
    """The float point test on 6 rows H (n, 6, 3): the sum of the normalised passing candidates
    (all 15 candidates at once; the sum written out in a fixed order)."""
    X = _cross(H[:, _PA], H[:, _PB])  # (n, 15, 3)
    V = sum(H[:, None, :, k] * X[:, :, None, k] for k in range(3))  # (n, 15, 6)
    V[:, _GEN] = 0.0
    plus = np.all(V >= 0, axis=2)
    minus = np.all(V <= 0, axis=2)
    o = np.where(plus, 1.0, np.where(minus, -1.0, 0.0))
    m = np.max(np.abs(X), axis=2)
    with np.errstate(all="ignore"):
        C = np.nan_to_num(X * (o / np.where(m > 0, m, np.inf))[:, :, None])
    x = C[:, 0]
    for p in range(1, 15):
        x = x + C[:, p]
    return x


def _embed(L0, L1, i):
    j, k = [t for t in range(3) if t != i]
    out = np.zeros(L0.shape + (3,))
    out[..., PAIR[(i, j)]] = L0
    out[..., PAIR[(i, k)]] = L1
    return out


def _fc_rows(P, N, M):
    """The six edge rows of the planar cones in squeeze coordinates (floats, n x 6 x 3)."""
    n, _, d = P.shape
    rows = []
    for i in range(3):
        j, k = [t for t in range(3) if t != i]
        dj, dk = P[:, j] - P[:, i], P[:, k] - P[:, i]
        nv, mu = N[:, i], M[:, i]
        if d == 2:
            nx, ny = nv[:, 0], nv[:, 1]
            for al in (np.stack([mu * nx + ny, mu * ny - nx], axis=-1),
                       np.stack([mu * nx - ny, mu * ny + nx], axis=-1)):  # mu n -+ perp(n), as the kernel
                rows.append(_embed(_dot(al, dj), _dot(al, dk), i))
            continue
        w = 1 + mu * mu
        nn = _dot(nv, nv)
        un, vn = _dot(dj, nv), _dot(dk, nv)
        uu, vv, uv = _dot(dj, dj), _dot(dk, dk), _dot(dj, dk)
        A = nn * uu - w * un * un
        B = nn * uv - w * un * vn
        C = nn * vv - w * vn * vn
        r = np.sqrt(np.maximum(B * B - A * C, 0.0))
        yn = (vv * un - uv * vn, uu * vn - uv * un)
        for L1 in (B - r, B + r):
            sg = np.where(A * yn[0] + L1 * yn[1] < 0, -1.0, 1.0)
            rows.append(_embed(A * sg, L1 * sg, i))
    return np.stack(rows, axis=1)


# ---- exact certificate numbers ------------------------------------------------------------------

def _strs(values) -> list:
    """The canonical rational strings of floats (as `rational_str(Fraction(x))`: float.as_integer_ratio
    is exact and in lowest terms)."""
    return [str(p) if q == 1 else f"{p}/{q}" for p, q in map(float.as_integer_ratio, values)]


def _dyadic_str(v: int, k: int) -> str:
    """The canonical string of v / 2^k (k >= 0)."""
    if v == 0:
        return "0"
    t = min(k, (v & -v).bit_length() - 1)
    v >>= t
    k -= t
    if v.bit_length() > 2000 or k > 2000:  # beyond the int-string limit's reach: written in pieces
        return rational_str(v) if k == 0 else rational_str(v) + "/" + rational_str(1 << k)
    return str(v) if k == 0 else f"{v}/{1 << k}"


def _ints(values):
    """Floats as (integers V, k) with values = V / 2^k exactly (k >= 0)."""
    ratios = [float(x).as_integer_ratio() for x in values]
    k = max(q.bit_length() - 1 for _, q in ratios)
    return [p << (k - q.bit_length() + 1) for p, q in ratios], k


def _exact_squeeze(p, x):
    """Exact forces (rational strings) f_i = sum_k x_k M[i][k] for one row: points p (3 x d floats),
    squeeze coordinates x (3 floats); integer arithmetic over a power-of-two denominator."""
    d = len(p[0])
    C, kc = _ints([v for row in p for v in row])
    X, kx = _ints(x)
    C = [C[i * d:(i + 1) * d] for i in range(3)]
    out = []
    for i in range(3):
        f = [0] * d
        for j in range(3):
            if j != i:
                a = X[PAIR[(i, j)]]
                f = [f[t] + a * (C[j][t] - C[i][t]) for t in range(d)]
        out.append([_dyadic_str(v, kc + kx) for v in f])
    return out


# ---- the batch --------------------------------------------------------------------------------------

_GC_LOCK = threading.Lock()
_GC_STATE = {"depth": 0, "was": True}


@contextlib.contextmanager
def _gc_paused():
    """The cyclic garbage collector off while the certificates are built: they are many small acyclic
    dicts and lists that all survive, and each collection would walk every one made so far (a third
    of the time on 10^5 rows). Nested and concurrent calls share one pause (a lock and a depth
    count): the first to enter records whether it was on, the last to leave restores that."""
    with _GC_LOCK:
        if _GC_STATE["depth"] == 0:
            _GC_STATE["was"] = gc.isenabled()
            gc.disable()
        _GC_STATE["depth"] += 1
    try:
        yield
    finally:
        with _GC_LOCK:
            _GC_STATE["depth"] -= 1
            if _GC_STATE["depth"] == 0 and _GC_STATE["was"]:
                gc.enable()


def certificates(P, N, M, codes, kinds=(FC, EQ, NO), kernel="auto") -> list:
    """One certificate dict or None per row (see the module docstring). P, N (n, 3, d); M one value,
    (n,) one per grasp or (n, 3) one per contact; codes: the rows' verdict codes (exact). kinds: the
    verdicts to try. kernel: "auto" (the compiled `numba_kernel.certify_3d` / `certify_2d` first where numba is
    installed, the numpy stages for the rows it declines) or "numpy" (numpy alone, the reference)."""
    P = np.asarray(P, dtype=np.float64)
    N = np.asarray(N, dtype=np.float64)
    M = np.asarray(M, dtype=np.float64)
    if M.ndim == 1 and len(M) == len(P):  # one per grasp (as check_batch reads it), not one per contact
        M = M[:, None]
    if not (M.ndim == 0 or M.shape == (len(P), 1) or M.shape == P.shape[:2]):
        from closure.errors import InvalidArgument

        raise InvalidArgument(f"mu has shape {M.shape}: give one value, one per grasp ({len(P)},) or one per "
                              f"contact {P.shape[:2]}")
    M = np.broadcast_to(M, P.shape[:2])
    codes = np.asarray(codes)
    n, _, d = P.shape
    out = [None] * n
    with np.errstate(all="ignore"), _gc_paused():
        finite = np.isfinite(P).all(axis=(1, 2)) & np.isfinite(N).all(axis=(1, 2)) & np.isfinite(M).all(axis=1)
        want = finite & np.isin(codes, [k for k in kinds if k != EQ])
        first = 0  # the first numpy stage of NO_EQUILIBRIUM rows
        if kernel != "numpy" and want.any() and _certify(d) is not None:
            _compiled(P, N, M, codes, np.flatnonzero(want), out)
            first = COMPILED_STAGES
        left = np.array([c is None for c in out], dtype=bool)
        if NO in kinds:
            _no_rows(P, N, M, np.flatnonzero((codes == NO) & finite & left), out, first)
        if FC in kinds and not first:  # the compiled `_fc_proof` is `_fc` itself
            _fc(P, N, M, np.flatnonzero((codes == FC) & finite & np.all(M > 0, axis=1)), out)
        if EQ in kinds and d == 3:
            _eq_3d(P, N, M, np.flatnonzero((codes == EQ) & finite), out)
    return out


#: the numpy stages (`STAGES`) that `numba_kernel.certify_3d` / `certify_2d` run compiled: pure forces and
#: the planar wrench
COMPILED_STAGES = 2
_KERNEL: list = []  # [(certify_2d, certify_3d) or None], set on first use
NOTE = "closure: compiling the float certificates' kernel for {d}-D grasps, once, about {s} seconds...\n"


def _certify(d):
    """`numba_kernel.certify_3d` or `certify_2d` for dimension d, or None without numba."""
    if not _KERNEL:
        try:
            from closure.batch import numba_kernel as nb
        except ImportError:  # numba not installed: the numpy stages serve
            _KERNEL.append(None)
        else:
            from closure.batch.driver import _refresh_stale_cache

            _refresh_stale_cache(nb)
            _KERNEL.append((nb.certify_2d, nb.certify_3d))
    return None if _KERNEL[0] is None else _KERNEL[0][d - 2]


def _run_compiled(P, N, M, codes):
    """certify_3d / certify_2d on C-contiguous float64 P, N (n, 3, d), M (n, 3) and int8 codes (n,):
    (found, vals), the one argument type they are compiled for (`closure.batch.driver._chunk`)."""
    d = P.shape[2]
    fn = _KERNEL[0][d - 2]
    n = len(P)
    found, vals = np.zeros(n, dtype=np.int8), np.zeros((n, 6))
    args = (P, N, M, codes, found, vals)
    if d not in _SAID:
        _SAID.add(d)
        from closure.batch.driver import _cache_is_cold, _noted

        if not _noted and not fn.signatures and _cache_is_cold(fn, args):  # one note per process
            import sys

            _noted.add("certificates")
            sys.stderr.write(NOTE.format(d=d, s=COMPILE_SECONDS))
            sys.stderr.flush()
    from closure.batch.driver import _on_threads

    _on_threads(fn, args, n)
    return found, vals


_SAID: set = set()  # the dimensions whose compile note this process has considered
#: what the note says (CPU time from an empty cache, docs/design.md, section "Certificates", "The float path")
COMPILE_SECONDS = "15-20"


def _compiled(P, N, M, codes, rows, out):
    """The certificates `numba_kernel.certify_3d` / `certify_2d` prove for the given rows, into out."""
    d = P.shape[2]
    c = np.ascontiguousarray(codes[rows], dtype=np.int8)
    found, vals = _run_compiled(*(np.ascontiguousarray(a[rows]) for a in (P, N, M)), c)
    got = found > 0
    no = np.flatnonzero(got & (c == NO))
    _emit_wrenches(out, d, rows[no], vals[no, :d], vals[no, d:d + (1 if d == 2 else 3)])
    p = P[rows]
    for k in np.flatnonzero(got & (c == FC)).tolist():
        out[int(rows[k])] = {"format": FORMAT, "verdict": "FORCE_CLOSURE", "dimension": d,
                             "internal_force": _exact_squeeze(p[k].tolist(), vals[k, :3].tolist())}


def one_row(P, N, M, v):
    """The compiled float certificate of one row, or None (`closure.check`'s fast path): P, N (1, 3, d),
    M (1, 3) C-contiguous writable float64 (fresh copies: a Grasp's arrays are read-only and may be
    Fortran-ordered, and each layout would compile a specialisation of its own), v its verdict code
    (NO or FC)."""
    if _certify(P.shape[2]) is None:
        return None
    found, vals = _run_compiled(P, N, M, np.full(1, v, dtype=np.int8))
    if not found[0]:
        return None
    d = P.shape[2]
    w = vals[0].tolist()
    if v == FC:
        return {"format": FORMAT, "verdict": "FORCE_CLOSURE", "dimension": d,
                "internal_force": _exact_squeeze(P[0].tolist(), w[:3])}
    strs = _strs(w[:d + (1 if d == 2 else 3)])
    return {"format": FORMAT, "verdict": "NO_EQUILIBRIUM", "dimension": d,
            "wrench": {"force": strs[:d], "torque": strs[d] if d == 2 else strs[d:]}}


def _no_rows(P, N, M, rows, out, first=0):
    if not len(rows):
        return
    d = P.shape[2]
    p, nv, mu = P[rows], N[rows], M[rows]
    todo = np.arange(len(rows))
    for stage in STAGES[first:]:
        # the stage's candidates for its rows, rounded and screened in plain floats all at once
        # (one numpy call for all of them: one row at a time, numpy's cost per call dominates)
        cands = list(stage(p[todo], nv[todo], mu[todo]))
        K, m = len(cands), len(todo)
        WF = _round(np.concatenate([c[0] for c in cands]))
        WT = _round(np.concatenate([c[1] for c in cands]))
        rep = np.tile(todo, K)
        inside = np.all(_dual_margin(p[rep], nv[rep], mu[rep], WF, WT) > 0, axis=1).reshape(K, m)
        open_ = np.ones(m, dtype=bool)
        for k in range(K):
            try_ = open_ & inside[k]
            if not try_.any():
                continue
            idx = np.flatnonzero(try_)
            wf, wt = WF[k * m + idx], WT[k * m + idx]
            r = todo[idx]
            good = wrench_proved(p[r], nv[r], mu[r], wf, wt)
            _emit_wrenches(out, d, rows[r[good]], wf[good], wt[good])
            open_[idx[good]] = False
        todo = todo[open_]
        if not len(todo):
            return


def _emit_wrenches(out, d, rows, wf, wt):
    if not len(rows):
        return
    nf = d
    w = nf + wt.shape[1]
    strs = _strs(np.concatenate([wf, wt], axis=1).ravel().tolist())
    for r, k in enumerate(rows.tolist()):
        a = strs[r * w:(r + 1) * w]
        out[k] = {"format": FORMAT, "verdict": "NO_EQUILIBRIUM", "dimension": d,
                  "wrench": {"force": a[:nf], "torque": a[nf] if d == 2 else a[nf:]}}


def _fc(P, N, M, rows, out):
    if not len(rows):
        return
    p, nv, mu = P[rows], N[rows], M[rows]
    H = _fc_rows(p, nv, mu)
    x = _round(_point_test_x(H))
    good = np.all(np.isfinite(x), axis=1) & np.any(x != 0, axis=1)
    x = np.where(good[:, None], x, 0.0)
    good &= forces_proved(nv, mu, _squeeze_forces_F(p, x))
    d = P.shape[2]
    for k in np.flatnonzero(good).tolist():
        out[int(rows[k])] = {"format": FORMAT, "verdict": "FORCE_CLOSURE", "dimension": d,
                             "internal_force": _exact_squeeze(p[k].tolist(), x[k].tolist())}


def _eq_3d(P, N, M, rows, out):
    """The squeeze between j and k with f_i = 0, and the torque about the line c_j c_k."""
    todo = np.asarray(rows)
    for i in range(3):
        if not len(todo):
            return
        j, k = [t for t in range(3) if t != i]
        p, nv, mu = P[todo], N[todo], M[todo]
        dvec = p[:, k] - p[:, j]  # rounded: only to choose signs; the F tests use the exact difference
        s = np.where(_dot(dvec, nv[:, j]) < 0, -1.0, 1.0)
        nu = _cross(dvec, p[:, i] - p[:, j])
        t = np.where(_dot(nu, nv[:, i]) > 0, -1.0, 1.0)  # h_i = -t d x (c_i - c_j) points along n_i
        Cj, Ck, Ci = _Fs(p[:, j]), _Fs(p[:, k]), _Fs(p[:, i])
        D = [a - b for a, b in zip(Ck, Cj)]
        S, T = _F(s), _F(t)
        fj = [S * x for x in D]
        fk = [-(S * x) for x in D]
        n_ = len(todo)
        one = _F(np.ones(n_))
        good = np.all(mu > 0, axis=1) & np.any(p[:, k] != p[:, j], axis=1)
        for f, c in ((fj, j), (fk, k)):
            fn, q = cone_form(f, _Fs(nv[:, c]), one + _F(mu[:, c]) * _F(mu[:, c]))
            good &= _pos(fn) & _neg(q)
        # h_i = -(w_f + w_t x c_i) = -t d x (c_i - c_j)
        h = [-(T * x) for x in cross3(D, [a - b for a, b in zip(Ci, Cj)])]
        ni = _Fs(nv[:, i])
        hn = dot(h, ni)
        mm = _F(mu[:, i]) * _F(mu[:, i])
        q = mm * dot(ni, ni) * dot(h, h) - (one + mm) * (hn * hn)
        good &= _pos(hn) & _neg(q)
        for r in np.flatnonzero(good).tolist():
            out[int(todo[r])] = _eq_cert(p[r].tolist(), i, j, k, int(s[r]), int(t[r]))
        todo = todo[~good]


def _eq_cert(p, i, j, k, s, t):
    """The equilibrium certificate of one row (see `_eq_3d`), in integers over a power of two."""
    C, kc = _ints([v for row in p for v in row])
    C = [C[0:3], C[3:6], C[6:9]]
    D = [a - b for a, b in zip(C[k], C[j])]
    f = [[0] * 3 for _ in range(3)]
    f[j] = [s * x for x in D]
    f[k] = [-s * x for x in D]
    wt = [t * x for x in D]
    wf = [-x for x in cross3(wt, C[j])]  # over 2^(2 kc)
    return {"format": FORMAT, "verdict": "EQUILIBRIUM", "dimension": 3,
            "internal_force": [[_dyadic_str(v, kc) for v in row] for row in f],
            "wrench": {"force": [_dyadic_str(v, 2 * kc) for v in wf], "torque": [_dyadic_str(v, kc) for v in wt]}}


def certificate_of(grasp, verdict):
    """The fast certificate of one `closure.Grasp` with its (exact) verdict, or None (`closure.check`):
    the compiled `certify_3d` / `certify_2d` first (`one_row`) if this process has loaded them already
    (`closure.check_once` must not load numba for one grasp), then the numpy stages."""
    v = int(verdict)
    if v not in (FC, EQ, NO):
        return None
    P, N = grasp.points[None], grasp.normals[None]
    M = np.broadcast_to(grasp.mu, (3,))[None]
    if v != EQ and _KERNEL and _KERNEL[0] is not None:
        cert = one_row(*(np.array(a, dtype=np.float64, order="C") for a in (P, N, M)), v)
        if cert is not None:
            return cert
    return certificates(P, N, M, np.array([v]), kernel="numpy")[0]
