"""The certified geometric decision (method "exact").

2-D: choose internal-force coordinates (squeezes for non-collinear
contacts, a kernel basis for collinear or coincident ones), run the point
test on the friction-cone rows; FORCE_CLOSURE iff an internal force lies in
the relative interior of every cone and G maps the span of the cones onto
the wrench space. (G(K) is a subspace iff ker G meets relint K; it is then
G(span K). With friction everywhere this is the familiar "full rank and a
force strictly inside every cone"; a frictionless contact contributes its
open normal ray and only its normal direction to the span, so two
frictional fingers and a frictionless one can be in force closure.)
EQUILIBRIUM iff some nonzero admissible internal force exists;
otherwise NO_EQUILIBRIUM. 3-D (Proposition 5): collinear contacts are never
in force closure (`collinear`); otherwise the planar cones in the contact
plane go through the same point test. Every verdict gets its certificate:
the internal force from the point test, the wrench from the dual test.
"""

from __future__ import annotations

from fractions import Fraction

from closure.core import internal_force as IF
from closure.core.certificate import encode, interior_point, some_point
from closure.core.cone import ConeKind, in_cone
from closure.core.context import Ctx
from closure.core.friction_cone import contact_cones_2d, contact_cones_3d
from closure.core.point_test import run_point_test
from closure.core.wrench import dual_holds, dual_rows_2d, dual_rows_3d, lift_3d, planar_wrench, to_input_frame
from closure.exact.expansion import XF
from closure.exact.filtered import AF
from closure.exact.predicate import lazy
from closure.exact.vector import cross3, det3, sub
from closure.verdict import Verdict

__all__ = ["decide"]


def _orient2d(p, q, r):
    return (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])




def collinear(ctx) -> bool:
    """Are the three contacts on one line (coincident ones included)? Exact."""
    cf = ctx.cf
    if ctx.dim == 2:
        return ctx.sign(_orient2d(*cf), lambda: _orient2d(*ctx.exact[0]), lambda: _orient2d(*ctx.xf[0])) == 0
    nu = cross3(sub(cf[1], cf[0]), sub(cf[2], cf[0]))

    @lazy
    def nu_xf():
        c = ctx.xf[0]
        return cross3(sub(c[1], c[0]), sub(c[2], c[0]))

    # the largest coordinate first: one the filter decides nonzero settles it
    for j in sorted(range(3), key=lambda t: -abs(nu[t].v) if nu[t].v == nu[t].v else 0.0):
        def ex(j=j):
            c = ctx.exact[0]
            return cross3(sub(c[1], c[0]), sub(c[2], c[0]))[j]
        if ctx.sign(nu[j], ex, lambda j=j: nu_xf()[j]) != 0:
            return False
    return True


def decide(grasp, certify: bool = True, fast=None):
    """(verdict, certificate or None, details). certify=False skips the certificate.

    fast: None, or fast(grasp, verdict) -> certificate or None, tried once the verdict is known and
    before the exact certificate is built (`closure.batch.float_certificate.certificate_of`: core does
    not import it). details["certificate_path"] says which built the certificate: "float" or "exact".
    """
    ctx = Ctx(grasp)
    dim = ctx.dim
    details: dict = {}
    if dim == 3 and collinear(ctx):
        from closure.core.collinear import decide_collinear_3d

        verdict, cert = decide_collinear_3d(ctx, details, certify=certify)
        if certify:
            details["certificate_path"] = "exact"
        ctx.finish()
        details["filter"] = ctx.stats.to_dict()
        return verdict, cert, details

    if dim == 2:
        c = ctx.cf
        if ctx.c[0].tolist() == ctx.c[1].tolist() == ctx.c[2].tolist():
            kind = "coincident"
            M_af = IF.coincident_2d(AF(0.0), AF(1.0))
            M_ex = lambda: IF.coincident_2d(0, Fraction(1))  # noqa: E731
            M_x = lambda: IF.coincident_2d(XF(0.0), XF(1.0))  # noqa: E731
        elif collinear(ctx):
            kind = "collinear"
            other = next(j for j in (1, 2) if ctx.c[j].tolist() != ctx.c[0].tolist())
            M_af = IF.collinear_2d(c, 0, other, AF(0.0))
            M_ex = lambda: IF.collinear_2d(ctx.exact[0], 0, other, 0)  # noqa: E731
            M_x = lambda: IF.collinear_2d(ctx.xf[0], 0, other, XF(0.0))  # noqa: E731
        else:
            kind = "triangle"
            M_af = IF.squeeze(c, AF(0.0))
            M_ex = lambda: IF.squeeze(ctx.exact[0], 0)  # noqa: E731
            M_x = lambda: IF.squeeze(ctx.xf[0], XF(0.0))  # noqa: E731
        M_exact = lazy(M_ex)
        cones = contact_cones_2d(ctx, M_af, M_exact, lazy(M_x))
        m = 4 if kind == "coincident" else 3
        full_rank = _spans_wrench_space_2d(ctx, cones, kind)
    else:
        kind = "triangle"
        cones = contact_cones_3d(ctx)
        m = 3
        full_rank = True
        M_exact = lazy(lambda: IF.squeeze(ctx.exact[0], 0))

    details["contacts"] = kind
    details["cones"] = [cone.kind.value for cone in cones]
    rows_af = [r for cone in cones for r in cone.rows]
    generating = [g for cone in cones for g in cone.generating]
    need_strict = [g for cone in cones for g in cone.need_strict]

    def rows_ex():
        return [r for cone in cones for r in cone.rows_exact()]

    def rows_xf():  # the double-double rows, where every cone has them
        got = [cone.rows_xf() for cone in cones]
        return None if any(r is None for r in got) else [r for rows in got for r in rows]

    t = run_point_test(ctx, rows_af, rows_ex, generating, m, need_strict, rows_xf)
    details["candidates"] = len(t.subsets)
    details["passing"] = len(t.passing)
    v = (Verdict.FORCE_CLOSURE if t.strict and full_rank else
         Verdict.EQUILIBRIUM if t.nonempty else Verdict.NO_EQUILIBRIUM)
    if not certify:
        ctx.finish()
        return v, None, details
    cert = fast(grasp, v) if fast is not None else None
    details["certificate_path"] = "exact" if cert is None else "float"
    if cert is not None:
        ctx.finish()
        details["filter"] = ctx.stats.to_dict()
        return v, cert, details

    if t.strict and full_rank:
        verdict = Verdict.FORCE_CLOSURE
        accept = None
        if dim == 3:  # check the rounded forces against the true cones: no planar surds needed
            c_ex, n_ex, mu_ex = ctx.exact
            accept = lambda x: all(in_cone(f, n_ex[i], mu_ex[i], strict=True)  # noqa: E731
                                   for i, f in enumerate(IF.force(M_exact(), x)))
        forces = IF.force(M_exact(), interior_point(t, accept))
        cert = encode(verdict, dim, forces=forces)
    else:
        verdict = Verdict.EQUILIBRIUM if t.nonempty else Verdict.NO_EQUILIBRIUM
        forces = IF.force(M_exact(), some_point(t)) if t.nonempty else None
        wrench = _dual(ctx, cones, strict=not t.nonempty)
        cert = encode(verdict, dim, forces=forces, wrench=wrench)
    ctx.finish()
    details["filter"] = ctx.stats.to_dict()
    return verdict, cert, details


def _spans_wrench_space_2d(ctx, cones, kind) -> bool:
    """Does G map the span of the cones onto the wrench space (rank 3)?

    With friction everywhere the span is all forces and the rank is full
    unless the contacts coincide. A frictionless contact spans only its
    normal; then some three of the edge wrenches must be independent.
    """
    if kind == "coincident":
        return False
    if all(cone.kind is ConeKind.WEDGE for cone in cones):
        return True

    def wrenches(c, gens):
        out = []
        for i in range(3):
            d = [a - b for a, b in zip(c[i], c[0])]
            for e in gens[i]:
                out.append([e[0], e[1], d[0] * e[1] - d[1] * e[0]])
        return out

    W = wrenches(ctx.cf, [cone.gens for cone in cones])
    W_ex = lazy(lambda: wrenches(ctx.exact[0], [cone.gens_exact() for cone in cones]))
    W_x = lazy(lambda: wrenches(ctx.xf[0], [cone.gens_xf() for cone in cones]))
    has_x = all(cone.has_xf for cone in cones)

    from itertools import combinations

    for a, b, c in combinations(range(len(W)), 3):
        mid = (lambda a=a, b=b, c=c: det3(W_x()[a], W_x()[b], W_x()[c])) if has_x else None
        if ctx.sign(det3(W[a], W[b], W[c]), lambda a=a, b=b, c=c: det3(W_ex()[a], W_ex()[b], W_ex()[c]), mid) != 0:
            return True
    return False


def _dual(ctx, cones, strict):
    dim = ctx.dim
    gens_af = [cone.gens for cone in cones]
    c_ex, n_ex, mu_ex = ctx.exact
    if dim == 2:
        rows_af = dual_rows_2d(ctx.cf, gens_af)
        w = planar_wrench(ctx, rows_af, lambda: dual_rows_2d(c_ex, [k.gens_exact() for k in cones]), strict)
        if w is None:
            raise AssertionError("dual test disagrees with the point test")
        wf, wt = [w[0], w[1]], w[2]
    else:
        kinds = [cone.kind for cone in cones]
        if not strict and any(k is not ConeKind.WEDGE for k in kinds):
            wt_planar = None
        else:
            rows_af = dual_rows_3d(ctx.cf, gens_af)

            def accept(wt):  # lift the rounded planar wrench and check it against the true cones
                wf3, wt3 = lift_3d(c_ex, n_ex, mu_ex, kinds, wt, strict)
                return dual_holds(c_ex, n_ex, mu_ex, wf3, wt3, strict)

            wt_planar = planar_wrench(ctx, rows_af, lambda: dual_rows_3d(c_ex, [k.gens_exact() for k in cones]),
                                      strict, accept)
            if wt_planar is None:
                raise AssertionError("dual test disagrees with the point test")
        wf, wt = lift_3d(c_ex, n_ex, mu_ex, kinds, wt_planar, strict)
    return to_input_frame(dim, c_ex[0], Fraction(ctx.point_scale), wf, wt)
