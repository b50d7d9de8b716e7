"""3-D grasps with k >= 4 contacts: floats propose, exact arithmetic decides.

docs/design.md, section "3-D grasps with four or more contacts". There is no geometric
procedure for k >= 4 in the paper, so the decision is a search for a certificate that is
then proved exactly; the verdict is the verdict of the certificate that passes:

* FORCE_CLOSURE: an internal force with every f_i in the relative interior of its cone
  (the contacts of S, those with a nonzero force) and G mapping the cones' span on S onto
  R^6 (rank 6, exact). Found from the exact-cone margin SOCP's primal (rounded to short
  dyadic rationals, projected exactly onto G f = 0), else from a three-contact subset in
  force closure (`closure.core.decide.decide`, exact; zero forces at the other contacts).
* NO_EQUILIBRIUM: a wrench w with -g_i in the interior of K_i* at every contact,
  ``g_i = w_f + w_t x c_i``: the SOCP's dual wrench rounded, else a subset's strict
  wrench when it also separates the other contacts.
* EQUILIBRIUM: a nonzero internal force in the closed cones (the rounded primal, an
  antipodal pair, a subset's equilibrium force) and a nonzero wrench with -g_i in K_i*
  (a left null vector of G on the cones' span, the pure torque about the line through two
  contacts, the rounded dual, a subset's wrench extended to the other contacts).

Where nothing passes, `closure.ExactnessLimit` is raised with the solver's margin bracket;
a float never decides. Time: at most 2 x SUBSETS three-contact subsets are screened (the most
loaded first); the worst cases measured at k = 16 (grasps that reach the subsets, the face
search and the central path) take 1.5 s (an EQUILIBRIUM) and 4.2 s (an ExactnessLimit) of CPU;
grasps mixing scales 2^-1000..2^1000 took up to 8.8 s at k <= 8 (docs/design.md).
The three certificate kinds exclude one another, so the order of
the searches changes only the time and the certificate, never the verdict.

Input: any object with ``points`` (k, 3), ``normals`` (k, 3) and ``mu`` (k,) float arrays
(a `closure.Grasp`), k >= 4; every float is taken exactly. The margin problem is the one of
`oracles.socp` (which closure's core never imports) for k contacts:

    maximise t  s.t.  G f = 0,  sum_i n^_i . f_i = 1,  t <= 1,
                      mu_i (n^_i . f_i) - t >= |T_i f_i|         (mu_i > 0)
                      T_i f_i = 0,  n^_i . f_i >= t               (mu_i = 0)

with unit normals n^_i, tangent frames T_i, moments about the float centroid o divided
by a power of two r (exact maps back to the input frame) and mu_i clamped to MU_SOLVER.
Floats are formed only from data scaled by powers of two into range; a float that cannot be
formed declines that construction, never raises.
"""

from __future__ import annotations

import math
from fractions import Fraction
from itertools import combinations

import numpy as np

from closure.core.certificate import encode, rational_str
from closure.core.cone import in_cone, in_dual
from closure.errors import ExactnessLimit
from closure.exact.vector import cross3, nullspace
from closure.verdict import Verdict

__all__ = ["decide", "SOLVES", "STATUSES", "BAND", "MU_SOLVER", "SUBSETS"]

#: The solves tried in turn (Clarabel settings) until a rounded answer verifies: Clarabel's
#: defaults written out; tighter tolerances with more refinement; no equilibration and less
#: regularisation (for the rare problem the first two end with MaxIterations or
#: InsufficientProgress).
SOLVES = (
    {"tol_gap_abs": 1e-8, "tol_gap_rel": 1e-8, "tol_feas": 1e-8, "max_iter": 200},
    {"tol_gap_abs": 1e-12, "tol_gap_rel": 1e-12, "tol_feas": 1e-12, "max_iter": 400,
     "iterative_refinement_reltol": 1e-15, "iterative_refinement_abstol": 1e-15},
    {"tol_gap_abs": 1e-10, "tol_gap_rel": 1e-10, "tol_feas": 1e-10, "max_iter": 500,
     "equilibrate_enable": False, "static_regularization_constant": 1e-10},
)
#: Clarabel's statuses, all of them: "solved" answers are rounded and checked, "infeasible" ones
#: offer their dual ray as a separating wrench, "failed" ones offer nothing. A status not in the
#: table is a failure.
STATUSES = {"Solved": "solved", "AlmostSolved": "solved", "PrimalInfeasible": "infeasible",
            "AlmostPrimalInfeasible": "infeasible", "DualInfeasible": "failed",
            "AlmostDualInfeasible": "failed", "MaxIterations": "failed", "MaxTime": "failed",
            "NumericalError": "failed", "InsufficientProgress": "failed",
            "CallbackTerminated": "failed", "Unsolved": "failed"}
#: |t| below this counts as "marginal" for choosing which searches to try first (only an order:
#: nothing is decided from t).
BAND = 1e-7
#: Significant bits kept when rounding a float proposal (short certificates first, then all 53).
BITS = (20, 53)
#: The largest friction coefficient the float solver sees: a cone with mu >= 2^20 is within
#: 1e-6 rad of a half-space, and Clarabel ends in NumericalError on every setting once some
#: mu reaches about 1e15. The solver's cone with mu clamped lies inside the true one, so its
#: forces stay proposals for FORCE_CLOSURE; every exact test uses the true mu.
MU_SOLVER = 2.0 ** 20


# ---- exact data -------------------------------------------------------------------------------

class _Exact:
    """The grasp as Fractions (input frame) and the exact span columns of G."""

    def __init__(self, grasp):
        self.P = np.asarray(grasp.points, dtype=np.float64)
        self.N = np.asarray(grasp.normals, dtype=np.float64)
        self.M = np.asarray(grasp.mu, dtype=np.float64)
        self.k = self.P.shape[0]
        self.c = [[Fraction(float(x)) for x in row] for row in self.P]
        self.n = [[Fraction(float(x)) for x in row] for row in self.N]
        self.mu = [Fraction(float(m)) for m in self.M]
        self._columns = [None] * self.k
        self.full_rank = None  # set by _decide

    def columns(self, i):
        """Wrenches (f, c_i x f) of a basis f of cone i's span: e_0, e_1, e_2, or the normal."""
        if self._columns[i] is None:
            self._columns[i] = self._make_columns(i)
        return self._columns[i]

    def _make_columns(self, i):
        c = self.c[i]
        basis = [self.n[i]] if self.mu[i] == 0 else [
            [Fraction(int(j == m)) for m in range(3)] for j in range(3)]
        return [list(f) + cross3(c, f) for f in basis]

    def g(self, wf, wt, i):
        """g_i = w_f + w_t x c_i."""
        t = cross3(wt, self.c[i])
        return [a + b for a, b in zip(wf, t)]


def _rank(cols) -> int:
    import flint

    if not cols:
        return 0
    return flint.fmpq_mat(len(cols), 6, [_fq(x) for col in cols for x in col]).rank()


def _fq(x: Fraction):
    import flint

    return flint.fmpq(x.numerator, x.denominator)


def _fr(q) -> Fraction:
    return Fraction(int(q.p), int(q.q))


def _round(x: float, bits: int) -> Fraction:
    """x rounded to `bits` significant bits, as an exact dyadic Fraction (0 for non-finite x)."""
    if not math.isfinite(x) or x == 0.0:
        return Fraction(0)
    m, e = math.frexp(x)
    return Fraction(round(m * (1 << bits))) * Fraction(2) ** (e - bits)


# ---- the margin problem -----------------------------------------------------------------------

class _Float:
    """Float data of the margin problem: origin o, length r (a power of two), unit normals, frames."""

    def __init__(self, X: _Exact):
        from closure.core.context import _pow2_scale

        # points scaled exactly by a power of two first, so that tiny and huge grasps give the
        # solver numbers near 1 (subnormal inputs included)
        P, scale = _pow2_scale(X.P)
        k = X.k
        o = [0.0, 0.0, 0.0]
        for i in range(k):
            for j in range(3):
                o[j] += float(P[i, j])
        self.o = [x / k for x in o]
        rad = 0.0  # the largest coordinate difference to o (no squares: they could overflow)
        for i in range(k):
            for j in range(3):
                rad = max(rad, abs(float(P[i, j]) - self.o[j]))
        self.r = 2.0 ** math.frexp(rad)[1] if rad > 0 and math.isfinite(rad) else 1.0
        self.p = [[(float(P[i, j]) - self.o[j]) / self.r for j in range(3)] for i in range(k)]
        # the solver's origin and length in the input's units, exactly
        self.o_exact = [Fraction(x) / scale for x in self.o]
        self.r_exact = Fraction(self.r) / scale
        self.units, self.frames = [], []
        for i in range(k):
            v = [float(x) for x in X.N[i]]
            s = max(abs(x) for x in v)
            v = [x / s for x in v]
            ln = math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
            u = [x / ln for x in v]
            j = min(range(3), key=lambda m: abs(u[m]))
            e = [0.0, 0.0, 0.0]
            e[j] = 1.0
            t1 = _fcross(u, e)
            lt = math.sqrt(t1[0] * t1[0] + t1[1] * t1[1] + t1[2] * t1[2])
            t1 = [x / lt for x in t1]
            self.units.append(u)
            self.frames.append([t1, _fcross(u, t1)])

    def finite(self) -> bool:
        vals = [self.r] + [x for row in self.p for x in row] + [x for row in self.units for x in row]
        return all(math.isfinite(x) for x in vals)


def _fcross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def _solve(X: _Exact, F: _Float, settings: dict):
    """(status, x (3k+1: the forces, then t) or None, z of the six balance rows or None,
    (lower, upper) bracket of t). A frictionless contact has one variable, its normal force."""
    import clarabel
    from scipy import sparse

    k = X.k
    start, width = [], []
    nv = 0
    for i in range(k):
        start.append(nv)
        width.append(1 if float(X.M[i]) == 0.0 else 3)
        nv += width[-1]
    nv += 1

    def put(r, i, vec):  # the row's coefficients of f_i = vec . (force)
        if width[i] == 1:
            u = F.units[i]
            r[start[i]] = vec[0] * u[0] + vec[1] * u[1] + vec[2] * u[2]
        else:
            r[start[i]:start[i] + 3] = vec

    zero, zb, nonneg, nb, socs = [], [], [], [], []
    for j in range(6):  # balance: sum f = 0, sum p_i x f_i = 0
        r = np.zeros(nv)
        for i in range(k):
            if j < 3:
                put(r, i, [float(j == m) for m in range(3)])
            else:  # row j-3 of the cross-product matrix of p_i
                p = F.p[i]
                put(r, i, ((0.0, -p[2], p[1]), (p[2], 0.0, -p[0]), (-p[1], p[0], 0.0))[j - 3])
        zero.append(r)
        zb.append(0.0)
    norm = np.zeros(nv)
    for i in range(k):
        u, T, mu = F.units[i], F.frames[i], min(float(X.M[i]), MU_SOLVER)
        put(norm, i, u)
        if width[i] == 1:  # n.f >= t
            r = np.zeros(nv)
            r[start[i]] = -1.0
            r[-1] = 1.0
            nonneg.append(r)
            nb.append(0.0)
            continue
        head = np.zeros(nv)
        put(head, i, [-mu * x for x in u])
        head[-1] = 1.0
        block = [head]
        for trow in T:
            r = np.zeros(nv)
            put(r, i, [-x for x in trow])
            block.append(r)
        socs.append(block)
    zero.append(norm)
    zb.append(1.0)
    cap = np.zeros(nv)
    cap[-1] = 1.0
    nonneg.append(cap)
    nb.append(1.0)
    rows = zero + nonneg + [r for block in socs for r in block]
    A = np.array(rows)
    b = np.array(zb + nb + [0.0] * sum(len(bl) for bl in socs))
    if not (np.all(np.isfinite(A)) and np.all(np.isfinite(b))):
        return "NonFiniteData", None, None, None
    cones = [clarabel.ZeroConeT(len(zero)), clarabel.NonnegativeConeT(len(nonneg))]
    cones += [clarabel.SecondOrderConeT(len(bl)) for bl in socs]
    q = np.zeros(nv)
    q[-1] = -1.0
    s = clarabel.DefaultSettings()
    s.verbose = False
    for key, v in settings.items():
        setattr(s, key, v)
    solver = clarabel.DefaultSolver(sparse.csc_matrix((nv, nv)), q, sparse.csc_matrix(A), b, cones, s)
    sol = solver.solve()
    status = str(sol.status)
    y = np.array(sol.x, dtype=float)
    z = np.array(sol.z, dtype=float)[:6]
    lo, hi = sorted((-float(sol.obj_val), -float(sol.obj_val_dual)))
    bracket = [lo, hi] if math.isfinite(lo) and math.isfinite(hi) else None  # JSON-ready
    x = None
    if y.size == nv and np.all(np.isfinite(y)):
        x = np.zeros(3 * k + 1)
        for i in range(k):
            if width[i] == 1:
                x[3 * i:3 * i + 3] = [y[start[i]] * a for a in F.units[i]]
            else:
                x[3 * i:3 * i + 3] = y[start[i]:start[i] + 3]
        x[-1] = y[-1]
    z = z if z.size == 6 and np.all(np.isfinite(z)) and np.any(z) else None
    return status, x, z, bracket


# ---- exact certificates from float proposals --------------------------------------------------

def _project(X: _Exact, S, forces):
    """Exact internal forces on the contacts S nearest the rational `forces` (k rows), or None.

    Frictionless contacts keep f_i = lambda_i n_i; the others are free. The correction is the
    orthogonal projection onto ker G (in those variables) with G restricted to a basis of its
    rows, in rational arithmetic (python-flint).
    """
    import flint

    cols, var = [], []  # var: (contact, None) for lambda, (contact, j) for a coordinate
    x = []
    for i in S:
        if X.mu[i] == 0:
            nn = sum(v * v for v in X.n[i])
            lam = sum(a * b for a, b in zip(forces[i], X.n[i])) / nn
            cols.append(X.columns(i)[0])
            var.append((i, None))
            x.append(lam)
        else:
            for j, col in enumerate(X.columns(i)):
                cols.append(col)
                var.append((i, j))
                x.append(forces[i][j])
    m = len(cols)
    G = flint.fmpq_mat(6, m, [_fq(cols[v][r]) for r in range(6) for v in range(m)])
    xv = flint.fmpq_mat(m, 1, [_fq(a) for a in x])
    rows = []  # a basis of G's rows
    for r in range(6):
        trial = rows + [r]
        sub = flint.fmpq_mat(len(trial), m, [G[a, v] for a in trial for v in range(m)])
        if sub.rank() == len(trial):
            rows = trial
    if rows:
        A = flint.fmpq_mat(len(rows), m, [G[a, v] for a in rows for v in range(m)])
        At = A.transpose()
        y = (A * At).solve(A * xv)
        xv = xv - At * y
        if any((G * xv)[r, 0] != 0 for r in range(6)):  # pragma: no cover (exact by construction)
            return None
    out = [[Fraction(0)] * 3 for _ in range(X.k)]
    for v, (i, j) in enumerate(var):
        val = _fr(xv[v, 0])
        if j is None:
            out[i] = [val * a for a in X.n[i]]
        else:
            out[i][j] = val
    return out


def _forces_ok(X: _Exact, forces, strict: bool) -> bool:
    """Every f_i in its closed cone (strict: every nonzero one in the relative interior; a
    frictionless contact's force a positive multiple of its normal), not all zero."""
    if not any(x for f in forces for x in f):
        return False
    for i, f in enumerate(forces):
        if strict and not any(f):
            continue
        if X.mu[i] == 0 and strict:
            if not _positive_multiple(f, X.n[i]):
                return False
        elif not in_cone(f, X.n[i], X.mu[i], strict=strict):
            return False
    return True


def _positive_multiple(f, n) -> bool:
    if any(x for x in cross3(f, n)):
        return False
    return sum(a * b for a, b in zip(f, n)) > 0


def _wrench_ok(X: _Exact, wf, wt, strict: bool, contacts=None) -> bool:
    """-g_i in K_i* (its interior if strict) at every contact (or those given); w nonzero."""
    if not any(wf) and not any(wt):
        return False
    for i in range(X.k) if contacts is None else contacts:
        h = [-a for a in X.g(wf, wt, i)]
        if not in_dual(h, X.n[i], X.mu[i], strict=strict):
            return False
    return True


def _primal_candidates(X, F, x):
    """Rational forces from the solver's primal, one rounding per entry of BITS."""
    for bits in BITS:
        forces = [[_round(float(x[3 * i + j]), bits) for j in range(3)] for i in range(X.k)]
        yield bits, _project(X, range(X.k), forces)


def _wrench_from(F: _Float, z, bits: int, sign: int):
    """The solver's balance multipliers as an exact input-frame wrench (w_f, w_t)."""
    wf = [_round(sign * float(v), bits) for v in z[:3]]
    wt = [_round(sign * float(v), bits) / F.r_exact for v in z[3:]]
    wf = [a - b for a, b in zip(wf, cross3(wt, F.o_exact))]  # torque about o -> about the origin
    return wf, wt


def _dual_candidates(F, z):
    for bits in BITS:
        for sign in (1, -1):
            yield bits, _wrench_from(F, z, bits, sign)


def _spans(X: _Exact, forces) -> bool:
    """G restricted to the span of the cones with a nonzero force has rank 6 (exact)."""
    S = [i for i, f in enumerate(forces) if any(f)]
    if len(S) == X.k and X.full_rank is not None:
        return X.full_rank
    return _rank([c for i in S for c in X.columns(i)]) == 6


def _forces(X, F, primal, screened, cert_of):
    """Nonzero internal forces in the closed cones, lazily: (rows as certificate numbers,
    radicands, path, the exact forces or None if algebraic, and for a subset's force its
    loaded contacts and rational wrench or None). The rounded primal, every antipodal pair,
    every subset's equilibrium force."""
    def rows(forces):
        return [[rational_str(x) for x in f] for f in forces]

    if primal is not None:
        for bits, f in _primal_candidates(X, F, primal):
            if f is not None and _forces_ok(X, f, False):
                yield rows(f), None, f"primal{bits}", f, None
                break
    for pair, f in _antipodal(X):
        yield rows(f), None, f"antipodal{list(pair)}", f, None
    for v, t3, sub in screened:
        if v is Verdict.EQUILIBRIUM:
            cert = cert_of(t3, sub)
            if cert is not None and "internal_force" in cert:
                ext = _extend(cert, t3, X.k)["internal_force"]
                exact = None
                if "radicands" not in cert:
                    exact = [[_parse(x) for x in r] for r in ext]
                S = [i for i, r in enumerate(ext) if r != ["0", "0", "0"]]
                yield ext, cert.get("radicands"), f"subset{list(t3)}", exact, (S, _rational_wrench(cert))


def _find_wrench(X, F, duals, screened, cert_of):
    """((w_f, w_t), path) of a rational nonzero wrench with every -g_i in K_i*, or None."""
    w = None if X.full_rank else _null_wrench(X)
    if w is not None and _wrench_ok(X, *w, False):
        return w, "null"
    for wf, wt in _pair_torques(X):
        if _wrench_ok(X, wf, wt, False):
            return (wf, wt), "pair-torque"
    for z in duals:
        for bits, (wf, wt) in _dual_candidates(F, z):
            if _wrench_ok(X, wf, wt, False):
                return (wf, wt), f"dual{bits}"
    for _v, t3, sub in screened:
        cert = cert_of(t3, sub)
        w = _rational_wrench(cert) if cert is not None else None
        if w is not None and _wrench_ok(X, *w, False):
            return w, f"subset{list(t3)}"
    return None


#: How many three-contact subsets are screened, in each of the two lists (the non-collinear
#: triples, for a force closure; the others, for wrenches and forces), the most loaded by the
#: solver's forces first: all of them up to k = 7 (C(7, 3) = 35), and a bound on the time
#: beyond (docs/design.md, "3-D grasps with four or more contacts": measured worst cases).
SUBSETS = 40

#: How many equilibrium forces the face search (`_face_wrench`) tries before giving up.
FACE_TRIES = 24


def _equilibrium(X, F, primal, duals, screened, cert_of):
    """(certificate, path) of an EQUILIBRIUM, or None: the first force with a wrench that
    needs no force, else each force in turn with the wrenches on its face (`_face_wrench`)."""
    gen = _forces(X, F, primal, screened, cert_of)
    first = next(gen, None)
    if first is None:
        return None

    def cert(force, w, wpath):
        rows, rads, fpath = force[:3]
        out = encode(Verdict.EQUILIBRIUM, 3, wrench=w)
        out["internal_force"] = rows
        if rads:
            out["radicands"] = rads
        keys = ("format", "verdict", "dimension", "internal_force", "wrench", "radicands")
        return {key: out[key] for key in keys if key in out}, f"{fpath}+{wpath}"

    found = _find_wrench(X, F, duals, screened, cert_of)
    if found is not None:
        return cert(first, *found)
    tries = 0
    for force in [first, *gen]:
        exact, known = force[3], force[4]
        if exact is None and (known is None or known[1] is None):
            continue
        tries += 1
        if tries > FACE_TRIES:
            break
        w = _face_wrench(X, F, exact) if exact is not None else _face_of_wrench(X, F, *known)
        if w is not None:
            return cert(force, w, "face")
    return None


def _face_wrench(X: _Exact, F: _Float, forces):
    """A weakly separating wrench for the equilibrium `forces` (exact), or None.

    If f is an internal force in the closed cones and w separates weakly, then
    w . G f = sum f_i . g_i = 0 with every term <= 0, so each -g_i lies in the face of K_i*
    orthogonal to f_i: {0} where f_i is inside the cone, the ray of
    h_i = |f_i|^2 n_i - (n_i . f_i) f_i where f_i is on its boundary, the plane orthogonal to
    n_i for a frictionless contact. These are linear conditions on (w, lambda_i):
    ``g_i + lambda_i h_i = 0``; their exact null space B is searched (Clarabel, over the
    coefficients y) for lambda >= s and -g_l in K_l* shrunk by s at the unloaded contacts,
    maximising s; the rounded y gives w = B y, checked exactly.
    """
    S = [i for i, f in enumerate(forces) if any(f)]
    lam = []
    for i in S:
        f, n = forces[i], X.n[i]
        if X.mu[i] == 0:
            lam.append(None)
            continue
        fn = sum(a * b for a, b in zip(f, n))
        q = sum(a * a for a in n) * sum(a * a for a in f) - (1 + X.mu[i] ** 2) * fn * fn
        lam.append(None if q else [sum(a * a for a in f) * b - fn * a for a, b in zip(f, n)])
    return _face_solve(X, F, S, lam)


def _face_of_wrench(X: _Exact, F: _Float, S, wrench):
    """`_face_wrench` for a force known only algebraically (a subset's irrational squeeze), with
    the faces read off a rational weak wrench of that subset: at a loaded contact, -g_i of that
    wrench spans the face (a ray, or {0} when g_i = 0)."""
    lam = []
    for i in S:
        g = X.g(*wrench, i)
        lam.append(None if X.mu[i] == 0 or not any(g) else [-a for a in g])
    return _face_solve(X, F, S, lam)


def _face_solve(X: _Exact, F: _Float, S, lam):
    """The face search given, per loaded contact i of S, the ray h_i of its face (None: the
    face is {0}, or the plane orthogonal to n_i for a frictionless contact)."""
    eqs = []  # rows over (w_f, w_t, lambda...)
    nl = sum(1 for h in lam if h is not None)
    width = 6 + nl
    col = 6
    for i, h in zip(S, lam):
        c = X.c[i]
        # g = w_f + w_t x c: component a is w_f[a] + (w_t x c)[a]
        G = [[Fraction(int(a == b)) for b in range(3)] + list(r) for a, r in enumerate(_cross_rows(c))]
        if X.mu[i] == 0:
            n = X.n[i]
            eqs.append([sum(n[a] * G[a][m] for a in range(3)) for m in range(6)] + [Fraction(0)] * nl)
            continue
        for a in range(3):
            row = G[a] + [Fraction(0)] * nl
            if h is not None:
                row[col] = h[a]
            eqs.append(row)
        if h is not None:
            col += 1
    B = nullspace(eqs, width) if eqs else [[Fraction(int(a == b)) for b in range(width)] for a in range(width)]
    if not B:
        return None
    lam_cols = list(range(6, width))
    free = [i for i in range(X.k) if i not in S]
    y = _face_search(X, F, B, lam_cols, free)
    if y is None:
        return None
    for bits in BITS:
        yr = [_round(v, bits) * Fraction(2) ** e for v, e in y]
        u = [sum(b[m] * c for b, c in zip(B, yr)) for m in range(width)]
        wf, wt = u[:3], u[3:6]
        if all(v >= 0 for v in u[6:]) and _wrench_ok(X, wf, wt, False):
            return wf, wt
    return None


def _cross_rows(c):
    """Rows of the map w_t -> w_t x c."""
    return [[Fraction(0), c[2], -c[1]], [-c[2], Fraction(0), c[0]], [c[1], -c[0], Fraction(0)]]


def _face_search(X, F, B, lam_cols, free):
    """Coefficients y (len(B)) maximising the margin of `_face_wrench`'s conditions, as pairs
    (float v, e) meaning y_j = v * 2^e (so that no float beyond the float range is formed)."""
    import clarabel
    from scipy import sparse

    m = len(B)

    def solver_frame(b):  # g_i = w_f' + w_t' x p_i with w_f' = w_f + w_t x o, w_t' = r w_t, c_i = o + r p_i
        wf, wt = b[:3], b[3:6]
        return [a + c for a, c in zip(wf, cross3(wt, F.o_exact))] + [a * F.r_exact for a in wt] + list(b[6:])

    # each basis vector scaled exactly by a power of two to a largest entry near 1 before any
    # float is formed (entries grow like |c|^2: beyond 2^512 or so they are not floats)
    shifts, rowsf = [], []
    for b in B:
        v = solver_frame(b)
        e = max((_log2(x) for x in v if x), default=0)
        sc = Fraction(2) ** -e
        shifts.append(e)
        rowsf.append([float(x * sc) for x in v])  # |x * sc| < 2: no overflow; tiny ones become 0
    Bf = np.array(rowsf).T  # (width, m)
    if not np.all(np.isfinite(Bf)):
        return None
    scale = np.abs(Bf).max(axis=0)
    scale[scale == 0] = 1.0
    Bf = Bf / scale
    nv = m + 1
    nonneg, socs = [], []
    for j in range(m):  # |y_j| <= 1
        for sgn in (1.0, -1.0):
            r = np.zeros(nv)
            r[j] = sgn
            nonneg.append((r, 1.0))
    r = np.zeros(nv)
    r[-1] = 1.0
    nonneg.append((r, 1.0))  # s <= 1
    for cidx in lam_cols:  # lambda >= s: s - lambda <= 0
        r = np.zeros(nv)
        r[:m] = -Bf[cidx]
        r[-1] = 1.0
        nonneg.append((r, 0.0))
    for i in free:
        c = F.p[i]
        # h = -g = -(w_f + w_t x c) as rows over y
        Gi = np.zeros((3, m))
        for a in range(3):
            Gi[a] = Bf[a]
        wt = Bf[3:6]
        Gi[0] += wt[1] * c[2] - wt[2] * c[1]
        Gi[1] += wt[2] * c[0] - wt[0] * c[2]
        Gi[2] += wt[0] * c[1] - wt[1] * c[0]
        H = -Gi
        hs = np.abs(H).max()
        if not np.isfinite(hs) or hs == 0:
            continue
        H = H / hs
        n = np.array([float(v) for v in X.n[i]])
        n = n / np.abs(n).max()
        n = n / math.sqrt(float(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]))
        hn = n[0] * H[0] + n[1] * H[1] + n[2] * H[2]
        mu = float(X.mu[i])
        if mu == 0.0:
            r = np.zeros(nv)
            r[:m] = -hn
            r[-1] = 1.0
            nonneg.append((r, 0.0))
            continue
        tang = H - np.outer(n, hn)  # tangential part (3 rows over y)
        head = np.zeros(nv)
        head[:m] = -hn
        head[-1] = 1.0
        block = [head]
        for a in range(3):
            rr = np.zeros(nv)
            rr[:m] = -mu * tang[a]
            block.append(rr)
        socs.append(block)
    rows = [r for r, _ in nonneg] + [r for bl in socs for r in bl]
    b = [v for _, v in nonneg] + [0.0] * sum(len(bl) for bl in socs)
    cones = [clarabel.NonnegativeConeT(len(nonneg))] + [clarabel.SecondOrderConeT(len(bl)) for bl in socs]
    q = np.zeros(nv)
    q[-1] = -1.0
    st = clarabel.DefaultSettings()
    st.verbose = False
    sol = clarabel.DefaultSolver(sparse.csc_matrix((nv, nv)), q, sparse.csc_matrix(np.array(rows)),
                                 np.array(b), cones, st).solve()
    if STATUSES.get(str(sol.status)) != "solved":
        return None
    x = np.array(sol.x)
    if not np.all(np.isfinite(x)) or x[-1] < 0:
        return None
    # y for the original basis: y_j = (solver's y_j / scale_j) * 2^-shift_j, exactly dyadic
    return [(float(v), -e) for v, e in zip(x[:m] / scale, shifts)]


def _log2(x: Fraction) -> int:
    """floor(log2 |x|) within one, for x != 0, from bit lengths (exact, no float)."""
    return abs(x.numerator).bit_length() - x.denominator.bit_length()


# ---- exact constructions ----------------------------------------------------------------------

def _normal_forces(X: _Exact):
    """Internal forces along the normals, f_i = lambda_i n_i, G f = 0 (exact): each basis vector
    of that null space (both signs) and, for more than one, their sum (both signs)."""
    cols = [list(X.n[i]) + cross3(X.c[i], X.n[i]) for i in range(X.k)]
    basis = nullspace([[col[r] for col in cols] for r in range(6)], X.k)
    cands = list(basis)
    if len(basis) > 1:
        cands.append([sum(v) for v in zip(*basis)])
    for lam in cands:
        for sign in (1, -1):
            yield [[sign * li * a for a in X.n[i]] for i, li in enumerate(lam)]


def _null_wrench(X: _Exact):
    """A nonzero wrench orthogonal to G(span K) (exact), when G is rank deficient there: every
    g_i is orthogonal to cone i's span, so -g_i lies in K_i* (on its boundary)."""
    cols = [col for i in range(X.k) for col in X.columns(i)]
    basis = nullspace(cols, 6)  # w with col . w = 0 for every column
    if not basis:
        return None
    w = basis[0]
    return w[:3], w[3:]


def _antipodal(X: _Exact):
    """Two contacts pushing against each other along their common line, the others zero:
    every such pair, as ((i, j), forces)."""
    for i, j in combinations(range(X.k), 2):
        d = [a - b for a, b in zip(X.c[j], X.c[i])]
        if not any(d):  # coincident contacts: f at i, -f at j, f in K_i and in -K_j
            cands = [X.n[i], [-a for a in X.n[j]], *_between(X, i, j)]
        else:
            cands = [d]
        for f in cands:
            if in_cone(f, X.n[i], X.mu[i]) and in_cone([-a for a in f], X.n[j], X.mu[j]):
                forces = [[Fraction(0)] * 3 for _ in range(X.k)]
                forces[i] = list(f)
                forces[j] = [-a for a in f]
                yield (i, j), forces
                break


def _between(X: _Exact, i, j):
    """Directions proposed for f in K_i and -f in K_j (contacts at one point): on the arc
    from the axis u of K_i to the axis v of -K_j, the middle of the angles allowed by both
    (floats propose, rounded to 30 bits; the caller checks exactly)."""
    u = [float(a) for a in X.n[i]]
    v = [-float(a) for a in X.n[j]]
    u = [a / max(abs(b) for b in u) for a in u]  # largest entry 1: no overflow below
    v = [a / max(abs(b) for b in v) for a in v]
    lu, lv = math.sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]), math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
    if not (lu > 0 and lv > 0 and math.isfinite(lu) and math.isfinite(lv)):
        return []
    u, v = [a / lu for a in u], [a / lv for a in v]
    cos = max(-1.0, min(1.0, u[0] * v[0] + u[1] * v[1] + u[2] * v[2]))
    phi = math.acos(cos)
    e = [b - cos * a for a, b in zip(u, v)]
    le = math.sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2])
    if le == 0:
        return [[_round(a, 30) for a in u]]
    e = [a / le for a in e]
    ai, aj = math.atan(float(X.mu[i])), math.atan(float(X.mu[j]))
    theta = (phi + ai - aj) / 2
    return [[_round(math.cos(theta) * a + math.sin(theta) * b, 30) for a, b in zip(u, e)]]


def _pair_torques(X: _Exact):
    """Pure torques about the line through two contacts: g = 0 at both."""
    for i, j in combinations(range(X.k), 2):
        wt = [a - b for a, b in zip(X.c[j], X.c[i])]
        if not any(wt):
            continue
        for s in (1, -1):
            wts = [s * a for a in wt]
            yield [-a for a in cross3(wts, X.c[i])], wts


# ---- the central path in extended precision (closure.core.spatial_refine) ---------------------

def _reduced_rows(X: _Exact, F: _Float):
    """A's exact rows over the reduced variables and t (the solver frame: p_i = (c_i - o) / r;
    a frictionless contact's variable is lambda_i with f_i = lambda_i n_i), b, and the weights
    n_i / s_i of the normalisation (s_i a power of two near |n_i|)."""
    cols = []  # per variable: (contact, None) or (contact, j)
    for i in range(X.k):
        cols += [(i, None)] if X.mu[i] == 0 else [(i, j) for j in range(3)]
    p = [[(a - o) / F.r_exact for a, o in zip(X.c[i], F.o_exact)] for i in range(X.k)]
    weights = []
    for i in range(X.k):
        # s_i = 2^e with e = floor(log2 |n_i|^2) / 2 from bit lengths: exact for every normal
        # (|n_i|^2 need not be a float: normals of length 2^600 or 2^-600 are valid)
        e = _log2(sum(v * v for v in X.n[i])) // 2
        weights.append([v / Fraction(2) ** e for v in X.n[i]])
    rows = [[] for _ in range(7)]
    for i, j in cols:
        f = X.n[i] if j is None else [Fraction(int(j == m)) for m in range(3)]
        m = cross3(p[i], f)
        for r in range(3):
            rows[r].append(f[r])
            rows[3 + r].append(m[r])
        rows[6].append(sum(a * b for a, b in zip(weights[i], f)))
    rows = [r + [Fraction(0)] for r in rows]
    return rows, [Fraction(0)] * 6 + [Fraction(1)], cols


def _refined(X: _Exact, F: _Float, primal, details):
    """(verdict, certificate, path) from `spatial_refine.refine`, or None."""
    from closure.core.spatial_refine import PREC, refine

    if primal is None or not X.full_rank:
        return None
    rows, b, cols = _reduced_rows(X, F)
    A7 = [r[:-1] for r in rows]
    import flint

    M = flint.fmpq_mat(7, len(cols), [_fq(v) for r in A7 for v in r])
    if M.rank() != 7:
        return None
    # start: the float primal projected exactly onto G f = 0, scaled to the normalisation
    forces = [[_round(float(primal[3 * i + j]), 53) for j in range(3)] for i in range(X.k)]
    f = _project(X, range(X.k), forces)
    if f is None:
        return None
    x = []
    for i, j in cols:
        if j is None:
            x.append(sum(a * b for a, b in zip(f[i], X.n[i])) / sum(v * v for v in X.n[i]))
        else:
            x.append(f[i][j])
    norm = sum(a * v for a, v in zip(A7[6], x))
    if norm <= 0:
        return None
    x = [v / norm for v in x]
    margins = []
    try:  # floats only for the start's t; a float that cannot be formed declines the path
        for i in range(X.k):
            fi = [float(v / norm) for v in f[i]]
            u = F.units[i]
            a = fi[0] * u[0] + fi[1] * u[1] + fi[2] * u[2]
            tang = [fi[m] - a * u[m] for m in range(3)]
            # frictionless: the margin |n_i| lambda_i - t of spatial_refine, |n_i| lambda_i = a
            margins.append(float(X.M[i]) * a - math.hypot(*tang) if X.mu[i] else a)
    except (OverflowError, ZeroDivisionError):
        return None
    t0 = min(margins)
    if not math.isfinite(t0):
        return None
    x.append(Fraction(min(t0, 0.0) - 1.0))
    details["refine"] = rec = {"proposals": 0, "prec": PREC}
    for kind, y in refine(X, x, rows, b, rec):
        rec["proposals"] += 1
        if kind == "primal":
            forces = [[Fraction(0)] * 3 for _ in range(X.k)]
            for v, (i, j) in zip(y, cols):
                if j is None:
                    forces[i] = [v * a for a in X.n[i]]
                else:
                    forces[i][j] = v
            f = _project(X, range(X.k), forces)
            if f is not None and _forces_ok(X, f, True) and _spans(X, f):
                rec["end"] = "accepted"
                return Verdict.FORCE_CLOSURE, encode(Verdict.FORCE_CLOSURE, 3, forces=f), "refined-primal"
        else:
            for sign in (1, -1):
                wf = [sign * v for v in y[:3]]
                wt = [sign * v / F.r_exact for v in y[3:6]]
                wf = [a - c for a, c in zip(wf, cross3(wt, F.o_exact))]
                if _wrench_ok(X, wf, wt, True):
                    rec["end"] = "accepted"
                    return Verdict.NO_EQUILIBRIUM, encode(Verdict.NO_EQUILIBRIUM, 3, wrench=(wf, wt)), "refined-dual"
    return None


# ---- three-contact subsets --------------------------------------------------------------------

def _triples(X: _Exact, loads, collinear=False):
    """The non-collinear triples, by the solver's loads (collinear=True: the collinear ones,
    never in force closure, screened last and only for their wrenches and forces)."""
    out = []
    for t in combinations(range(X.k), 3):
        a, b, c = (X.c[i] for i in t)
        if any(cross3([p - q for p, q in zip(b, a)], [p - q for p, q in zip(c, a)])) == collinear:
            continue
        out.append(t)
    if loads is not None:
        out.sort(key=lambda t: -(loads[t[0]] + loads[t[1]] + loads[t[2]]))
    return out


def _subgrasp(X: _Exact, t):
    from closure.contact import Grasp

    idx = list(t)
    return Grasp(X.P[idx], X.N[idx], X.M[idx])


def _parse(s):
    """A certificate number: a Fraction, or None for an algebraic one (a list).

    Read with the checker's big-integer reader (pieces below Python's int-string limit):
    the three-contact decision writes numbers of up to 16,300 digits for mixed-scale grasps,
    which ``Fraction(str)`` refuses beyond 4300."""
    if not isinstance(s, str):
        return None
    from closure.checker.arith import parse_int

    pow10: dict = {}
    neg = s.startswith("-")
    num, _, den = s[neg:].partition("/")
    p = parse_int(num, pow10)
    q = parse_int(den, pow10) if den else 1
    return Fraction(-p if neg else p, q)


def _extend(cert, t, k):
    """A three-contact certificate's numbers placed on contacts t of k (zero forces elsewhere)."""
    out = {key: cert[key] for key in ("format", "verdict", "dimension")}
    if "internal_force" in cert:
        rows = [["0", "0", "0"] for _ in range(k)]
        for r, i in enumerate(t):
            rows[i] = cert["internal_force"][r]
        out["internal_force"] = rows
    if "wrench" in cert:
        out["wrench"] = cert["wrench"]
    if "radicands" in cert:
        out["radicands"] = cert["radicands"]
    return out


def _rational_wrench(cert):
    w = cert.get("wrench")
    if w is None:
        return None
    vals = [_parse(s) for s in w["force"] + w["torque"]]
    return None if any(v is None for v in vals) else (vals[:3], vals[3:])


# ---- the decision -----------------------------------------------------------------------------

def decide(grasp):
    """(verdict, certificate, details) for a 3-D grasp with k >= 4 contacts, certified.

    details (JSON-ready): "contacts" (k); "span_rank_full"; "solves" (each: its index in SOLVES,
    the Clarabel settings, status, outcome in STATUSES, bracket [lower, upper] of the margin or
    None, and "rounded", the bits of the rounding that verified); "subsets" (triples screened);
    "refine" (the central path's record, when it ran); "path" (which search produced the
    certificate). Raises ExactnessLimit (with the margin bracket) when no certificate passes.
    """
    if np.ndim(grasp.points) != 2 or np.shape(grasp.points)[1] != 3 or len(grasp.points) < 4:
        raise ValueError(f"spatial_many.decide needs k >= 4 contacts in 3-D, got shape {np.shape(grasp.points)}")
    return _decide(grasp, subsets=True)


def _decide(grasp, subsets: bool):
    """`decide` for k >= 3 contacts; subsets=False leaves out the three-contact subsets (for
    k = 3 the subset is the paper's algorithm itself: tests compare the two with it off)."""
    X = _Exact(grasp)
    k = X.k
    details: dict = {"contacts": k, "solves": [], "subsets": 0}
    F = _Float(X)
    full_rank = X.full_rank = _rank([c for i in range(k) for c in X.columns(i)]) == 6  # else never FC
    details["span_rank_full"] = full_rank
    brackets = []
    loads = None
    primal = None  # the last solver primal (for equilibrium forces)
    duals = []

    def done(verdict, cert, path):
        details["path"] = path
        return verdict, cert, details

    for si, settings in enumerate(SOLVES):
        if not F.finite():
            details["solves"].append({"solve": si, "settings": dict(settings), "status": "NonFiniteData",
                                      "outcome": "failed"})
            break
        status, x, z, bracket = _solve(X, F, settings)
        outcome = STATUSES.get(status, "failed")
        rec = {"solve": si, "settings": dict(settings), "status": status, "outcome": outcome, "bracket": bracket}
        details["solves"].append(rec)
        if outcome == "failed":
            continue
        if bracket is not None and outcome == "solved":
            brackets.append(bracket)
        if outcome == "solved" and x is not None:
            primal = x
            loads = [sum(F.units[i][j] * float(x[3 * i + j]) for j in range(3)) for i in range(k)]
            # tried whatever the sign of t: floats only propose (a margin below the solver's
            # resolution, e.g. mu = 1e-40, still rounds to an exact certificate)
            if full_rank:
                for bits, forces in _primal_candidates(X, F, x):
                    if forces is not None and _forces_ok(X, forces, True) and _spans(X, forces):
                        rec["rounded"] = bits
                        return done(Verdict.FORCE_CLOSURE, encode(Verdict.FORCE_CLOSURE, 3, forces=forces),
                                    f"primal/{si}")
        if z is not None:
            duals.append(z)
            for bits, (wf, wt) in _dual_candidates(F, z):  # whatever the sign of t, as the primal
                if _wrench_ok(X, wf, wt, True):
                    rec["rounded"] = bits
                    return done(Verdict.NO_EQUILIBRIUM,
                                encode(Verdict.NO_EQUILIBRIUM, 3, wrench=(wf, wt)), f"dual/{si}")
    # normal forces solved exactly: f_i = lambda_i n_i with G f = 0 (a regular tetrahedron's
    # f_i = n_i at any mu > 0, whose margin is below every float solve's resolution)
    if full_rank:
        for forces in _normal_forces(X):
            if _forces_ok(X, forces, True) and _spans(X, forces):
                return done(Verdict.FORCE_CLOSURE, encode(Verdict.FORCE_CLOSURE, 3, forces=forces), "normal")
    # equilibrium from the constructions that need no subset
    found = _equilibrium(X, F, primal, duals, (), None)
    if found is not None:
        return done(Verdict.EQUILIBRIUM, *found)
    # the subsets: an exact three-contact force closure, or a strict wrench that also
    # separates the other contacts
    from closure.core.decide import decide as decide3

    def screen(t3):
        """(verdict, sub-grasp) of one triple by the exact three-contact decision, or None at its limit."""
        details["subsets"] += 1
        sub = _subgrasp(X, t3)
        try:
            return decide3(sub, certify=False)[0], sub
        except ExactnessLimit:
            return None

    screened = []
    for t3 in _triples(X, loads)[:SUBSETS] if full_rank and subsets else ():
        found = screen(t3)
        if found is None:
            continue
        v, sub = found
        if v is Verdict.FORCE_CLOSURE:
            _, cert, _ = decide3(sub)
            return done(Verdict.FORCE_CLOSURE, _extend(cert, t3, k), f"subset{list(t3)}")
        screened.append((v, t3, sub))
    # the rest are screened for their wrenches and forces only
    rest = ([] if full_rank else _triples(X, loads)) + _triples(X, loads, collinear=True)
    if loads is not None:
        rest.sort(key=lambda t: -(loads[t[0]] + loads[t[1]] + loads[t[2]]))
    for t3 in rest[:SUBSETS] if subsets else ():
        found = screen(t3)
        if found is not None:
            screened.append((found[0], t3, found[1]))
    certs = {}

    def cert_of(t3, sub):
        if t3 not in certs:
            try:
                certs[t3] = decide3(sub)[1]
            except ExactnessLimit:
                certs[t3] = None
        return certs[t3]

    for v, t3, sub in screened:
        if v is Verdict.NO_EQUILIBRIUM:
            cert = cert_of(t3, sub)
            w = _rational_wrench(cert) if cert is not None else None
            if w is not None and _wrench_ok(X, *w, True):
                return done(Verdict.NO_EQUILIBRIUM, _extend(cert, t3, k), f"subset{list(t3)}")
    found = _equilibrium(X, F, primal, duals, screened, cert_of)
    if found is not None:
        return done(Verdict.EQUILIBRIUM, *found)
    # margins below the float solves' resolution: the central path in 256-bit arithmetic
    found = _refined(X, F, primal, details)
    if found is not None:
        return done(*found)
    force = next(_forces(X, F, primal, screened, cert_of), None)
    wrench = _find_wrench(X, F, duals, screened, cert_of)
    lo = hi = None
    if brackets:  # the tightest of the solves' brackets
        lo, hi = max(b[0] for b in brackets), min(b[1] for b in brackets)
        lo, hi = min(lo, hi), max(lo, hi)
    statuses = ", ".join(r["status"] for r in details["solves"])
    path = details.get("refine")
    central = "" if not path or path.get("t") is None else (
        f"; the 256-bit central path ended at t = {path['t']!r} with barrier bound {path['upper']!r} "
        f"(measured, not proved)")
    raise ExactnessLimit(
        f"no certificate found for this {k}-contact grasp: the margin t lies in [{lo!r}, {hi!r}] "
        f"by the solver (statuses: {statuses}){central}; found {'an' if force is not None else 'no'} "
        f"internal force in the closed cones and {'a' if wrench is not None else 'no'} weakly "
        f"separating wrench")
