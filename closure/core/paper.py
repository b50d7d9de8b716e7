"""The paper's literal procedure (method "paper"), for comparison.

Li, Liu and Cai (2003), Section II-C, as printed, evaluated in exact
arithmetic so that any difference from method "exact" is the procedure's,
not rounding's:

1. Disposition H (Fig. 5): for each contact k, whether each triangle edge
   C_k C_m lies in the positive cone at C_k, the negative one, or neither.
   The flowchart is only partly legible in the source; its role, choosing
   which half of each double-side cone takes part, is carried out in step 3
   by orienting every force into its positive cone. It is reported in
   ``details["disposition"]``.
2. Proposition 4: the (at most 12) points B_jk where a boundary line of the
   double-side cone at C_j crosses one at C_k; parallel lines give none.
   B_jk is strictly inside the third cone i when
   ``Sgn(C_iB x n_i1) Sgn(C_iB x n_i2) < 0``, on its border when ``= 0``.
3. Lemma 1: with nf_m the direction from C_m towards B_jk turned into the
   positive cone (zero when B_jk = C_m),
   ``Sgn(C_kC_i x nf_i) Sgn(C_kC_j x nf_j) <= 0`` for every k.
4. Force closure (Proposition 1) if some B_jk is strictly inside and every
   moment product is < 0; equilibrium if some B_jk is not outside and every
   product is <= 0; otherwise no equilibrium.

3-D (Proposition 5): collinear contacts have no contact plane and the
procedure has no answer but "not force closure" (reported as
NO_EQUILIBRIUM); otherwise steps 1-4 run on the planar cones, a contact
whose cone meets the plane only at zero having no boundary lines. None of
the completions of method "exact" are here: the squeezes, parallel force
systems, a B_jk on a contact, collinear contacts in 2-D.
"""

from __future__ import annotations

from itertools import product

from closure.core.cone import ConeKind
from closure.core.context import Ctx
from closure.core.decide import collinear
from closure.core.friction_cone import contact_cones_3d
from closure.core.point_test import dot
from closure.exact.surd import exact_sign
from closure.exact.vector import cross3
from closure.verdict import Verdict

__all__ = ["decide_paper"]


def decide_paper(grasp):
    ctx = Ctx(grasp)
    c, n, mu = ctx.exact
    details: dict = {}
    if ctx.dim == 2:
        def cross(a, b):
            return a[0] * b[1] - a[1] * b[0]

        edges = []
        for i in range(3):
            perp = [-n[i][1], n[i][0]]
            edges.append([[n[i][0] - mu[i] * perp[0], n[i][1] - mu[i] * perp[1]],
                          [n[i][0] + mu[i] * perp[0], n[i][1] + mu[i] * perp[1]]])
    else:
        if collinear(ctx):
            details["note"] = "collinear contacts: no contact plane"
            ctx.finish()
            return Verdict.NO_EQUILIBRIUM, details
        nu = cross3([a - b for a, b in zip(c[1], c[0])], [a - b for a, b in zip(c[2], c[0])])

        def cross(a, b):
            return dot(cross3(a, b), nu)

        cones = contact_cones_3d(ctx)
        edges = []
        for cone in cones:
            g = cone.gens_exact()
            edges.append([] if cone.kind is ConeKind.ZERO else (g * 2 if cone.kind is ConeKind.RAY else g))
        details["cones"] = [cone.kind.value for cone in cones]

    details["disposition"] = _disposition(c, n, edges, cross)
    best = Verdict.NO_EQUILIBRIUM
    points = 0
    for j, k in ((0, 1), (0, 2), (1, 2)):
        i = 3 - j - k
        for ej, ek in product(edges[j], edges[k]):
            den = cross(ej, ek)
            sden = exact_sign(den)
            if sden == 0:
                continue  # parallel boundary lines: no point
            points += 1
            num = cross([a - b for a, b in zip(c[k], c[j])], ek)
            # D_m = den * (B - c_m), B = c_j + (num/den) e_j
            D = [[den * (a - b) + num * e for a, b, e in zip(c[j], c[m], ej)] for m in range(3)]
            if not edges[i]:
                continue
            s_in = exact_sign(cross(D[i], edges[i][0])) * exact_sign(cross(D[i], edges[i][1]))
            if s_in > 0:
                continue
            nf = []
            for m in range(3):
                o = exact_sign(dot(D[m], n[m]))
                nf.append([o * x for x in D[m]])
            prods = []
            for kk in range(3):
                ii, jj = [t for t in range(3) if t != kk]
                a = exact_sign(cross([x - y for x, y in zip(c[ii], c[kk])], nf[ii]))
                b = exact_sign(cross([x - y for x, y in zip(c[jj], c[kk])], nf[jj]))
                prods.append(a * b)
            if s_in < 0 and all(p < 0 for p in prods):
                best = Verdict.FORCE_CLOSURE
            elif all(p <= 0 for p in prods) and best < Verdict.EQUILIBRIUM:
                best = Verdict.EQUILIBRIUM
    details["points"] = points
    ctx.finish()
    return best, details



def _disposition(c, n, edges, cross):
    out = []
    for k in range(3):
        row = {}
        for m in range(3):
            if m == k:
                continue
            d = [a - b for a, b in zip(c[m], c[k])]
            if not edges[k]:
                row[str(m)] = "none"
                continue
            inside = exact_sign(cross(edges[k][0], d)) * exact_sign(cross(d, edges[k][1])) >= 0
            side = exact_sign(dot(d, n[k]))
            row[str(m)] = ("positive" if side > 0 else "negative" if side < 0 else "none") if inside else "none"
        out.append(row)
    return out

