"""graspnetAPI's evaluation configuration of Dex-Net's force-closure test.

Follows graspnet/graspnetAPI at commit bd6783c3effdebd895abfba8b96dc22a42ec3b5a
(2025-06-16): graspnetAPI/utils/config.py (`get_config`: the ``force_closure`` metric),
graspnetAPI/utils/eval_utils.py (`eval_grasp`, `get_grasp_score`) and its copy of Dex-Net's
quality.py (graspnetAPI/utils/dexnet/grasping/quality.py: the same `force_closure`,
`force_closure_qp` and `grasp_matrix` as Dex-Net's, with integer slice bounds).

What it is (``graspnet-soft``): Dex-Net's quality_method ``force_closure`` with graspnetAPI's
settings: ``soft_fingers`` = 1, ``torque_scaling`` = 0.01, ``wrench_norm_thresh`` = 1e-3,
``wrench_regularizer`` = 1e-10, 8 cone faces, finger radius 0.005 (`grasp_matrix`'s default;
the configuration names none). For two contacts Dex-Net's `grasp_quality` answers with the
antipodal test (``dexnet-antipodal``'s rule), where none of those settings enter; for any other
count with `force_closure_qp` on the soft-finger grasp matrix: the 8 edge wrenches per contact
with torques times 0.01, and for every contact two more columns, pure torsions
(0, +-pi r^2 mu n_i 0.01) with no force. Those columns are not wrenches a point contact with
friction can apply, and with them the test is constant: +tau n_i and -tau n_i have the origin
as their midpoint, so the min-norm objective is at most sqrt(1e-10 / 2) ~ 7e-6 (the solver
returns it within its tolerance, ~1e-4 at most) < 1e-3 for every grasp, whatever its
contacts, normals or mu. With three or more contacts ``graspnet-soft`` answers force closure
for every input; its only other answer is a solver failure (ToolError).
graspnetAPI's own evaluation never reaches that path: its grasps have two contacts, which take
the antipodal test.

graspnetAPI scores a grasp by the smallest of mu = 1.2, 1.0, ..., 0.2 at which this test still
says force closure; here the grasp's own mu is used, each contact's own in its cone and its
torsion.

What it is not: graspnetAPI's contacts (found by closing the gripper on the mesh), its
collision checks, cvxopt (Clarabel solves the QP, as for ``dexnet-qp``); planar grasps are
declined (UNKNOWN).

Statuses (closed): those of ``dexnet-qp`` and ``dexnet-antipodal`` (see oracles.conventions.dexnet).
"""

from __future__ import annotations

from ..method import Method
from . import dexnet
from ._wrench import binary, contacts, decline

__all__ = ["check", "wrenches", "METHOD", "TORQUE_SCALING", "SOURCE"]

SOURCE = {"repo": "graspnet/graspnetAPI", "commit": "bd6783c3effdebd895abfba8b96dc22a42ec3b5a",
          "files": ["graspnetAPI/utils/config.py", "graspnetAPI/utils/eval_utils.py",
                    "graspnetAPI/utils/dexnet/grasping/quality.py"]}
TORQUE_SCALING = 0.01


def wrenches(points, normals, mu, *, center=None):
    """The soft-finger grasp matrix's columns as rows (8 k edges, then 2 k torsions)."""
    return dexnet.grasp_matrix(contacts(points, normals, mu), torque_scaling=TORQUE_SCALING, center=center,
                               soft_fingers=True)


def check(points, normals, mu, *, center=None):
    C = contacts(points, normals, mu)
    settings = {"tool": "graspnetAPI", "commit": SOURCE["commit"], "dexnet_commit": dexnet.SOURCE["commit"],
                "soft_fingers": True, "torque_scaling": TORQUE_SCALING, "finger_radius": dexnet.FINGER_RADIUS,
                "wrench_norm_thresh": dexnet.WRENCH_NORM_THRESH, "wrench_regularizer": dexnet.WRENCH_REGULARIZER,
                "num_cone_faces": dexnet.NUM_CONE_FACES, "center": center, "solver": "clarabel (graspnetAPI: cvxopt)"}
    if C.dim != 3:
        return decline("graspnet-soft", "planar", "graspnetAPI decides 3-D grasps", settings)
    if C.k == 2:
        fc, status = dexnet.antipodal_test(C.points[0], C.normals[0], C.points[1], C.normals[1], C.mu[0], C.mu[1])
        return binary(fc, "graspnet-soft", {"status": status, "test": "antipodal"}, settings)
    W = dexnet.grasp_matrix(C, torque_scaling=TORQUE_SCALING, center=center, soft_fingers=True)
    return dexnet._qp_answer("graspnet-soft", W, settings, METHOD)


METHOD = Method("graspnet-soft", check, approximation="binary", dims=(3,),
                tolerances=("conventions.DEXNET_WRENCH_NORM_THRESH",), status_map=dexnet.STATUS_MAP)
