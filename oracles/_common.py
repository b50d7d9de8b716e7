"""What every oracle shares: input, friction-cone edges, wrenches, certification.

Every function takes k contacts (``Prepared.k``, whatever `closure.contact.as_grasp`
accepts): the oracles are n-contact methods; nothing here assumes three.

Wrenches are taken about the contacts' centroid with torques divided by a
length scale (the largest distance of a contact from the centroid), so the
numbers an oracle compares with its tolerance band do not depend on where
the object sits or how big it is. Both choices are recorded in `settings`.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np

from closure.contact import as_grasp
from closure.errors import InvalidArgument
from closure.result import Result
from closure.verdict import Verdict
from closure.verify import verify

__all__ = ["prepare", "unit_rows", "cone_edges", "wrench_rows", "result", "certify_forces", "certify_wrench", "option",
           "span_rank", "SPAN_RANK_TOL", "FLAT_SPAN"]


def _sq_norms(a):
    """Squared row lengths of a (k, d) array, summed in a fixed order with elementwise
    operations (no BLAS, no reduction whose order depends on the CPU)."""
    out = a[:, 0] * a[:, 0]
    for j in range(1, a.shape[1]):
        out = out + a[:, j] * a[:, j]
    return out


def _exponent(a) -> int:
    """e with max |a| in [2^(e-1), 2^e) (0 for an all-zero a): scaling by 2^-e is exact."""
    top = float(np.max(np.abs(a)))
    return math.frexp(top)[1] if top > 0 else 0


def unit_rows(a):
    """Rows of a scaled to unit length; nonzero rows of any finite size.

    Each row is first scaled by a power of two (exact) so its largest entry
    is in [1/2, 1): squaring then neither overflows nor underflows to zero
    (``np.linalg.norm`` of (0, 1e-184) is 0), and the length is summed
    elementwise (`_sq_norms`), which rounds the same way on every CPU.
    """
    a = np.asarray(a, dtype=float)
    _, e = np.frexp(np.max(np.abs(a), axis=1))
    s = np.ldexp(a, -e[:, None])
    return s / np.sqrt(_sq_norms(s))[:, None]


def _cross(c, f):
    """c x f for a (d,) c and f of shape (d,) or (k, d), without BLAS, so every CPU rounds it alike.

    2-D: the scalar c0 f1 - c1 f0, shape (1,) or (k, 1).
    """
    f = np.asarray(f, dtype=float)
    x = f[..., 0], f[..., 1]
    if len(c) == 2:
        return np.stack([c[0] * x[1] - c[1] * x[0]], axis=-1)
    z = f[..., 2]
    return np.stack([c[1] * z - c[2] * x[1], c[2] * x[0] - c[0] * z, c[0] * x[1] - c[1] * x[0]], axis=-1)


class Prepared:
    """A validated grasp in the oracles' frame.

    ``units`` are the unit normals; torques are taken about the contacts'
    centroid and divided by their largest distance from it. The points are
    first scaled by a power of two (exact) so that centroid and distances
    neither overflow nor underflow; ``origin`` and ``length`` are reported
    in the caller's units (inf if they do not fit a float).
    """

    __slots__ = ("grasp", "dim", "k", "units", "origin", "length", "_rel")

    def __init__(self, grasp):
        self.grasp = grasp
        self.dim = grasp.dim
        self.k = int(grasp.points.shape[0])  # number of contacts
        self.units = unit_rows(grasp.normals)
        p = np.asarray(grasp.points, dtype=float)
        k = _exponent(p)
        ps = np.ldexp(p, -k)  # |ps| < 1: the centroid and differences cannot overflow
        o = ps.mean(axis=0)
        rel = ps - o
        j = _exponent(rel)
        rel = np.ldexp(rel, -j)  # the largest difference in [1/2, 1): squares cannot underflow to 0
        r = float(np.sqrt(np.max(_sq_norms(rel))))
        if not r > 0:  # one point: every torque is zero whatever the length
            r, j = 1.0, 0
        self._rel = rel / r  # (k, d): (c_i - origin) / length
        with np.errstate(over="ignore"):
            self.origin = np.ldexp(o, k)
            self.length = float(np.ldexp(r, k + j))

    @property
    def moment_dim(self):
        return 1 if self.dim == 2 else 3

    def torque(self, i, f):
        """(c_i - origin) x f / length for f (d,) or (k, d), without BLAS."""
        return _cross(self._rel[i], f)

    def torque_rows(self, i):
        """(moment_dim, dim) matrix M with M f = (c_i - origin) x f / length."""
        c = self._rel[i]
        if self.dim == 2:
            return np.array([[-c[1], c[0]]])
        return np.array([[0.0, -c[2], c[1]], [c[2], 0.0, -c[0]], [-c[1], c[0], 0.0]])

    def frame(self, i):
        """Unit tangent vectors at contact i (rows), orthogonal to the unit normal.

        2-D: t = (-n1, n0), exactly perpendicular. 3-D: (t1, t2) with
        t2 = n x t1, a right-handed frame (t1 x t2 = n).
        """
        nh = self.units[i]
        if self.dim == 2:
            return np.array([[-nh[1], nh[0]]])
        k = int(np.argmin(np.abs(nh)))
        e = np.zeros(3)
        e[k] = 1.0
        t1 = unit_rows(_cross(nh, e)[None, :])[0]
        return np.array([t1, _cross(nh, t1)])

    def settings(self) -> dict:
        return {"moments_about": "centroid of the contacts", "torque_length": self.length}


def prepare(points, normals, mu) -> Prepared:
    return Prepared(as_grasp(points, normals, mu))


def option(name, value, allowed=None, *, positive=False, integer=False, minimum=None):
    if allowed is not None and value not in allowed:
        raise InvalidArgument(f"{name} is {value!r}: choose one of {', '.join(map(repr, allowed))}")
    if integer and (isinstance(value, bool) or not isinstance(value, (int, np.integer))):
        raise InvalidArgument(f"{name} is {value!r}: give an integer")
    if positive or minimum is not None:
        number = isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool)
        if not number or not math.isfinite(value):
            raise InvalidArgument(f"{name} is {value!r}: give a finite number")
        if positive and value <= 0:
            raise InvalidArgument(f"{name} is {value!r}: it must be > 0")
        if minimum is not None and value < minimum:
            raise InvalidArgument(f"{name} is {value!r}: it must be >= {minimum}")
    return value


def cone_edges(P: Prepared, edges: int, approximation: str, turn: float = 0.0):
    """Edge directions (unit normal plus tangential part) of each contact's cone.

    2-D: exactly the two edges n +- mu perp(n) (no approximation).
    3-D: an m-edge pyramid, inscribed (edges on the cone) or circumscribed
    (edges scaled out by 1 / cos(pi / m), so its facets touch the cone); edge j
    at the angle turn + 2 pi j / m (radians) from t1 towards t2 of `frame`.
    A frictionless contact has the single edge n. One array per contact (k in all).
    """
    out = []
    for i in range(P.k):
        nh, mu = P.units[i], float(P.grasp.mu[i])
        if mu == 0.0:
            out.append(np.array([nh]))
            continue
        T = P.frame(i)
        if P.dim == 2:
            out.append(np.array([nh + mu * T[0], nh - mu * T[0]]))
            continue
        r = mu if approximation == "inner" else mu / math.cos(math.pi / edges)
        ang = turn + 2 * math.pi * np.arange(edges) / edges
        out.append(nh + r * (np.cos(ang)[:, None] * T[0] + np.sin(ang)[:, None] * T[1]))
    return out


def wrench_rows(P: Prepared, edges_per_contact):
    rows, owner = [], []
    for i, E in enumerate(edges_per_contact):
        E = np.asarray(E, dtype=float)
        rows.extend(np.hstack([E, P.torque(i, E)]))
        owner.extend([i] * len(E))
    return np.array(rows), owner


#: Relative singular-value threshold of `span_rank` (``socp.RANK_TOL``, which the socp and lp oracles
#: decide with): an exactly rank-deficient span has relative singular values near 1e-16; 1e-10 leaves
#: six orders for rounding, and a span nearer to flat than that is UNKNOWN (`FLAT_SPAN`), never decided.
SPAN_RANK_TOL = 1e-10
#: the reason of that UNKNOWN
FLAT_SPAN = ("an interior internal force exists but the cones' wrenches span fewer dimensions than the wrench "
             "space to within the rank tolerance: equilibrium if exactly so, possibly force closure if not")


def span_rank(P: Prepared) -> int:
    """Numerical rank of the wrenches the cones span (the whole force space at a frictional
    contact, the normal ray at a frictionless one), relative to `SPAN_RANK_TOL`."""
    rows = []
    d = P.dim
    for i in range(P.k):
        basis = [P.units[i]] if float(P.grasp.mu[i]) == 0.0 else list(np.eye(d))
        for f in basis:
            rows.append(np.r_[f, P.torque(i, f)])
    sv = np.linalg.svd(np.array(rows), compute_uv=False)
    return int(np.sum(sv > SPAN_RANK_TOL * sv[0]))


def grasp_matrix(P: Prepared):
    """(D, k d) float grasp map in the oracle's frame (moments about the centroid / length)."""
    d = P.dim
    blocks = [np.vstack([np.eye(d), P.torque_rows(i)]) for i in range(P.k)]
    return np.hstack(blocks)


def result(verdict, method, details, settings, *, reason=None, certificate=None):
    certified = certificate is not None
    return Result(Verdict(verdict), certified, certificate, method, details, settings, reason)


# ---- certification: round the solver's evidence, keep it only if it verifies ----

def _exact_kernel(P: Prepared):
    from closure.exact.vector import nullspace

    c = [[Fraction(float(x)) for x in row] for row in P.grasp.points]
    d, n = P.dim, P.k
    rows = []
    for j in range(d):  # sum of forces
        rows.append([Fraction(int(k % d == j)) for k in range(n * d)])
    if d == 2:
        rows.append([v for i in range(n) for v in (-c[i][1], c[i][0])])
    else:
        for j in range(3):  # j-th moment component of c_i x f_i
            row = []
            for i in range(n):
                ci = c[i]
                m = [[0, -ci[2], ci[1]], [ci[2], 0, -ci[0]], [-ci[1], ci[0], 0]]
                row.extend(Fraction(x) for x in m[j])
            rows.append(row)
    return nullspace(rows, n * d)


def certify_forces(P: Prepared, f, verdict):
    """An FC certificate from float forces f (k, d), projected exactly onto G f = 0."""
    try:
        basis = _exact_kernel(P)
        B = np.array([[float(x) for x in b] for b in basis]).T
        coef, *_ = np.linalg.lstsq(B, np.asarray(f, dtype=float).reshape(-1), rcond=None)
        flat = [sum((Fraction(float(k)) * b[j] for k, b in zip(coef, basis)), Fraction(0)) for j in range(P.k * P.dim)]
    except (ValueError, OverflowError, np.linalg.LinAlgError):
        return None
    d = P.dim
    forces = [[str(flat[i * d + j]) for j in range(d)] for i in range(P.k)]
    cert = {"format": "closure-certificate/1", "verdict": Verdict(verdict).name, "dimension": d,
            "internal_force": forces}
    g = P.grasp
    return cert if verify(g.points, g.normals, g.mu, cert) else None


def certify_wrench(P: Prepared, w, verdict=Verdict.NO_EQUILIBRIUM):
    """A NO_EQUILIBRIUM certificate from a float wrench in the oracle's frame, if it verifies."""
    g = P.grasp
    w = np.asarray(w, dtype=float)
    if not np.all(np.isfinite(w)) or not np.any(w):
        return None
    d = P.dim
    wf, wt = w[:d], w[d:] / P.length
    o = P.origin
    if d == 2:
        wt = float(wt[0])
        wf = wf + wt * np.array([o[1], -o[0]])
        torque = str(Fraction(wt))
    else:
        wf = wf - np.cross(wt, o)
        torque = [str(Fraction(float(x))) for x in wt]
    for sign in (1, -1):
        cert = {"format": "closure-certificate/1", "verdict": Verdict(verdict).name, "dimension": d,
                "wrench": {"force": [str(Fraction(float(sign * x))) for x in wf],
                           "torque": (str(-Fraction(torque)) if sign < 0 else torque) if d == 2
                           else [str(Fraction(float(sign * float(Fraction(x))))) for x in torque]}}
        if verify(g.points, g.normals, g.mu, cert):
            return cert
    return None
