"""Dex-Net's force-closure tests, as its code computes them.

Follows BerkeleyAutomation/dex-net at commit cccf93319095374b0eefc24b8b6cd40bc23966d2
(2019-01-16): src/dexnet/grasping/quality.py (`PointGraspMetrics3D`: `grasp_quality`,
`grasp_matrix`, `force_closure`, `force_closure_qp`, `ferrari_canny_L1`,
`min_norm_vector_in_facet`) and src/dexnet/grasping/contacts.py (`Contact3D.tangents`,
`friction_cone`, `torques`).

Shared by the three conventions:

* the frame: t1 the tangent direction nearest the object's x axis (`tangents` with
  ``align_axes``: Dex-Net searches 1000 angles and keeps the largest inner product with
  (1, 0, 0); here the exact maximiser, the unit projection of (1, 0, 0) onto the tangent plane,
  which Dex-Net's search finds to within pi / 1000; a normal along x, where every direction
  ties, takes the projection of (0, 1, 0), where Dex-Net keeps U[:, 1] of LAPACK's SVD); t2 =
  n x t1. Dex-Net's search starts from the SVD basis of n, which depends on the LAPACK build
  (the project takes no decision from BLAS/LAPACK), so it is not reproduced; the measured
  effect against Dex-Net's own tangents + friction_cone + cvxopt: 2 of 20 marginal-3d grasps
  (seed 0, #1 and #8: min-norm 5e-5 here, 1.4e-3 and 1.8e-3 there) flip across the 1e-3
  threshold: force closure here, not in Dex-Net;
* ``num_cone_faces`` = 8 edges n + mu (cos a t1 + sin a t2), a = 2 pi j / 8, not normalised
  (`friction_cone`), scaled by the normal-force magnitude 1;
* torques (p_i - center of mass) x f (`torques`, `moment_arm`), unscaled: the grasp matrix
  multiplies them by ``torque_scaling`` (`grasp_matrix`); without a mesh, ``center`` (default:
  the contacts' centroid) stands for its centre of mass;
* the min-norm QP (`min_norm_vector_in_facet`): min |G l|^2 + 1e-10 |l|^2 over l >= 0,
  sum l = 1, and ``min_norm`` = the square root of that objective (the regulariser's part
  included, as cvxopt's 'primal objective' is).

``dexnet-qp`` (`force_closure_qp`): force closure when min_norm < ``wrench_norm_thresh``
(1e-3); torque_scaling 1 (what `grasp_quality` sets when the configuration names none, for
every method but ferrari_canny_L1), hard fingers (the function's default).

``dexnet-ferrari-canny`` (`ferrari_canny_L1` > 0): torque_scaling 1 / median of the object's
bounding-box maximum corner (``box_max``; default the contacts' bounding-box maximum corner
relative to ``center``; Dex-Net's is the mesh's bounding-box corner in mesh coordinates: for
contacts whose median corner coordinate is 0, this stand-in gives torque_scaling inf, NaN
wrenches and ``qhull-error``, an artefact of the stand-in, not Dex-Net's answer); the hull of
the wrenches by qhull (pyhull's ``i Qt``, with ``Qx`` added in 6-D); a hull qhull cannot build
(no facets: pyhull's output is empty) gives 0; min_norm
above the threshold gives 0; at most 5 weights above 1e-4 ("zero on the boundary") gives 0;
otherwise the least min-norm over the facets, which is at least sqrt(1e-10 / 6) > 0, so the
verdict never needs it (``quality=True`` computes it: one QP per facet).

``dexnet-antipodal`` (`force_closure`, what `grasp_quality` uses for two contacts): not force
closure if the points are equal; otherwise, for each contact, the angle between the line to the
other contact and the normal, taken without sign (``use_abs_value``, for unoriented meshes:
an outward normal passes), must not exceed arctan(mu) (an arccos that rounding pushes past 1 is
NaN, which exceeds nothing and passes). Each contact's own mu is used. Defined for two
contacts; for any other count it is declined (UNKNOWN), as Dex-Net itself falls back to
force_closure_qp there (``dexnet-qp``).

A failed QP solve stops Dex-Net: `min_norm_vector_in_facet` calls `cvx.solvers.qp` with no
try, and `grasp_quality` does not catch what it raises (on huge grasps cvxopt's ``ValueError:
Rank(A) < p or Rank([P; A; G]) < n``), so a solve that fails here raises ToolError (the harness
records ERROR), in all three QP-based conventions (and ``graspnet-soft``).

What they are not: cvxopt's interior-point solver (Clarabel solves the same QP: the grasps on
which the solve fails are Clarabel's, not necessarily those where cvxopt raises; Ferrari-Canny's
count of weights above 1e-4 depends on the solver's weights: 1 of 450 grasps differs from
cvxopt's); pyhull's qhull (Dex-Net installs pyhull unpinned: it formats points with `repr`
since 2014 and bundles qhull 2015.2 since 2017) but scipy's qhull on the same floats;
Dex-Net's object (its SDF normals, its mesh's centre of mass and bounding box);
planar grasps are declined (UNKNOWN): Dex-Net is a 3-D tool.

Statuses (closed): ``min-norm-below-threshold`` (force closure), ``min-norm-above-threshold``,
``qhull-error``, ``zero-on-boundary`` (Ferrari-Canny's weight count),
``within-cones`` (antipodal force closure), ``same-point``, ``outside-cone``,
``not-two-contacts``, ``planar``.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import sparse
from scipy.spatial import ConvexHull, QhullError

from .._common import option
from ..method import CLARABEL_STATUSES, FAILED, SOLVED, Method
from . import DEXNET_WRENCH_NORM_THRESH
from ._wrench import ToolError, binary, contacts, cross, decline, dot, edges, norm, wrench_rows

__all__ = ["qp", "ferrari_canny", "antipodal", "antipodal_test", "grasp_matrix", "min_norm", "frame",
           "QP", "FERRARI_CANNY", "ANTIPODAL", "WRENCH_NORM_THRESH", "WRENCH_REGULARIZER", "NUM_CONE_FACES",
           "STATUS_MAP", "STATUSES", "SOURCE"]

SOURCE = {"repo": "BerkeleyAutomation/dex-net", "commit": "cccf93319095374b0eefc24b8b6cd40bc23966d2",
          "files": ["src/dexnet/grasping/quality.py", "src/dexnet/grasping/contacts.py"]}
NUM_CONE_FACES = 8
WRENCH_NORM_THRESH = DEXNET_WRENCH_NORM_THRESH  # its default; the tolerance is listed in oracles.TOLERANCES
WRENCH_REGULARIZER = 1e-10
#: weights above this count as nonzero in ferrari_canny_L1's boundary test
WEIGHT_NONZERO = 1e-4
FINGER_RADIUS = 0.005
STATUS_MAP = {**dict.fromkeys(CLARABEL_STATUSES, FAILED), "Solved": SOLVED, "AlmostSolved": SOLVED}
STATUSES = ("min-norm-below-threshold", "min-norm-above-threshold", "qhull-error",
            "zero-on-boundary", "within-cones", "same-point", "outside-cone", "not-two-contacts", "planar")


def frame(units):
    """t1 nearest (1, 0, 0) in each tangent plane (see the module docstring), t2 = n x t1."""
    x = np.array([1.0, 0.0, 0.0])
    t = x - units * units[:, :1]
    flat = norm(t) == 0  # a normal along x: every tangent direction ties
    t = np.where(flat[:, None], np.array([0.0, 1.0, 0.0]) - units * units[:, 1:2], t)
    t1 = t / norm(t)[:, None]
    return t1, cross(units, t1)


def grasp_matrix(C, *, torque_scaling=1.0, center=None, soft_fingers=False, finger_radius=FINGER_RADIUS,
                 friction_coef=None):
    """(m, 6) columns of Dex-Net's grasp matrix as rows: 8 edge wrenches per contact, then with
    ``soft_fingers`` the torsion columns (0, +pi r^2 mu n_i s) for every contact and then
    (0, -pi r^2 mu n_i s), mu each contact's own unless ``friction_coef`` is given."""
    c = C.centroid() if center is None else np.asarray(center, dtype=float)
    t1, t2 = frame(C.units)
    W = wrench_rows(C.points, c, edges(C.units, t1, t2, C.mu, NUM_CONE_FACES), torque_scaling)
    if soft_fingers:
        mu = C.mu if friction_coef is None else np.full(C.k, float(friction_coef))
        torsion = math.pi * finger_radius ** 2 * mu[:, None] * C.units * torque_scaling
        zeros = np.zeros((C.k, 3))
        W = np.vstack([W, np.hstack([zeros, torsion]), np.hstack([zeros, -torsion])])
    return W


def min_norm(W, regularizer=WRENCH_REGULARIZER):
    """Dex-Net's `min_norm_vector_in_facet` on the rows of W: (min_norm, weights, solver status)."""
    import clarabel

    m = W.shape[0]
    with np.errstate(over="ignore", invalid="ignore"):  # huge wrenches: an inf Gram, the solver fails
        gram = W[:, None, 0] * W[None, :, 0]
        for j in range(1, W.shape[1]):
            gram = gram + W[:, None, j] * W[None, :, j]
        P = sparse.csc_matrix(2.0 * (gram + regularizer * np.eye(m)))
    A = sparse.csc_matrix(np.vstack([np.ones((1, m)), -np.eye(m)]))
    b = np.r_[1.0, np.zeros(m)]
    s = clarabel.DefaultSettings()
    s.verbose = False
    try:
        sol = clarabel.DefaultSolver(sparse.triu(P).tocsc(), np.zeros(m), A, b,
                                     [clarabel.ZeroConeT(1), clarabel.NonnegativeConeT(m)], s).solve()
    except Exception as exc:  # non-finite data (unscaled torques beyond the float range)
        return math.inf, np.full(m, np.nan), f"error: {type(exc).__name__}"
    lam = np.array(sol.x)
    # |G l|^2 + reg |l|^2, each sum exactly rounded (math.fsum): the same float on every CPU
    val = 0.0
    try:
        with np.errstate(over="ignore", invalid="ignore"):
            for j in range(W.shape[1]):
                wj = math.fsum(lam * W[:, j])
                val += wj * wj
            val += regularizer * math.fsum(lam * lam)
    except (ValueError, OverflowError):  # inf - inf in a sum: no distance
        val = math.nan
    return (math.sqrt(val) if val >= 0 else math.nan), lam, str(sol.status)


def _settings(name, **kw):
    return {"tool": "Dex-Net", "commit": SOURCE["commit"], "convention": name, "num_cone_faces": NUM_CONE_FACES,
            "wrench_norm_thresh": WRENCH_NORM_THRESH, "wrench_regularizer": WRENCH_REGULARIZER,
            "solver": "clarabel (Dex-Net: cvxopt)", **kw}


def _solved_min_norm(name, W, method):
    """min_norm(W), or ToolError where the solve fails: Dex-Net does not catch cvxopt's raise."""
    dist, lam, status = min_norm(W)
    if method.outcome(status) != SOLVED:
        raise ToolError(f"{name}: the min-norm QP fails ({status}); Dex-Net's min_norm_vector_in_facet "
                        "(quality.py) does not catch cvxopt's error there")
    return dist, lam, status


def _qp_answer(name, W, settings, method):
    dist, lam, status = _solved_min_norm(name, W, method)
    fc = dist < WRENCH_NORM_THRESH
    st = "min-norm-below-threshold" if fc else "min-norm-above-threshold"
    return binary(fc, name, {"status": st, "min_norm": dist, "solver_status": status}, settings)


def qp(points, normals, mu, *, torque_scaling=1.0, center=None):
    """``dexnet-qp``: `force_closure_qp` with hard fingers."""
    C = contacts(points, normals, mu)
    option("torque_scaling", torque_scaling, positive=True)
    settings = _settings("force_closure_qp", torque_scaling=torque_scaling, soft_fingers=False, center=center)
    if C.dim != 3:
        return decline("dexnet-qp", "planar", "Dex-Net decides 3-D grasps", settings)
    return _qp_answer("dexnet-qp", grasp_matrix(C, torque_scaling=torque_scaling, center=center), settings, QP)


def _box_scaling(C, center, box_max):
    c = C.centroid() if center is None else np.asarray(center, dtype=float)
    mx = (C.points - c).max(axis=0) if box_max is None else np.asarray(box_max, dtype=float)
    with np.errstate(divide="ignore"):
        return float(np.float64(1.0) / np.median(mx))


def ferrari_canny(points, normals, mu, *, center=None, box_max=None, quality=False):
    """``dexnet-ferrari-canny``: `ferrari_canny_L1` > 0, hard fingers."""
    C = contacts(points, normals, mu)
    ts = _box_scaling(C, center, box_max) if C.dim == 3 else None
    settings = _settings("ferrari_canny_L1", torque_scaling=ts, soft_fingers=False, center=center,
                         box_max=box_max, weight_nonzero=WEIGHT_NONZERO, qhull_options="i Qt Qx")
    if C.dim != 3:
        return decline("dexnet-ferrari-canny", "planar", "Dex-Net decides 3-D grasps", settings)
    name = "dexnet-ferrari-canny"
    with np.errstate(invalid="ignore", over="ignore"):
        W = grasp_matrix(C, torque_scaling=ts, center=center)
    try:
        hull = ConvexHull(W, qhull_options="Qt Qx")
        facets = hull.simplices
    except (QhullError, ValueError) as exc:
        return binary(False, name, {"status": "qhull-error", "quality": 0.0,
                                    "qhull_error": " ".join(str(exc).split())[:200]}, settings)
    dist, lam, status = _solved_min_norm(name, W, FERRARI_CANNY)
    if not dist <= WRENCH_NORM_THRESH:
        return binary(False, name, {"status": "min-norm-above-threshold", "quality": 0.0, "min_norm": dist,
                                    "solver_status": status}, settings)
    nonzero = int(np.sum(lam > WEIGHT_NONZERO))
    if nonzero <= W.shape[1] - 1:
        return binary(False, name, {"status": "zero-on-boundary", "quality": 0.0, "min_norm": dist,
                                    "nonzero_weights": nonzero}, settings)
    q = None
    if quality:
        q = min(min_norm(W[f])[0] for f in facets)
    return binary(True, name, {"status": "min-norm-below-threshold", "quality": q, "min_norm": dist,
                               "nonzero_weights": nonzero}, settings)


def antipodal_test(p1, n1, p2, n2, mu1, mu2):
    """Dex-Net's `force_closure(c1, c2, friction_coef)` with use_abs_value: (fc, status)."""
    p1, p2, n1, n2 = (np.asarray(a, dtype=float) for a in (p1, p2, n1, n2))
    if np.all(p1 == p2):
        return False, "same-point"
    for normal, contact, other, mu in ((n1, p1, p2, mu1), (n2, p2, p1, mu2)):
        diff = other - contact
        proj = abs(float(dot(normal, diff))) / float(norm(normal))
        with np.errstate(invalid="ignore"):
            alpha = np.arccos(proj / float(norm(diff)))
        if alpha > np.arctan(mu):
            return False, "outside-cone"
    return True, "within-cones"


def antipodal(points, normals, mu):
    """``dexnet-antipodal``: the two-contact test; other contact counts are declined."""
    C = contacts(points, normals, mu)
    settings = {"tool": "Dex-Net", "commit": SOURCE["commit"], "convention": "force_closure (two contacts)",
                "use_abs_value": True}
    if C.k != 2:
        return decline("dexnet-antipodal", "not-two-contacts",
                       f"Dex-Net's antipodal test takes two contacts, not {C.k} (Dex-Net falls back to "
                       "force_closure_qp: dexnet-qp)", settings)
    fc, status = antipodal_test(C.points[0], C.normals[0], C.points[1], C.normals[1], C.mu[0], C.mu[1])
    return binary(fc, "dexnet-antipodal", {"status": status}, settings)


def qp_wrenches(points, normals, mu, *, torque_scaling=1.0, center=None):
    return grasp_matrix(contacts(points, normals, mu), torque_scaling=torque_scaling, center=center)


def ferrari_canny_wrenches(points, normals, mu, *, center=None, box_max=None):
    C = contacts(points, normals, mu)
    with np.errstate(invalid="ignore", over="ignore"):
        return grasp_matrix(C, torque_scaling=_box_scaling(C, center, box_max), center=center)


QP = Method("dexnet-qp", qp, approximation="binary", dims=(3,),
            tolerances=("conventions.DEXNET_WRENCH_NORM_THRESH",), status_map=STATUS_MAP)
FERRARI_CANNY = Method("dexnet-ferrari-canny", ferrari_canny, approximation="binary", dims=(3,),
                       tolerances=("conventions.DEXNET_WRENCH_NORM_THRESH",), status_map=STATUS_MAP)
ANTIPODAL = Method("dexnet-antipodal", antipodal, approximation="binary", dims=(3,))
