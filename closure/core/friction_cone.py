"""Friction cones, as the point test and the dual test see them.

For contact i the (planar) friction cone C_i is a wedge (two edges), a ray,
or only the zero force. It enters the point test as linear constraints on
the internal-force coordinates x (see `internal_force`): rows h with
``h . x >= 0`` for every admissible x. Each contact gives its two edge
constraints and ``n . f_i >= 0``; the last is implied by the first two for
a wedge and needed for a ray. A zero cone gives ``f_i = 0`` (four rows).

2-D (docs/design.md, section "The model"): with ``perp(x, y) = (-y, x)`` and ``n x f = f . perp(n)``,
the cone ``|n x f| <= mu (n . f)`` is exactly
``f . (mu n - perp n) >= 0`` and ``f . (mu n + perp n) >= 0``; its edges are
``n +- mu perp(n)``. Everything is rational in the inputs.

3-D (docs/design.md, section "The decision procedure"), non-collinear contacts: forces at contact i lie in
the contact plane and ``f_i = y_1 u + y_2 v`` with u, v the triangle edges
from c_i. The cone condition ``|n|^2 |f|^2 - (1+mu^2)(n.f)^2 <= 0`` is the
binary quadratic form ``Q(y) = A y1^2 + 2B y1 y2 + C y2^2 <= 0`` with
``A = |n|^2|u|^2 - (1+mu^2)(u.n)^2``, ``B = |n|^2 u.v - (1+mu^2)(u.n)(v.n)``,
``C = |n|^2|v|^2 - (1+mu^2)(v.n)^2``. Its discriminant ``D = B^2 - AC``
classifies the planar cone: ``D > 0`` the plane cuts the cone (a wedge of
half-angle theta, ``cos theta = cos alpha / cos beta``), ``D = 0`` it touches
along one ray (beta = alpha), ``D < 0`` only the zero force (beta > alpha).
For a wedge Q factors over Q(sqrt D) as ``L+ L- / A`` with
``L+- = (A, B -+ sqrt D)`` (or the C form when A = 0, or ``y1 y2`` when
A = C = 0); each factor is oriented positive at the cone axis, the
projection of n, whose preimage is ``y_n = adj(Gram(u, v)) (u.n, v.n)``.
"""

from __future__ import annotations

from closure.core.cone import ConeKind
from closure.core.internal_force import PAIR
from closure.exact.expansion import XF
from closure.exact.filtered import AF
from closure.exact.predicate import lazy, lazy_by_key
from closure.exact.vector import dot

__all__ = ["contact_cones_2d", "contact_cones_3d", "Cone", "ConeKind"]


class Cone:
    """One contact's planar cone, in both number systems.

    kind: a `ConeKind`;
    rows / rows_exact(): constraint covectors on x (length m), each with a
        flag saying whether it generates candidate rays;
    rows_xf() / gens_xf(): the rows and generators as double-doubles (`XF`), or None
        where the cone has none;
    gens / gens_exact(): generator forces (edges) in R^d, for the dual test.
    """

    __slots__ = ("kind", "rows", "_rows_exact", "gens", "_gens_exact", "generating", "need_strict", "_rows_xf",
                 "_gens_xf")

    def __init__(self, kind, rows, rows_exact, gens, gens_exact, generating, need_strict=None, rows_xf=None,
                 gens_xf=None):
        self.kind = kind
        # rows that must be strict for a force in the cone's relative interior;
        # a 3-D cone the plane only touches or misses has no such force in the plane
        self.need_strict = need_strict if need_strict is not None else [True] * len(rows)
        self.rows = rows
        self._rows_exact = rows_exact
        self.gens = gens
        self._gens_exact = gens_exact
        self.generating = generating
        self._rows_xf = rows_xf
        self._gens_xf = gens_xf

    def rows_xf(self):
        if callable(self._rows_xf):
            self._rows_xf = self._rows_xf()
        return self._rows_xf

    @property
    def has_xf(self) -> bool:
        """Does the cone give its generators as double-doubles (`gens_xf`)?"""
        return self._gens_xf is not None

    def gens_xf(self):
        if callable(self._gens_xf):
            self._gens_xf = self._gens_xf()
        return self._gens_xf

    def rows_exact(self):
        if callable(self._rows_exact):
            self._rows_exact = self._rows_exact()
        return self._rows_exact

    def gens_exact(self):
        if callable(self._gens_exact):
            self._gens_exact = self._gens_exact()
        return self._gens_exact



def _covector_rows(alphas, cols):
    return [[dot(a, col) for col in cols] for a in alphas]


def _cone_2d(n, mu, frictionless):
    perp = [-n[1], n[0]]
    if frictionless:
        alphas = [[-perp[0], -perp[1]], perp, n]
        gens = [n]
    else:
        mn = [mu * n[0], mu * n[1]]
        mp = [mu * perp[0], mu * perp[1]]
        alphas = [[mn[0] - perp[0], mn[1] - perp[1]], [mn[0] + perp[0], mn[1] + perp[1]], n]
        gens = [[n[0] + mp[0], n[1] + mp[1]], [n[0] - mp[0], n[1] - mp[1]]]
    return alphas, gens


def contact_cones_2d(ctx, M_af, M_ex, M_xf=None):
    """Cones of a 2-D grasp for the parametrisation M (AF) / M_ex() (exact) / M_xf() (`XF`)."""
    cones = []
    for i in range(3):
        frictionless = ctx.mu[i] == 0.0
        alphas, gens = _cone_2d(ctx.nf[i], ctx.muf[i], frictionless)

        def exact(i=i, frictionless=frictionless):
            _, n, mu = ctx.exact
            return _cone_2d(n[i], mu[i], frictionless)

        def xf(i=i, frictionless=frictionless):
            _, n, mu = ctx.xf
            return _cone_2d(n[i], mu[i], frictionless)

        rows = _covector_rows(alphas, M_af[i])
        generating = [True, False, True] if frictionless else [True, True, False]
        cone = Cone(
            ConeKind.RAY if frictionless else ConeKind.WEDGE,
            rows,
            (lambda i=i, exact=exact: _covector_rows(exact()[0], M_ex()[i])),
            gens,
            (lambda exact=exact: exact()[1]),
            generating,
            [False, False, True] if frictionless else [True, True, False],
            None if M_xf is None else (lambda i=i, xf=xf: _covector_rows(xf()[0], M_xf()[i])),
            None if M_xf is None else (lambda xf=xf: xf()[1]),
        )
        cones.append(cone)
    return cones


def planar_form(c, n, mu, i):
    """The quadratic form of contact i's cone restricted to the contact plane.

    Generic over the number type. f_i = y1 u + y2 v with u, v the triangle
    edges from c_i; also gives the coordinates (p, q) of y in x.
    """
    j, k = [t for t in range(3) if t != i]
    u = [a - b for a, b in zip(c[j], c[i])]
    v = [a - b for a, b in zip(c[k], c[i])]
    form = form_uv(u, v, n, mu)
    form["pq"] = (PAIR[(i, j)], PAIR[(i, k)])
    return form


def form_uv(u, v, n, mu):
    """Cone of axis n, friction mu, restricted to forces y1 u + y2 v.

    Returns u, v, A, B, C, D (the discriminant), l (n.f as a form in y) and
    y_n (the preimage of the projection of n), generic over the number type.
    """
    nn = dot(n, n)
    un, vn = dot(u, n), dot(v, n)
    uu, vv, uv = dot(u, u), dot(v, v), dot(u, v)
    w = 1 + mu * mu
    A = nn * uu - w * (un * un)
    B = nn * uv - w * (un * vn)
    C = nn * vv - w * (vn * vn)
    D = B * B - A * C
    yn = [vv * un - uv * vn, uu * vn - uv * un]
    return {"u": u, "v": v, "A": A, "B": B, "C": C, "D": D, "l": [un, vn], "yn": yn}


def _embed(row2, pq, zero):
    out = [zero, zero, zero]
    out[pq[0]] = row2[0]
    out[pq[1]] = row2[1]
    return out


def _factors(form, r, which):
    A, B, C = form["A"], form["B"], form["C"]
    if which == "A":
        return [A, B - r], [A, B + r]
    if which == "C":
        return [B - r, C], [B + r, C]
    zero = A * 0  # y1 y2: the two coordinate axes, in A's number type
    return [zero + 1, zero], [zero, zero + 1]


def _lin(L, y):
    return L[0] * y[0] + L[1] * y[1]


def _kernel(L, orient):
    """The direction y with L(y) = 0, oriented by the sign `orient`."""
    return [-L[1] * orient, L[0] * orient]


def contact_cones_3d(ctx):
    """Planar cones of a non-collinear 3-D grasp (squeeze coordinates)."""
    forms_af = [planar_form(ctx.cf, ctx.nf[i], ctx.muf[i], i) for i in range(3)]

    @lazy_by_key
    def form_ex(i):
        c, n, mu = ctx.exact
        return planar_form(c, n[i], mu[i], i)

    @lazy_by_key
    def form_xf(i):
        c, n, mu = ctx.xf
        return planar_form(c, n[i], mu[i], i)

    return [plane_cone(ctx, forms_af[i], lambda i=i: form_ex(i),
                       lambda r2, z, pq=forms_af[i]["pq"]: _embed(r2, pq, z), lambda i=i: form_xf(i))
            for i in range(3)]


def plane_cone(ctx, fa, form_ex, embed, form_xf=None):
    """The cone of the planar form fa (AF; form_ex() exact; form_xf() in `XF`, or None)
    as a `Cone`.

    embed(row2, zero) maps a covector on y to a covector on x.
    """
    def mid(fn):  # the double-double value of a predicate, where the caller gave the form
        return None if form_xf is None else (lambda: fn(form_xf()))

    sD = ctx.sign(fa["D"], lambda: form_ex()["D"], mid(lambda f: f["D"]))
    zero_af = AF(0.0)
    if sD < 0:
        unit = [[1, 0], [-1, 0], [0, 1], [0, -1]]
        rows = [embed([zero_af + a, zero_af + b], zero_af) for a, b in unit]
        rows_ex = [embed(r2, 0) for r2 in unit]
        zx = XF(0.0)
        rows_xf = [embed([zx + a, zx + b], zx) for a, b in unit]
        return Cone(ConeKind.ZERO, rows, rows_ex, [], [], [True, False, True, False], rows_xf=rows_xf)
    if ctx.sign(fa["A"], lambda: form_ex()["A"], mid(lambda f: f["A"])) != 0:
        which = "A"
    elif ctx.sign(fa["C"], lambda: form_ex()["C"], mid(lambda f: f["C"])) != 0:
        which = "C"
    else:
        which = "1"
    if sD == 0:
        if which == "1":  # D = B^2 = 0 and A = C = 0 cannot happen (Q would vanish)
            raise AssertionError("degenerate planar form")
        L = _ray_L(fa, which)
        s_l = ctx.sign(_lin(fa["l"], _kernel(L, 1)),
                       lambda: _lin(form_ex()["l"], _kernel(_ray_L(form_ex(), which), 1)),
                       mid(lambda f: _lin(f["l"], _kernel(_ray_L(f, which), 1))))
        gen_y = _kernel(L, s_l)
        rows2 = [L, [-L[0], -L[1]], fa["l"]]

        def ray_rows(f):
            L = _ray_L(f, which)
            return [L, [-L[0], -L[1]], f["l"]]

        def ex():
            f = form_ex()
            return [ray_rows(f), _kernel(_ray_L(f, which), s_l)]

        xf = None if form_xf is None else (lambda: ray_rows(form_xf()))
        return _make_3d(ConeKind.RAY, rows2, gen_y, fa, ex, embed, zero_af, [True, False, True], form_ex, xf)
    r = fa["D"].sqrt()
    Lp, Lm = _factors(fa, r, which)
    ex_root = lazy(lambda: ctx.field.root(form_ex()["D"]))  # one radicand per cone, built on first use
    xf_root = lazy(lambda: form_xf()["D"].sqrt())  # D > 0 is decided: sqrt in double-double

    sp = ctx.sign(_lin(Lp, fa["yn"]), lambda: _lin(_factors(form_ex(), ex_root(), which)[0], form_ex()["yn"]),
                  mid(lambda f: _lin(_factors(f, xf_root(), which)[0], f["yn"])))
    sm = ctx.sign(_lin(Lm, fa["yn"]), lambda: _lin(_factors(form_ex(), ex_root(), which)[1], form_ex()["yn"]),
                  mid(lambda f: _lin(_factors(f, xf_root(), which)[1], f["yn"])))
    if sp == 0 or sm == 0:
        raise AssertionError("cone axis on a wedge edge")
    Lp = [Lp[0] * sp, Lp[1] * sp]
    Lm = [Lm[0] * sm, Lm[1] * sm]
    # the edge on L- = 0 lies where L+ > 0, and the other way round
    o1 = ctx.sign(_lin(Lp, _kernel(Lm, 1)), lambda: _edge_orient(form_ex(), ex_root(), which, sp, sm)[0],
                  mid(lambda f: _edge_orient(f, xf_root(), which, sp, sm)[0]))
    o2 = ctx.sign(_lin(Lm, _kernel(Lp, 1)), lambda: _edge_orient(form_ex(), ex_root(), which, sp, sm)[1],
                  mid(lambda f: _edge_orient(f, xf_root(), which, sp, sm)[1]))
    gens_y = [_kernel(Lm, o1), _kernel(Lp, o2)]

    def wedge_rows(f, root):
        Lp, Lm = _factors(f, root, which)
        return [[Lp[0] * sp, Lp[1] * sp], [Lm[0] * sm, Lm[1] * sm], f["l"]]

    def ex():
        rows2 = wedge_rows(form_ex(), ex_root())
        return [rows2, [_kernel(rows2[1], o1), _kernel(rows2[0], o2)]]

    xf = None if form_xf is None else (lambda: wedge_rows(form_xf(), xf_root()))
    return _make_3d(ConeKind.WEDGE, [Lp, Lm, fa["l"]], gens_y, fa, ex, embed, zero_af, [True, True, False], form_ex,
                    xf)


def _ray_L(f, which):
    return [f["A"], f["B"]] if which == "A" else [f["B"], f["C"]]


def _edge_orient(f, r, which, sp, sm):
    Lp, Lm = _factors(f, r, which)
    Lp = [Lp[0] * sp, Lp[1] * sp]
    Lm = [Lm[0] * sm, Lm[1] * sm]
    return _lin(Lp, _kernel(Lm, 1)), _lin(Lm, _kernel(Lp, 1))


def _force(form, y):
    return [form["u"][t] * y[0] + form["v"][t] * y[1] for t in range(3)]


def _make_3d(kind, rows2, gens_y, fa, ex, embed, zero_af, generating, form_ex, xf=None):
    """A 3-D cone from its rows and edge directions in y (AF), `ex()` exact, `xf()` the rows
    in double-double (or None)."""
    if kind is ConeKind.RAY:
        gens_y = [gens_y]
    rows = [embed(r2, zero_af) for r2 in rows2]
    gens = [_force(fa, y) for y in gens_y]

    @lazy
    def exact_parts():
        rows2_ex, gy = ex()
        if kind is ConeKind.RAY:
            gy = [gy]
        f = form_ex()
        return {"rows": [embed(r2, 0) for r2 in rows2_ex], "gens": [_force(f, y) for y in gy]}

    rows_xf = None if xf is None else (lambda: [embed(r2, XF(0.0)) for r2 in xf()])
    return Cone(kind, rows, lambda: exact_parts()["rows"], gens,
                lambda: exact_parts()["gens"], generating,
                [True, True, False] if kind is ConeKind.WEDGE else None, rows_xf)
