"""3-D grasps with collinear (or coincident) contacts.

Such a grasp is never in force closure: every contact force has zero moment
about the contacts' line L, so the pure moment about L (``w = (c_0 x l, l)``)
is a wrench no grasp force produces; with all contacts at one point c, any
pure moment about c is. What remains is equilibrium or not. The internal
forces are no longer confined to one plane (they lie in some plane through
L, a one-parameter family), and the cones stay circular, so there is no
finite candidate set of rational points as in the point test. closure
therefore searches for evidence and accepts only evidence it proves:

1. forces along L: ``a l in K_i`` and ``-a l in K_j`` (exact, rational);
   two fingers at one point: the axes, and the ray where K_i and -K_j touch
   (exact, in a quadratic extension);
2. the exact point test (as for non-collinear contacts) in the planes that
   contain L (or the common point) and a cone axis, or L and a normal to an
   axis: where the marginal equilibria of symmetric grasps live;
3. inscribed pyramids (rational edges strictly inside each cone): a linear
   program (HiGHS) proposes a support of pyramid edges, whose exact
   rational null vector gives an internal force in the closed cones;
4. circumscribed pyramids: a linear program proposes a wrench, rounded to
   rationals and kept only if it passes the exact strict dual test against
   the true cones.

Steps 3-4 tighten the pyramids (8 to 256 edges, inner cones shrunk by
2^-10 to 2^-40) until one side is proved; 5. the same two searches over
the exact second-order cones (Clarabel) reach margins the pyramids cannot.
Contacts searched as rays (mu < 2^-500) get an exact kernel basis with
their force along n_i, and contacts with mu >= 2^24 an exact wrench basis
with -g_i along n_i, so rounding keeps what no rounded point could reach.

6. What no rational search reaches is decided completely:
   `closure.core.collinear_exact.sweep` (contacts on a line, not all equal)
   samples every plane through the line where the set of equilibrium planes
   can begin or end (real roots of exact polynomials) and one plane in each
   gap between them; an equilibrium exists iff one of them carries one,
   found there exactly (in Q(sqrt ...), or over a real algebraic t* with the
   certificate field ``algebraic_force``, checked by
   `closure.checker.algebraic`). `closure.core.collinear_coincident.coincident` (all
   contacts at one point) tries the rays shared by two dual cones' boundaries,
   where every marginal equilibrium is orthogonal to a common dual ray.
   When the sweep finds none, a separating wrench exists; if it lies in a
   sliver thinner than a rounded SOCP point (a near-marginal grasp),
   `closure.core.collinear_thin.thin_separator` follows the analytic centre of
   widened duals down to the true ones in 320-bit balls. `ExactnessLimit`
   remains as a guard (root isolation or the centre failing, certificate
   caps); no test or measured campaign reaches it.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np

from closure.core.certificate import encode
from closure.core.cone import ConeKind, in_cone, in_dual
from closure.errors import ExactnessLimit
from closure.exact.vector import cross3, dot, nullspace
from closure.verdict import Verdict

__all__ = ["decide_collinear_3d", "ExactnessLimit"]







def _floats(rows):
    """A float array of exact numbers, or None when one is beyond the float range (the heuristic that
    wanted it declines; the exact searches after it decide)."""
    try:
        a = np.array([[float(x) for x in r] for r in rows])
    except OverflowError:
        return None
    return a if np.isfinite(a).all() else None

def _frame(n):
    """Two float vectors orthogonal to n and to each other, unit length."""
    n = np.asarray(n, dtype=float)
    nh = n / np.linalg.norm(n)
    k = int(np.argmin(np.abs(nh)))
    e = np.zeros(3)
    e[k] = 1.0
    t1 = np.cross(nh, e)
    t1 /= np.linalg.norm(t1)
    t2 = np.cross(nh, t1)
    return nh, t1, t2


#: below this friction coefficient the searches treat a cone as its axis (only searches:
#: what they find is checked against the true cone)
_RAY_MU = 2.0 ** -500


def _pyramid(n, mu, q, scale):
    """q unit edges at half-angle atan(mu * scale) about n: written with the angle, so
    that mu = 1e-170 or 1e300 neither underflows nor overflows (nh + r u did)."""
    nh, t1, t2 = _frame(n)
    ang = 2 * math.pi * np.arange(q) / q
    alpha = math.atan(mu * scale) if math.isfinite(mu * scale) else math.pi / 2
    ca, sa = math.cos(alpha), math.sin(alpha)
    return [ca * nh + sa * (math.cos(a) * t1 + math.sin(a) * t2) for a in ang]


def _wrench(c, f):
    return list(f) + cross3(c, f)


def decide_collinear_3d(ctx, details, certify=True):
    """(verdict, certificate) of a 3-D grasp with collinear or coincident contacts (module docstring).
    certify=False (the verdict only, as check_batch asks): after the exact step 1 (contacts at one
    point: steps 1-2), step 6's exactly checked equilibria go first (`_complete`); where they give
    none, the searches follow as with certify=True, so both find the same verdicts by the same
    proofs."""
    c, n, mu = ctx.exact
    coincident = c[0] == c[1] == c[2]
    details["contacts"] = "coincident" if coincident else "collinear"
    if coincident:
        e = [Fraction(1), Fraction(0), Fraction(0)]
        lin = ([-x for x in cross3(e, c[0])], e)
        ell = None
    else:
        j = next(t for t in (1, 2) if c[t] != c[0])
        ell = [a - b for a, b in zip(c[j], c[0])]
        lin = (cross3(c[0], ell), ell)

    def equilibrium(forces):
        wf, wt = lin
        return Verdict.EQUILIBRIUM, encode(Verdict.EQUILIBRIUM, 3, forces=forces,
                                           wrench=(wf, [x * Fraction(ctx.point_scale) for x in wt]))

    # 1. forces along L
    if ell is not None:
        plus = [i for i in range(3) if in_cone(ell, n[i], mu[i])]
        minus = [i for i in range(3) if in_cone([-x for x in ell], n[i], mu[i])]
        for i in plus:
            for k in minus:
                if i != k:
                    f = [[Fraction(0)] * 3 for _ in range(3)]
                    f[i] = list(ell)
                    f[k] = [-x for x in ell]
                    details["evidence"] = "forces along the contact line"
                    return equilibrium(f)

    swept: dict = {}  # the sweep's answer where `_complete` ran it, for step 6
    if not certify and not coincident:  # the sweep covers step 2's systems (their forces leave the line)
        got = _complete(c, n, mu, coincident, swept)
        if got is not None:
            details["evidence"] = got[1]
            return got[0], None

    # 2. parallel force systems f_i = gamma_i d (design: forces meeting at infinity);
    #    with all contacts at one point, two fingers pushing against each other
    if coincident:
        systems = [(i, k, [0, 0, 0]) for i in range(3) for k in range(i + 1, 3)]
        systems = [(i, k, [1 if t == i else -1 if t == k else 0 for t in range(3)]) for i, k, _ in systems]
    else:
        t = [dot([a - b for a, b in zip(ci, c[0])], ell) for ci in c]
        gamma = [t[1] - t[2], t[2] - t[0], t[0] - t[1]]
        live = [i for i in range(3) if gamma[i] != 0]
        systems = [(i, k, gamma) for a, i in enumerate(live) for k in live[a + 1:]]
    for i, k, gam in systems:
        si, sk = (1 if gam[i] > 0 else -1), (1 if gam[k] > 0 else -1)
        for d in _touching(ctx, [si * x for x in n[i]], mu[i], [sk * x for x in n[k]], mu[k]):
            if _nonzero(d) and all(gam[j] == 0 or in_cone([gam[j] * x for x in d], n[j], mu[j])
                                   for j in range(3)):
                details["evidence"] = "parallel force system" if not coincident else "two fingers at one point"
                return equilibrium([[gam[j] * x for x in d] for j in range(3)])

    if not certify and coincident:
        got = _complete(c, n, mu, coincident, swept)
        if got is not None:
            details["evidence"] = got[1]
            return got[0], None

    cf = np.array([[float(x) for x in row] for row in c])
    nf = np.array([[float(x) for x in row] for row in n])
    muf = np.array([float(x) for x in mu])
    origin = cf[0].copy()

    def separated(w):
        """NO_EQUILIBRIUM from a wrench whose moments are about `origin`: moved to the
        input's origin and scaled back."""
        wf, wt = w
        o = [Fraction(float(x)) for x in origin]
        wf0 = [a - b for a, b in zip(wf, cross3(wt, o))]
        return Verdict.NO_EQUILIBRIUM, encode(Verdict.NO_EQUILIBRIUM, 3,
                                              wrench=(wf0, [x * Fraction(ctx.point_scale) for x in wt]))

    def algebraic(spec):
        """EQUILIBRIUM from a force over a real algebraic number (`closure.checker.algebraic`)."""
        verdict, cert = equilibrium(None)
        cert["algebraic_force"] = spec
        return verdict, cert
    M = _ray_basis(_kernel_basis(c, coincident), n, muf)
    # search levels (pyramid edges, shrink of the cones): tuning of float searches whose
    # finds are proved exactly, not error bounds (those are in `closure.exact.roundoff`)
    for level, (q, shrink) in enumerate([(8, 2.0 ** -10), (16, 2.0 ** -20), (64, 2.0 ** -30), (256, 2.0 ** -40)]):
        if level == 1:
            # 3. exact point tests in the planes that contain the contacts' line (or
            # point) and a cone axis: marginal equilibria of symmetric grasps live there
            got = _candidate_planes(ctx, coincident)
            if got is not None:
                details["evidence"] = "exact point test in a plane through the contacts"
                return equilibrium(got)
        got = _try_equilibrium(c, n, mu, M, nf, muf, q, shrink) if M is not None else None
        if got is not None:
            details["evidence"] = f"inscribed pyramids, {q} edges"
            return equilibrium(got)
        w = _try_separation(c, n, mu, cf - origin, nf, muf, q)
        if w is not None:
            details["evidence"] = f"circumscribed pyramids, {q} edges"
            return separated(w)
    # 5. the same two searches with exact second-order cones (Clarabel), for
    #    margins finer than the pyramids resolve
    got = _socp_equilibrium(c, n, mu, M, nf, muf) if M is not None else None
    if got is not None:
        details["evidence"] = "second-order cone program, forces"
        return equilibrium(got)
    w = _socp_separation(c, n, mu, cf - origin, nf, muf)
    if w is not None:
        details["evidence"] = "second-order cone program, wrench"
        return separated(w)
    # 6. the complete plane sweep (`closure.core.collinear_exact`): an equilibrium with
    #    W != 0 exists iff one of finitely many exact sample directions carries one
    if not coincident:
        from closure.core.collinear_exact import sweep

        got = swept["sweep"] if "sweep" in swept else sweep(c, n, mu)
        if got is not None and got[0] == "forces":
            details["evidence"] = "plane sweep, rational direction"
            return equilibrium(got[1])
        if got is not None and got[0] == "algebraic":
            details["evidence"] = "plane sweep, algebraic direction"
            return algebraic(got[1])
        if got is not None and got[0] == "none":
            # no equilibrium, so a strict separator exists: one in a sliver too thin to
            # round into, from the analytic centre followed in 320-bit balls
            from closure.core.collinear_thin import thin_separator

            w = thin_separator(c, n, mu)
            if w is not None:
                details["evidence"] = "analytic centre in 320-bit balls, wrench"
                return separated(w)
    else:
        from closure.core.collinear_coincident import coincident as _marginal_at_a_point

        got = _marginal_at_a_point(c, n, mu)
        if got is not None and got[0] == "forces":
            details["evidence"] = "dual boundary rays, rational"
            return equilibrium(got[1])
        if got is not None and got[0] == "algebraic":
            details["evidence"] = "dual boundary rays, algebraic"
            return algebraic(got[1])
        if got is not None and got[0] == "separator":
            # -h strictly in every dual cone: w = (-h, 0) separates (all contacts at one point)
            details["evidence"] = "dual boundary rays, separating wrench"
            return Verdict.NO_EQUILIBRIUM, encode(Verdict.NO_EQUILIBRIUM, 3,
                                                  wrench=([-x for x in got[1]], [Fraction(0)] * 3))
        if got is None:
            from closure.core.collinear_thin import thin_separator

            w = thin_separator(c, n, mu)
            if w is not None:
                details["evidence"] = "analytic centre in 320-bit balls, wrench"
                return Verdict.NO_EQUILIBRIUM, encode(Verdict.NO_EQUILIBRIUM, 3, wrench=w)
    raise ExactnessLimit(
        "collinear 3-D grasp: no exact evidence found for equilibrium or its absence "
        "(an exactly marginal case with irrational witnesses); closure will not guess"
    )


#: `_complete` goes first only for grasps whose exact inputs have at most this many bits in every
#: numerator and denominator: the sweep's polynomials grow with them (mu = 5e-324 has 1,075 bits,
#: and its root isolation took minutes where the searches' ray basis decides at once)
COMPLETE_FIRST_BITS = 160


def _small(*rows) -> bool:
    return all(max(x.numerator.bit_length(), x.denominator.bit_length()) <= COMPLETE_FIRST_BITS
               for r in rows for x in r)


def _complete(c, n, mu, coincident, swept):
    """(verdict, evidence) from step 6 alone where it proves one, else None (then the searches follow;
    swept["sweep"] keeps the sweep's answer for step 6). Only inputs of at most
    `COMPLETE_FIRST_BITS` bits a number. Proofs only: an equilibrium the sweep found and checked
    exactly, or the exactly checked separator of contacts at one point. The sweep's "none" is not
    taken as a verdict: its screen of the samples uses ball midpoints, a filter that a proof must
    not rest on, so a NO_EQUILIBRIUM still needs the separating wrench of the searches (or of
    step 6). Measured on the rows the batch kernel leaves: 10-15 ms a row, against 30-400 ms for
    the searches before it."""
    if not _small(*c, *n, mu):
        return None
    if not coincident:
        from closure.core.collinear_exact import sweep

        got = swept["sweep"] = sweep(c, n, mu)
        if got is None or got[0] == "none":
            return None
        return Verdict.EQUILIBRIUM, "plane sweep, " + ("rational" if got[0] == "forces" else "algebraic") + " direction"
    from closure.core.collinear_coincident import coincident as _marginal_at_a_point

    got = _marginal_at_a_point(c, n, mu)
    if got is None:
        return None
    if got[0] == "separator":
        return Verdict.NO_EQUILIBRIUM, "dual boundary rays, separating wrench"
    return Verdict.EQUILIBRIUM, "dual boundary rays, " + ("rational" if got[0] == "forces" else "algebraic")


def _nonzero(v):
    from closure.exact.surd import exact_sign

    return any(exact_sign(x) != 0 for x in v)


def _touching(ctx, a, mua, b, mub):
    """Candidate directions in both cones (axes a, b): the axes themselves, and the
    ray where the cones touch when their half-angles add up to the angle between
    the axes, ``sin(alpha_b) a/|a| + sin(alpha_a) b/|b|``, scaled to
    ``mu_b sqrt((1+mu_a^2)|b|^2) a + mu_a sqrt((1+mu_b^2)|a|^2) b`` (exact, in a
    quadratic extension)."""
    r1 = ctx.field.root((1 + mua * mua) * dot(b, b))
    r2 = ctx.field.root((1 + mub * mub) * dot(a, a))
    return [list(a), list(b), [mub * r1 * x + mua * r2 * y for x, y in zip(a, b)]]


def _candidate_planes(ctx, coincident):
    """Exact planar point tests in the candidate planes; internal forces or None."""
    from closure.core.friction_cone import Cone, form_uv, plane_cone
    from closure.core.point_test import run_point_test
    from closure.exact.filtered import AF

    def sub(a, b):
        return [x - y for x, y in zip(a, b)]

    def scale(k, v):
        return [k * x for x in v]

    other = 1 if ctx.c[1].tolist() != ctx.c[0].tolist() else 2

    def setups(c, n):
        """[(e1, e2, per-contact (u, v, Y1, Y2) or (e1, None, Y1, None)), m]"""
        out = []
        if coincident:
            for i in range(3):
                for j in range(i + 1, 3):
                    e1, e2 = n[i], n[j]
                    per = [(e1, e2, [1, 0, 0, 0], [0, 1, 0, 0]), (e1, e2, [0, 0, 1, 0], [0, 0, 0, 1]),
                           (scale(-1, e1), scale(-1, e2), [1, 0, 1, 0], [0, 1, 0, 1])]
                    out.append((e1, e2, per, 4))
            return out
        ell = sub(c[other], c[0])
        t = [dot(sub(ci, c[0]), ell) for ci in c]
        gamma = [t[1] - t[2], t[2] - t[0], t[0] - t[1]]
        ll = dot(ell, ell)
        for ni in n:
            for m in ([ll * a - dot(ni, ell) * b for a, b in zip(ni, ell)], cross3(ell, ni)):
                Y1s = [[1, 0, 0], [0, 1, 0], [-1, -1, 0]]
                per = [(ell, scale(gamma[i], m), Y1s[i], [0, 0, 1]) for i in range(3)]
                out.append((ell, m, per, 3))
        return out

    c_af, n_af = ctx.cf, ctx.nf
    c_ex, n_ex, mu_ex = ctx.exact
    plans_af, plans_ex = setups(c_af, n_af), setups(c_ex, n_ex)
    for (_e1, _e2, per, m), (e1x, e2x, perx, _) in zip(plans_af, plans_ex):
        if not any(x != 0 for x in cross3(e1x, e2x)):
            continue  # the two vectors do not span a plane
        cones = []
        for i in range(3):
            u, v, Y1, Y2 = per[i]
            ux, vx, _, _ = perx[i]
            if not any(x != 0 for x in vx):  # gamma_i = 0: this contact pushes along the line only
                rows_ex = []
                if in_cone(ux, n_ex[i], mu_ex[i]):
                    rows_ex.append(list(Y1))
                if in_cone([-x for x in ux], n_ex[i], mu_ex[i]):
                    rows_ex.append([-y for y in Y1])
                if not rows_ex:
                    rows_ex = [list(Y1), [-y for y in Y1]]
                rows_af = [[AF(float(y)) for y in r] for r in rows_ex]
                cones.append(Cone(ConeKind.LINE, rows_af, rows_ex, [], [], [True] * len(rows_ex)))
                continue
            fa = form_uv(u, v, n_af[i], ctx.muf[i])
            fx = form_uv(ux, vx, n_ex[i], mu_ex[i])

            def embed(r2, z, Y1=Y1, Y2=Y2):
                return [r2[0] * a + r2[1] * b for a, b in zip(Y1, Y2)]

            cones.append(plane_cone(ctx, fa, lambda fx=fx: fx, embed))
        rows_af = [r for k in cones for r in k.rows]
        gen = [g for k in cones for g in k.generating]
        res = run_point_test(ctx, rows_af, lambda cones=cones: [r for k in cones for r in k.rows_exact()], gen, m)
        if not res.nonempty:
            continue
        from closure.core.certificate import some_point

        x = some_point(res)
        forces = []
        for i in range(3):
            ux, vx, Y1, Y2 = perx[i]
            y1 = sum((a * b for a, b in zip(Y1, x)), Fraction(0))
            y2 = sum((a * b for a, b in zip(Y2, x)), Fraction(0)) if Y2 is not None else 0
            forces.append([y1 * a + y2 * b for a, b in zip(ux, vx)])
        return forces
    return None


def _kernel_basis(c, coincident):
    """Exact internal forces f_i = sum_k x_k M[i][k] of collinear or coincident contacts.

    Collinear: f_i = a_i l + gamma_i q, sum a_i = 0, q ⟂ l (x = a_0, a_1, q_1, q_2).
    Coincident: any f_0, f_1 and f_2 = -f_0 - f_1 (x in R^6).
    """
    z = Fraction(0)
    if coincident:
        e = [[Fraction(int(j == k)) for k in range(3)] for j in range(3)]
        ne = [[-x for x in v] for v in e]
        zero = [z, z, z]
        return [e + [zero] * 3, [zero] * 3 + e, ne + ne]
    j = 1 if c[1] != c[0] else 2
    ell = [a - b for a, b in zip(c[j], c[0])]
    k = min(range(3), key=lambda t: abs(ell[t]))
    ek = [Fraction(int(t == k)) for t in range(3)]
    b1 = cross3(ell, ek)
    b2 = cross3(ell, b1)
    t = [dot([a - b for a, b in zip(ci, c[0])], ell) for ci in c]
    gamma = [t[1] - t[2], t[2] - t[0], t[0] - t[1]]
    zero = [z, z, z]
    along = [[ell, zero], [zero, ell], [[-x for x in ell]] * 2]
    return [along[i] + [[gamma[i] * x for x in b1], [gamma[i] * x for x in b2]] for i in range(3)]


def _ray_basis(M, n, muf):
    """The kernel basis restricted, exactly, to forces along n_i at the contacts searched as
    rays (mu_i < _RAY_MU): rounded coordinates then keep those forces exactly on their rays
    (float equality rows did not, so no rational witness survived). None if only zero is left."""
    rays = [i for i in range(3) if muf[i] < _RAY_MU]
    if not rays:
        return M
    m = len(M[0])
    rows = [cross3(n[i], M[i][k]) for i in rays for k in range(m)]  # per (i, k): 3 values
    eqs = [[rows[a * m + k][j] for k in range(m)] for a in range(len(rays)) for j in range(3)]
    Z = nullspace(eqs, m)
    if not Z:
        return None
    return [[[sum((z[k] * M[i][k][j] for k in range(m)), Fraction(0)) for j in range(3)] for z in Z]
            for i in range(3)]


def _try_equilibrium(c, n, mu, M, nf, muf, q, shrink):
    """LP over inscribed pyramids (facets), in exact internal-force coordinates.

    Maximises the smallest facet slack t with the forces normalised; if t > 0
    the rounded coordinates give forces that are internal by construction and
    are then checked against the true cones exactly.
    """
    from scipy.optimize import linprog

    m = len(M[0])
    Mf = [_floats(cols) for cols in M]  # 3 x m per contact (transposed below)
    if any(a is None for a in Mf):  # a basis beyond the float range (e.g. a subnormal normal)
        return None
    Mf = [a.T for a in Mf]
    rows, norm_row = [], np.zeros(m)
    for i in range(3):
        nh = nf[i] / np.linalg.norm(nf[i])
        norm_row += nh @ Mf[i]
        if muf[i] < _RAY_MU:  # a ray, or so close to one that its pyramid has no facets
            # a ray: f_i = s n exactly by the basis (`_ray_basis`), and f.n >= t
            rows.append(("ge", nh @ Mf[i]))
            continue
        g = _pyramid(nf[i], muf[i], q, 1.0 - shrink)
        for a in range(q):
            facet = np.cross(g[a], g[(a + 1) % q])
            top = np.max(np.abs(facet))
            if not top > 0:  # adjacent edges equal in floats (a cone too thin for q edges)
                continue
            facet = facet / top  # |facet| ~ sin(alpha): scale before the norm
            if facet @ nh < 0:
                facet = -facet
            rows.append(("ge", facet / np.linalg.norm(facet) @ Mf[i]))
    if not all(np.all(np.isfinite(r)) for _, r in rows):
        return None
    A_ub = np.array([np.r_[-r, 1.0] for kind, r in rows if kind == "ge"])
    eqs = [np.r_[r, 0.0] for kind, r in rows if kind == "eq"] + [np.r_[norm_row, 0.0]]
    b_eq = np.zeros(len(eqs))
    b_eq[-1] = 1.0
    res = linprog(np.r_[np.zeros(m), -1.0], A_ub=A_ub, b_ub=np.zeros(len(A_ub)), A_eq=np.array(eqs), b_eq=b_eq,
                  bounds=[(None, None)] * m + [(None, 1.0)], method="highs")
    if res.status != 0 or res.x[-1] < 0:
        return None
    x = [Fraction(float(v)) for v in res.x[:m]]
    forces = [[sum((x[k] * M[i][k][j] for k in range(m)), Fraction(0)) for j in range(3)] for i in range(3)]
    if not any(v != 0 for f in forces for v in f):
        return None
    if all(in_cone(f, n[i], mu[i]) for i, f in enumerate(forces)):
        return forces
    return None


def _clarabel(q, A, b, cones):
    """Solve min q.z s.t. A z + s = b, s in cones; z or None. Only a search: the
    caller proves what it finds exactly."""
    from closure.core.conic import solve

    return solve(q, A, b, cones, tol=1e-12)


def _assemble(zero, nonneg, socs, nvar):
    """Rows of A z + s = b in Clarabel's order: zero cone, nonnegative cone, SOCs.

    Each entry is (row, b); socs is a list of blocks of such entries. The cones are
    `closure.core.conic` (kind, size) pairs.
    """
    from closure.core.conic import NONNEG, SOC, ZERO

    entries = list(zero) + list(nonneg) + [e for block in socs for e in block]
    A = np.array([r for r, _ in entries]).reshape(len(entries), nvar)
    b = np.array([v for _, v in entries], dtype=float)
    cones = []
    if zero:
        cones.append((ZERO, len(zero)))
    if nonneg:
        cones.append((NONNEG, len(nonneg)))
    cones += [(SOC, len(block)) for block in socs]
    return A, b, cones


def _socp_equilibrium(c, n, mu, M, nf, muf):
    """max t: f = M x internal, mu n.f_i - t >= |P_i f_i|, sum n.f = 1, t <= 1."""
    m = len(M[0])
    Mf = [_floats(cols) for cols in M]
    if any(a is None for a in Mf):
        return None
    Mf = [a.T for a in Mf]
    zero, nonneg, socs = [], [], []
    norm = np.zeros(m + 1)
    for i in range(3):
        nh, t1, t2 = _frame(nf[i])
        norm[:m] += nh @ Mf[i]
        if muf[i] < _RAY_MU:  # a ray, or so close to one that its pyramid has no facets
            nonneg.append((np.r_[-(nh @ Mf[i]), 1.0], 0.0))  # s = n.f - t >= 0
            continue
        socs.append([(np.r_[-muf[i] * (nh @ Mf[i]), 1.0], 0.0), (np.r_[-(t1 @ Mf[i]), 0.0], 0.0),
                     (np.r_[-(t2 @ Mf[i]), 0.0], 0.0)])
    zero.append((norm, 1.0))
    nonneg.append((np.r_[np.zeros(m), 1.0], 1.0))  # t <= 1 keeps the problem bounded
    A, b, cones = _assemble(zero, nonneg, socs, m + 1)
    q = np.zeros(m + 1)
    q[-1] = -1.0
    z = _clarabel(q, A, b, cones)
    if z is None or z[-1] <= 0:
        return None
    x = [Fraction(float(v)) for v in z[:m]]
    forces = [[sum((x[k] * M[i][k][j] for k in range(m)), Fraction(0)) for j in range(3)] for i in range(3)]
    if any(v != 0 for f in forces for v in f) and all(in_cone(f, n[i], mu[i]) for i, f in enumerate(forces)):
        return forces
    return None


#: from this friction coefficient on, a cone's dual is thinner than rounding resolves
#: (half-angle atan(1/mu)); the wrench searches then keep -g_i exactly along n_i
_THIN_DUAL_MU = 2.0 ** 24


def _axis_basis(c, n, mu):
    """Exact basis Z (list of 6-vectors) of the wrenches w with g_i = w_f + w_t x (c_i - c_0)
    parallel to n_i at every contact whose dual cone is too thin to round into (mu_i large):
    there -g_i = lambda n_i, lambda > 0, is strictly inside K_i*. (thin indices, Z) or None."""
    thin = [i for i in range(3) if mu[i] >= _THIN_DUAL_MU]
    basis = [[Fraction(int(j == k)) for j in range(6)] for k in range(6)]
    if not thin:
        return thin, basis
    ce = [[x - y for x, y in zip(row, c[0])] for row in c]
    cols = []
    for e in basis:
        col = []
        for i in thin:
            g = [a + b for a, b in zip(e[:3], cross3(e[3:], ce[i]))]
            col += cross3(n[i], g)
        cols.append(col)
    rows = [[cols[k][r] for k in range(6)] for r in range(len(cols[0]))]
    Z = nullspace(rows, 6)
    return (thin, Z) if Z else None


def _socp_separation(c, n, mu, cf, nf, muf):
    """max s: h_i = -(w_f + w_t x c_i), h_i.n_i - s >= mu_i |P_i h_i|, |w| <= 1
    (w = Z y, Z from `_axis_basis`)."""
    got = _axis_basis(c, n, mu)
    if got is None:
        return None
    thin, Z = got
    Zf = _floats(Z)
    if Zf is None:
        return None
    Zf = Zf.T  # 6 x r
    r = Zf.shape[1]
    nonneg, socs = [], []
    for i in range(3):
        nh, t1, t2 = _frame(nf[i])
        cx = np.array([[0.0, -cf[i][2], cf[i][1]], [cf[i][2], 0.0, -cf[i][0]], [-cf[i][1], cf[i][0], 0.0]])
        H = -np.hstack([np.eye(3), -cx]) @ Zf  # h = H y
        if muf[i] < _RAY_MU or i in thin:  # a ray (or nearly), or a dual kept on its axis
            nonneg.append((np.r_[-(nh @ H), 1.0], 0.0))
            continue
        socs.append([(np.r_[-(nh @ H), 1.0], 0.0), (np.r_[-muf[i] * (t1 @ H), 0.0], 0.0),
                     (np.r_[-muf[i] * (t2 @ H), 0.0], 0.0)])
    for k in range(r + 1):
        e = np.zeros(r + 1)
        e[k] = 1.0
        nonneg.append((e, 1.0))
        if k < r:
            nonneg.append((-e, 1.0))
    A, b, cones = _assemble([], nonneg, socs, r + 1)
    q = np.zeros(r + 1)
    q[-1] = -1.0
    z = _clarabel(q, A, b, cones)
    if z is None or z[-1] <= 0:
        return None
    y = [Fraction(float(x)) for x in z[:r]]
    w = [sum((yk * zk[j] for yk, zk in zip(y, Z)), Fraction(0)) for j in range(6)]
    wf, wt = w[:3], w[3:]
    ce = [[x - y for x, y in zip(row, c[0])] for row in c]
    for i in range(3):
        g = [a + b for a, b in zip(wf, cross3(wt, ce[i]))]
        if not in_dual([-x for x in g], n[i], mu[i], strict=True):
            return None
    return wf, wt


def _try_separation(c, n, mu, cf, nf, muf, q):
    from scipy.optimize import linprog

    got = _axis_basis(c, n, mu)
    if got is None:
        return None
    thin, Z = got
    Zf = _floats(Z)
    if Zf is None:
        return None
    Zf = Zf.T  # 6 x r
    r = Zf.shape[1]
    rows = []
    for i in range(3):
        if muf[i] < _RAY_MU or i in thin:  # a ray (or nearly), or a dual kept on its axis
            cand = [nf[i] / np.linalg.norm(nf[i])]
        else:
            # circumscribed, with a float margin of 2^-20: only a search (the wrench is checked exactly)
            cand = _pyramid(nf[i], muf[i], q, 1.0 / math.cos(math.pi / q) * (1 + 2.0 ** -20))
        for g in cand:
            rows.append(_wrench(cf[i], g))
    A = np.array(rows) @ Zf
    if not np.all(np.isfinite(A)):
        return None
    # max t s.t. A y + t <= 0, |y| <= 1
    A_ub = np.hstack([A, np.ones((len(rows), 1))])
    res = linprog(np.r_[np.zeros(r), -1.0], A_ub=A_ub, b_ub=np.zeros(len(rows)),
                  bounds=[(-1, 1)] * r + [(None, 1)], method="highs")
    if res.status != 0 or res.x[-1] <= 0:
        return None
    y = [Fraction(float(x)) for x in res.x[:r]]
    w = [sum((yk * zk[j] for yk, zk in zip(y, Z)), Fraction(0)) for j in range(6)]
    wf, wt = w[:3], w[3:]
    ce = [[x - y for x, y in zip(row, c[0])] for row in c]
    for i in range(3):
        g = [a + b for a, b in zip(wf, cross3(wt, ce[i]))]
        if not in_dual([-x for x in g], n[i], mu[i], strict=True):
            return None
    return wf, wt
