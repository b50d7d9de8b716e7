"""Case generators for differential testing, deterministic in (family, seed, index).

Each family is a function of a *draw* object, so the same code makes cases
from a seeded numpy generator (`case`, `cases`) and hypothesis strategies
that shrink to small exact grasps (`closure.testing.strategies`). Degenerate families
are built exactly: dyadic coordinates, small-integer normals and mu = 1/2, 1,
5/4..., so an exactly marginal case is exactly marginal in floats; then an
exact rigid motion (a signed permutation of the axes and a dyadic
translation) and, where named, an exact power-of-two scaling are applied.

    P, N, M = case("marginal-2d", seed=0, index=7)          # (k, d), (k, d), (k,)
    P, N, M = cases("random-3d", seed=0, start=0, count=1000) # (count, k, d), ...

`FAMILIES[name].doc` says what each family stresses and `FAMILIES[name].contacts` is its k.
The three-contact families are the paper's (and the default campaign's); the families of
k = 2, 4, 5, 6 contacts are named ``<kind>-<d>d-k<k>`` (``antipodal-2d-k2``, ``random-3d-k5``,
``box-k4``, ...) and selected by `family_names` (``closure fuzz --contacts 2,3,4``).
"""

from __future__ import annotations

import math
import zlib
from dataclasses import dataclass
from typing import Callable

import numpy as np

__all__ = ["FAMILIES", "family_names", "case", "cases", "RngDraw", "CONTACT_COUNTS"]

MU10, MU20 = math.tan(math.radians(10)), math.tan(math.radians(20))


class RngDraw:
    """Draws from a numpy Generator (the campaign side)."""

    def __init__(self, rng):
        self.rng = rng

    def integer(self, lo, hi):
        """integer in [lo, hi]"""
        return int(self.rng.integers(lo, hi + 1))

    def choice(self, seq):
        return seq[int(self.rng.integers(0, len(seq)))]

    def normal(self, shape):
        return self.rng.standard_normal(shape)

    def seed(self):
        return int(self.rng.integers(0, 2 ** 32))


@dataclass(frozen=True)
class Family:
    name: str
    dim: int
    doc: str
    make: Callable
    contacts: int = 3  # k: every case of the family has k contacts


FAMILIES: dict = {}
#: the contact counts the k-contact families cover (beside the paper's three)
CONTACT_COUNTS = (2, 4, 5, 6)


def _family(name, dim, doc, contacts=3):
    def deco(fn):
        FAMILIES[name] = Family(name, dim, doc, fn, contacts)
        return fn
    return deco


def family_names(contacts=None):
    """Names of the families, in registration order; with `contacts` (an int or a collection of
    ints), only those whose cases have that many contacts. ``family_names((3,))`` is the default
    campaign's list."""
    if contacts is None:
        return list(FAMILIES)
    want = {int(contacts)} if isinstance(contacts, (int, np.integer)) else {int(c) for c in contacts}
    return [n for n, f in FAMILIES.items() if f.contacts in want]


# ---- exact building blocks -------------------------------------------------------

def _dyadic(draw, lo=-16, hi=16, den=4.0):
    return draw.integer(lo, hi) / den


def _ivec(draw, d, lo=-3, hi=3):
    while True:  # a zero normal is invalid input, not a case: redraw (rare, and exact)
        v = [float(draw.integer(lo, hi)) for _ in range(d)]
        if any(v):
            return v


def _motion(draw, P, N):
    """An exact rigid motion: signed permutation of the axes, then a dyadic translation."""
    d = P.shape[1]
    perm = list(range(d))
    for i in range(d - 1, 0, -1):  # Fisher-Yates with the draw, so it shrinks to the identity
        j = draw.integer(0, i)
        perm[i], perm[j] = perm[j], perm[i]
    signs = np.array([draw.choice([1.0, -1.0]) for _ in range(d)])
    t = np.array([_dyadic(draw) for _ in range(d)])
    return P[:, perm] * signs + t, N[:, perm] * signs


def _perp(v):
    return np.array([-v[1], v[0]])


def _mu3(m):
    return np.full(3, float(m))


# ---- random and surface families ----------------------------------------------------

@_family("random-3d", 3, "generic 3-D grasps: points and normals standard normal, mu in {0.1, 0.5, 1}; "
                         "the bulk of a planner's queries")
def _random3(draw):
    return draw.normal((3, 3)), draw.normal((3, 3)), _mu3(draw.choice([0.1, 0.5, 1.0]))


@_family("random-2d", 2, "generic planar grasps, as random-3d in the plane")
def _random2(draw):
    return draw.normal((3, 2)), draw.normal((3, 2)), _mu3(draw.choice([0.1, 0.5, 1.0]))


def _surface(obj_fn, k=3, cache=None):
    cache = [] if cache is None else cache

    def make(draw):
        if not cache:  # one object per process: building a mesh costs milliseconds
            cache.append(obj_fn())
        P, N, _ = cache[0].sample_grasps(1, np.random.default_rng(draw.seed()), contacts=k)
        return P[0], N[0], np.full(k, float(draw.choice([MU10, MU20, 0.5])))
    return make


def _register_surfaces():
    from closure.testing.objects import Box, Cone, Cylinder, Mesh, Sphere

    def mesh():
        from closure.errors import import_extra

        trimesh = import_extra("trimesh", "the mesh family")
        return Mesh(trimesh.creation.icosphere(subdivisions=1))

    for name, fn, doc in [
        ("box", lambda: Box(3.0), "the paper's cube surface: parallel and orthogonal normals, coplanar contacts"),
        ("cone", lambda: Cone(1.0, slant=math.sqrt(10)), "the paper's cone surface (base and lateral)"),
        ("cylinder", lambda: Cylinder(1.0, 3.0), "cylinder surface: antiparallel cap normals, lateral normals "
                                                 "meeting the axis"),
        ("sphere", lambda: Sphere(1.0), "sphere surface: every normal through the centre (concurrent lines)"),
        ("mesh", mesh, "an 80-face icosphere mesh from trimesh: flat facets, many coplanar pairs"),
    ]:
        FAMILIES[name] = Family(name, 3, doc, _surface(fn))
        _SURFACES.append((name, fn, doc))


_SURFACES: list = []


_register_surfaces()


# ---- degenerate families, built exactly ----------------------------------------------

def _marginal_2d_raw(draw):
    """Contacts 0 and 1 on the x axis; with mu = 1/2 the normals (2, s) and (-2, s') have
    a cone boundary exactly along the segment: the squeeze is exactly marginal."""
    k = draw.integer(1, 8) / 2.0
    P = np.array([[0.0, 0.0], [k, 0.0], [_dyadic(draw), _dyadic(draw)]])
    if P[2, 1] == 0:
        P[2, 1] = 0.25
    N = np.array([[2.0, draw.choice([1.0, -1.0])], [-2.0, draw.choice([1.0, -1.0])], _ivec(draw, 2)])
    return P, N, _mu3(0.5)


@_family("marginal-2d", 2, "exactly marginal planar equilibria: a two-finger squeeze along a cone boundary")
def _marginal2(draw):
    P, N, M = _marginal_2d_raw(draw)
    P, N = _motion(draw, P, N)
    return P, N, M


@_family("marginal-3d", 3, "exactly marginal 3-D squeezes: the planar cone's edge lies exactly along the "
                           "segment between two contacts ((f.n)^2 (1 + mu^2) = |f|^2 |n|^2 with mu = 5/4)")
def _marginal3(draw):
    P, N, M = _marginal3_raw(draw)
    P, N = _motion(draw, P, N)
    return P, N, M


def _marginal3_raw(draw):
    k = float(draw.integer(1, 8))
    P = np.zeros((3, 3))
    P[1, 0] = k
    P[2, :2] = [_dyadic(draw), _dyadic(draw)]
    if P[2, 1] == 0:
        P[2, 1] = 0.25
    N = np.array([[k, -0.75 * k, draw.choice([1.0, -1.0]) * k],
                  [-k, 0.75 * k, draw.choice([1.0, -1.0]) * k],
                  _ivec(draw, 3)])
    M = np.array([1.25, 1.25, draw.choice([0.25, 0.5, 1.0])])
    return P, N, M


def _parallel(d):
    def make(draw):
        n = np.array(_ivec(draw, d))
        P = np.array([[_dyadic(draw) for _ in range(d)] for _ in range(3)])
        N = np.array([draw.choice([1.0, -1.0]) * draw.integer(1, 3) * n for _ in range(3)])
        return P, N, _mu3(draw.choice([0.0, 0.25, 0.5, 1.0]))
    return make


FAMILIES["parallel-2d"] = Family("parallel-2d", 2, "parallel and antiparallel normals in the plane "
                                 "(parallel lines of action: concurrency at infinity)", _parallel(2))
FAMILIES["parallel-3d"] = Family("parallel-3d", 3, "parallel and antiparallel normals in 3-D", _parallel(3))


def _collinear(d):
    def make(draw):
        base = np.array([_dyadic(draw) for _ in range(d)])
        direction = np.array(_ivec(draw, d))
        ts = [draw.integer(-4, 4) for _ in range(3)]
        P = np.array([base + t * direction for t in ts])
        N = np.array([_ivec(draw, d) for _ in range(3)])
        return P, N, _mu3(draw.choice([0.0, 0.5, 1.0]))
    return make


FAMILIES["collinear-2d"] = Family("collinear-2d", 2, "three contacts on one line (the contact plane is "
                                  "undefined; coincident contacts included)", _collinear(2))
FAMILIES["collinear-3d"] = Family("collinear-3d", 3, "three contacts on one line in 3-D: never force closure, "
                                  "equilibrium by exact evidence", _collinear(3))


def _coincident(d):
    def make(draw):
        P = np.array([[_dyadic(draw) for _ in range(d)] for _ in range(3)])
        P[1] = P[0]
        if draw.integer(0, 2) == 0:
            P[2] = P[0]
        N = np.array([_ivec(draw, d) for _ in range(3)])
        return P, N, _mu3(draw.choice([0.0, 0.5, 1.0]))
    return make


FAMILIES["coincident-2d"] = Family("coincident-2d", 2, "two or three fingers at one point", _coincident(2))
FAMILIES["coincident-3d"] = Family("coincident-3d", 3, "two or three fingers at one point in 3-D", _coincident(3))


def _frictionless(d):
    def make(draw):
        P = np.array([[_dyadic(draw) for _ in range(d)] for _ in range(3)])
        N = np.array([_ivec(draw, d) for _ in range(3)])
        M = np.array([draw.choice([0.0, 0.0, 0.5]) for _ in range(3)])
        return P, N, M
    return make


FAMILIES["frictionless-2d"] = Family("frictionless-2d", 2, "mu = 0 at some or all contacts: cones are rays, "
                                     "force closure needs the relative-interior rule", _frictionless(2))
FAMILIES["frictionless-3d"] = Family("frictionless-3d", 3, "mu = 0 at some or all contacts in 3-D", _frictionless(3))


@_family("concurrent-2d", 2, "three cone boundary lines exactly through one point (mu = 1/2, n = 2d +- perp(d) "
                             "puts a boundary of the cone along d)")
def _concurrent(draw):
    X = np.array([_dyadic(draw), _dyadic(draw)])
    P, N = [], []
    while len(P) < 3:
        c = np.array([_dyadic(draw), _dyadic(draw)])
        dv = X - c
        if not dv.any():
            continue
        n = 2 * dv + draw.choice([1.0, -1.0]) * _perp(dv)
        P.append(c)
        N.append(draw.choice([1.0, -1.0]) * n)
    P, N = _motion(draw, np.array(P), np.array(N))
    return P, N, _mu3(0.5)


@_family("edge-in-cone-2d", 2, "a triangle edge along a cone axis: the normals of contacts 0 and 1 point "
                               "exactly along the edge between them")
def _edge_in_cone(draw):
    P = np.array([[_dyadic(draw), _dyadic(draw)] for _ in range(3)])
    if not (P[1] - P[0]).any():
        P[1, 0] += 1.0
    e = P[1] - P[0]
    N = np.array([e, -e, _ivec(draw, 2)])
    P, N = _motion(draw, P, N)
    return P, N, _mu3(draw.choice([0.0, 0.25, 0.5]))


@_family("tangent-plane-3d", 3, "the contact plane exactly tangent to a friction cone (normal (3k, 4k, +-5k/2) "
                                "against the plane z = 0 with mu = 1/2: (n.z)^2 (1 + mu^2) = mu^2 |n|^2 |z|^2)")
def _tangent(draw):
    p0 = np.array([_dyadic(draw), _dyadic(draw), 0.0])
    P = np.array([p0, p0 + [draw.integer(1, 8) / 4.0, 0.0, 0.0],
                  p0 + [_dyadic(draw), draw.integer(1, 8) / 4.0, 0.0]])  # never collinear
    k = float(draw.integer(1, 4))
    a, b, c = draw.choice([(3.0, 4.0, 2.5), (4.0, -3.0, 2.5), (0.0, 2.0, 1.0), (2.0, 0.0, 1.0)])
    N = np.array([[k * a, k * b, draw.choice([1.0, -1.0]) * k * c], _ivec(draw, 3), _ivec(draw, 3)])
    P, N = _motion(draw, P, N)
    return P, N, np.array([0.5, draw.choice([0.25, 0.5, 1.0]), draw.choice([0.25, 0.5, 1.0])])


def _scaled(base, scale):
    def make(draw):
        P, N, M = base(draw)
        return P * scale, N * (scale if draw.integer(0, 1) else 1.0), M
    return make


for _d, _base in ((2, _random2), (3, _random3)):
    FAMILIES[f"huge-{_d}d"] = Family(f"huge-{_d}d", _d, "random grasps scaled by 1e150 (points, sometimes "
                                     "normals): overflow of squared terms in naive code", _scaled(_base, 1e150))
    FAMILIES[f"tiny-{_d}d"] = Family(f"tiny-{_d}d", _d, "random grasps scaled by 1e-150: underflow of products in "
                                     "naive code", _scaled(_base, 1e-150))


def _ulps(draw, A, k):
    out = A.copy()
    flat = out.reshape(-1)
    for i in range(flat.size):
        s = draw.integer(-k, k)
        for _ in range(abs(s)):
            flat[i] = np.nextafter(flat[i], math.copysign(math.inf, s))
    return out


def _near(base, k=3):
    def make(draw):
        P, N, M = base(draw)
        return _ulps(draw, P, k), _ulps(draw, N, k), M
    return make


FAMILIES["near-marginal-2d"] = Family("near-marginal-2d", 2, "marginal-2d with every coordinate moved by up to 3 "
                                      "ulps: the float filter is unsure, the exact path decides",
                                      _near(_marginal2))
FAMILIES["near-marginal-3d"] = Family("near-marginal-3d", 3, "marginal-3d moved by up to 3 ulps", _near(_marginal3))
FAMILIES["near-concurrent-2d"] = Family("near-concurrent-2d", 2, "concurrent-2d moved by up to 3 ulps",
                                        _near(_concurrent))


# ---- k contacts: 2, 4, 5 and 6 ----------------------------------------------------------

def _name(kind, d, k):
    return f"{kind}-{d}d-k{k}" if d else f"{kind}-k{k}"


def _contact_order(draw, *arrays):
    """The same exact permutation of the contacts (rows) of each array, drawn (Fisher-Yates with the
    draw, so it shrinks to the identity): no family keeps its special contacts first."""
    k = len(arrays[0])
    order = list(range(k))
    for i in range(k - 1, 0, -1):
        j = draw.integer(0, i)
        order[i], order[j] = order[j], order[i]
    return tuple(np.asarray(a)[order] for a in arrays)


def _random_k(d, k):
    def make(draw):
        return draw.normal((k, d)), draw.normal((k, d)), np.full(k, draw.choice([0.1, 0.5, 1.0]))
    return make


#: orthonormal-up-to-scale integer pairs (v, w): v . w = 0 and |v| = |w|, so a tangential offset
#: o w against the normal v has the exact ratio o / L of an axial length L v
_EQUAL_PAIRS = {2: (((1, 0), (0, 1)), ((3, 4), (-4, 3)), ((1, 1), (-1, 1))),
                3: (((1, 0, 0), (0, 1, 0)), ((1, 2, 2), (2, 1, -2)), ((2, 3, 6), (3, -6, 2)))}


def _antipodal_raw(draw, d):
    """Two fingers pushing along +-v, the second offset sideways by o = ratio * mu * L: ratio 0
    (antipodal), 1/2 (inside both cones), 1 (exactly on both cone boundaries) or 2 (outside)."""
    v, w = (np.array(x, dtype=float) for x in draw.choice(_EQUAL_PAIRS[d]))
    L = float(draw.integer(1, 4))
    mu = draw.choice([0.0, 0.25, 0.5, 1.0])
    ratio = draw.choice([0.0, 0.5, 1.0, 2.0])
    p0 = np.array([_dyadic(draw) for _ in range(d)])
    p1 = p0 + L * v + (ratio * mu * L) * w
    N = np.array([draw.integer(1, 3) * v, -draw.integer(1, 3) * v])
    return np.array([p0, p1]), N, np.full(2, mu)


def _antipodal(d):
    def make(draw):
        P, N, M = _antipodal_raw(draw, d)
        P, N = _motion(draw, P, N)
        return P, N, M
    return make


#: marginal_k_raw's pair and its weakly separating force direction u: in 2-D the normals
#: (2, 1), (-2, 1) with mu = 1/2 have a cone edge along +-x; in 3-D the normals (4, -3, 4),
#: (-4, -3, 4) with mu = 5/4 have cones tangent to the plane u . f = 0 along +-x
_PAIR = {2: (((2.0, 1.0), (-2.0, 1.0)), 0.5, (0, 1)), 3: (((4.0, -3.0, 4.0), (-4.0, -3.0, 4.0)), 1.25, (0, -3, 4))}


def _inside_halfspace(n, mu, u):
    """Whether the cone of integer normal n and dyadic mu lies in {f : u . f >= 0}, exactly:
    u . n >= 0 and (u . n)^2 (1 + mu^2) >= mu^2 |u|^2 |n|^2 (the angle between the axis and u is at
    most the complement of the cone's half-angle). Fractions: no rounding."""
    from fractions import Fraction

    n = [Fraction(float(x)) for x in n]
    m = Fraction(float(mu))
    un = sum((Fraction(a) * b for a, b in zip(u, n)), Fraction(0))
    uu = sum((Fraction(a) * a for a in u), Fraction(0))
    nn = sum((b * b for b in n), Fraction(0))
    return un >= 0 and un * un * (1 + m * m) >= m * m * uu * nn


def marginal_k_raw(draw, d, k):
    """An exactly marginal k-contact grasp before its rigid motion: (P, N, M, u).

    Contacts 0 and 1 squeeze along the x axis exactly on their cone boundaries (`_PAIR`), an
    equilibrium; every other contact's cone lies in the closed half-space u . f >= 0 of the force
    direction u that the pair's cones touch, so the pure force wrench (u, 0) weakly separates every
    contact wrench from -(u, 0): never force closure. The verdict is EQUILIBRIUM exactly (the tests
    check each claim with Fractions)."""
    (n0, n1), mu_pair, u = _PAIR[d]
    L = float(draw.integer(1, 8))
    c = float(draw.integer(1, 3))
    P = np.zeros((k, d))
    P[1, 0] = L
    N = np.zeros((k, d))
    N[0], N[1] = c * np.array(n0), c * np.array(n1)
    M = np.full(k, mu_pair)
    for i in range(2, k):
        P[i] = [_dyadic(draw) for _ in range(d)]
        mu = draw.choice([0.0, 0.25, 0.5])
        n = draw.integer(1, 3) * np.array(u, dtype=float) + np.array([float(draw.integer(-2, 2)) for _ in range(d)])
        if not n.any() or not _inside_halfspace(n, mu, u):
            n = np.array(u, dtype=float)  # the cone about u itself lies in the half-space for every mu
        N[i], M[i] = n, mu
    return P, N, M, np.array(u, dtype=float)


def _marginal_k(d, k):
    def make(draw):
        P, N, M, _ = marginal_k_raw(draw, d, k)
        P, N, M = _contact_order(draw, P, N, M)
        P, N = _motion(draw, P, N)
        return P, N, M
    return make


def _marginal_plus(d, k):
    """The marginal three-contact family's grasp before its motion, plus k - 3 fingers anywhere."""
    def make(draw):
        if d == 2:
            P, N, M = _marginal_2d_raw(draw)
        else:
            P, N, M = _marginal3_raw(draw)
        extra = k - 3
        P = np.vstack([P, [[_dyadic(draw) for _ in range(d)] for _ in range(extra)]])
        N = np.vstack([N, [_ivec(draw, d) for _ in range(extra)]])
        M = np.concatenate([M, [draw.choice([0.0, 0.25, 0.5, 1.0]) for _ in range(extra)]])
        P, N, M = _contact_order(draw, P, N, M)
        P, N = _motion(draw, P, N)
        return P, N, M
    return make


def _coplanar(k):
    """k contacts on the plane z = 0; normals small integers (some in the plane, some across it)."""
    def make(draw):
        P = np.array([[_dyadic(draw), _dyadic(draw), 0.0] for _ in range(k)])
        N = np.array([_ivec(draw, 3) for _ in range(k)])
        P, N = _motion(draw, P, N)
        return P, N, np.full(k, draw.choice([0.0, 0.25, 0.5, 1.0]))
    return make


def _parallel_k(d, k):
    def make(draw):
        n = np.array(_ivec(draw, d))
        P = np.array([[_dyadic(draw) for _ in range(d)] for _ in range(k)])
        N = np.array([draw.choice([1.0, -1.0]) * draw.integer(1, 3) * n for _ in range(k)])
        return P, N, np.full(k, draw.choice([0.0, 0.25, 0.5, 1.0]))
    return make


def _frictionless_k(d, k):
    def make(draw):
        P = np.array([[_dyadic(draw) for _ in range(d)] for _ in range(k)])
        N = np.array([_ivec(draw, d) for _ in range(k)])
        M = np.array([draw.choice([0.0, 0.0, 0.5]) for _ in range(k)])
        return P, N, M
    return make


def _register_k():
    def add(name, dim, k, doc, make):
        FAMILIES[name] = Family(name, dim, doc, make, k)

    for d in (2, 3):
        add(_name("antipodal", d, 2), d, 2, f"two fingers pushing along one line in {d}-D, the second offset "
            "sideways by 0, 1/2, 1 or 2 times mu of the length: "
            + ("force closure, exactly marginal, no equilibrium" if d == 2 else
               "never force closure (the rotation about the line is free); equilibrium up to exactly marginal"),
            _antipodal(d))
    for k in CONTACT_COUNTS:
        for d in (2, 3):
            add(_name("random", d, k), d, k, f"generic {d}-D grasps of {k} contacts, as random-{d}d", _random_k(d, k))
        for name, fn, doc in _SURFACES:
            add(_name(name, 0, k), 3, k, f"{k} contacts on the {name} family's surface ({doc})",
                _surface(fn, k))
        for d in (2, 3):
            add(_name("marginal", d, k), d, k, f"exactly marginal {d}-D equilibria of {k} contacts: a squeeze along "
                "two cone boundaries, every other cone in the closed half-space the pair's cones touch",
                _marginal_k(d, k))
            add(_name("parallel", d, k), d, k, f"{k} parallel and antiparallel normals in {d}-D", _parallel_k(d, k))
            add(_name("frictionless", d, k), d, k, f"{k} contacts in {d}-D, mu = 0 at some or all (four "
                "frictionless fingers can hold a planar object, seven a spatial one)", _frictionless_k(d, k))
        if k >= 4:
            add(_name("coplanar", 3, k), 3, k, f"{k} contacts on one plane in 3-D", _coplanar(k))
            for d in (2, 3):
                add(_name("marginal-plus", d, k), d, k, f"marginal-{d}d's exactly marginal three contacts plus "
                    f"{k - 3} finger{'s' if k > 4 else ''} anywhere: the subset is marginal, the grasp anything",
                    _marginal_plus(d, k))


_register_k()


# ---- seeded access ----------------------------------------------------------------

def _family_key(name):
    return zlib.crc32(name.encode())  # stable across runs and Python versions (unlike hash())


def case(family, seed, index):
    """One case: (points (k, d), normals (k, d), mu (k,)) floats, the same for the same arguments
    (k = ``FAMILIES[family].contacts``)."""
    if family not in FAMILIES:
        from closure.errors import InvalidArgument

        raise InvalidArgument(f"family is {family!r}: choose from {', '.join(FAMILIES)}")
    rng = np.random.default_rng([int(seed), _family_key(family), int(index)])
    P, N, M = FAMILIES[family].make(RngDraw(rng))
    return (np.asarray(P, dtype=np.float64), np.asarray(N, dtype=np.float64),
            np.broadcast_to(np.asarray(M, dtype=np.float64), (FAMILIES[family].contacts,)).copy())


def cases(family, seed, start, count):
    """Cases start .. start + count - 1 of a family, stacked: (count, k, d), (count, k, d), (count, k)."""
    d, k = FAMILIES[family].dim, FAMILIES[family].contacts
    P, N, M = np.empty((count, k, d)), np.empty((count, k, d)), np.empty((count, k))
    for j in range(count):
        P[j], N[j], M[j] = case(family, seed, start + j)
    return P, N, M
