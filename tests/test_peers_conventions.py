"""The code-faithful peer conventions (oracles/conventions/) on hand-made cases: each shows the
documented behaviour of its tool (a grasp on its boundary, a joggle-dependent case with its seed,
a frictionless contact), not certified truth."""

import numpy as np
import pytest

import closure
import oracles
from closure.testing import generators as G
from closure.testing.causes import hull_relation
from oracles import conventions
from oracles.conventions import ToolError, dexnet, frogger, graspit, graspnet

FC, NO, UNK = "FORCE_CLOSURE", "NO_EQUILIBRIUM", "UNKNOWN"

_A = np.radians([90.0, 210.0, 330.0])
#: three contacts 120 degrees apart on the unit circle, pushing to its centre: force closure at mu = 1/2
RING = (np.c_[np.cos(_A), np.sin(_A), np.zeros(3)], -np.c_[np.cos(_A), np.sin(_A), np.zeros(3)])
#: an exactly marginal 3-D grasp: contact 3's cone touches the plane of the other two (truth: EQUILIBRIUM)
TANGENT = ([[0.25, 4.0, 4.25], [0.25, 4.0, 5.0], [-1.5, 4.0, 5.5]],
           [[-8.0, 4.0, 0.0], [1.0, 1.0, 3.0], [0.0, 0.0, -1.0]], [0.5, 0.5, 1.0])
#: three coincident contacts (truth: EQUILIBRIUM: their forces can cancel, their torques are zero)
COINCIDENT = ([[1.25, -0.75, 1.25]] * 3, [[3.0, 3.0, 1.0], [-1.0, 3.0, 0.0], [-1.0, -3.0, 2.0]], [1.0, 1.0, 1.0])
PLANAR = ([[0, 0], [1, 0], [0, 1]], [[1, 1], [-1, 1], [0, -1]], 0.5)


def verdict(name, *args, **kw):
    return oracles.get(name)(*args, **kw).verdict.name


def test_every_convention_names_its_commit_and_is_binary():
    for name in oracles.registry.OPT_IN:
        c = conventions.convention(name)
        assert len(c["source"]["commit"]) == 40 and c["source"]["files"]
        r = oracles.get(name)(*RING, 0.5)
        assert r.details["binary"] is True and r.settings and not r.certified
        if name != "dexnet-antipodal":
            assert r.verdict.name == FC and closure.check(*RING, 0.5).verdict.name == FC
            assert r.details["status"] in {**dict.fromkeys(graspit.STATUSES), **dict.fromkeys(dexnet.STATUSES),
                                           **dict.fromkeys(frogger.STATUSES)}


def test_planar_grasps_are_declined():
    for name in oracles.registry.OPT_IN:
        r = oracles.get(name)(*PLANAR)
        assert r.verdict.name == UNK and r.reason and r.details["status"] in ("planar", "not-two-contacts")


# ---- GraspIt! ----

def test_graspit_epsilon_and_its_frame():
    r = oracles.get("graspit-qhull")(*RING, 0.5)
    assert r.details["epsilon"] == pytest.approx(-r.details["max_offset"]) and r.details["epsilon"] > 0
    assert r.settings["qhull_options"] == "Pp n Qx QJ C-0.0001" and r.settings["seed"] == 1
    tx, ty = graspit.frame(np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]))
    assert tx[0].tolist() == [0.0, -1.0, 0.0] or tx[0].tolist() == [-0.0, -1.0, 0.0]  # n x z along x
    assert np.allclose(tx[1], [0.0, 1.0, 0.0]) and np.allclose(ty[1], [-1.0, 0.0, 0.0])  # n x x otherwise
    W = graspit.wrenches(*RING, 0.5)
    assert W.shape == (24, 6)


def test_graspit_joggle_decides_an_exact_boundary_case():
    """The tangent-plane grasp: its float pyramid is exactly force closure (rounding), its hull
    passes the origin within 1e-10, and qhull's joggle seed decides the answer."""
    assert closure.check(*TANGENT).verdict.name == "EQUILIBRIUM"
    assert hull_relation(graspit.wrenches(*TANGENT)) == "inside"
    answers = [graspit.check(*TANGENT, seed=s).verdict.name for s in range(1, 7)]
    assert answers[:3] == [NO, NO, FC]  # seed 1 is qhull's default (GraspIt! passes no QR)
    assert graspit.check(*TANGENT, seed=3).settings["qhull_options"].endswith("QR-3")
    assert graspit.check(*TANGENT, seed=3).details["seed"] == 3


def test_graspit_frictionless_contact_is_a_qhull_error_not_force_closure():
    # a frictionless contact keeps 8 copies of its wrench; with GraspIt!'s C-0.0001 pre-merge qhull
    # stops ("too degenerate"), and GraspIt! clears the wrench space: not force closure, epsilon -1
    r = oracles.get("graspit-qhull")(*RING, [0.5, 0.5, 0.0])
    assert r.verdict.name == NO and r.details["status"] == "qhull-error" and r.details["epsilon"] == -1.0
    assert "QH" in r.details["qhull_error"]


# ---- Dex-Net and graspnetAPI ----

def test_dexnet_qp_threshold_calls_an_equilibrium_force_closure():
    # one frictionless contact: an equilibrium, whose wrench hull touches the origin
    assert closure.check(*RING, [0.5, 0.5, 0.0]).verdict.name == "EQUILIBRIUM"
    r = oracles.get("dexnet-qp")(*RING, [0.5, 0.5, 0.0])
    assert r.verdict.name == FC and r.details["min_norm"] < dexnet.WRENCH_NORM_THRESH
    # the regulariser's part stays in the distance: never below sqrt(1e-10 / m)
    assert r.details["min_norm"] >= np.sqrt(dexnet.WRENCH_REGULARIZER / 24) * 0.99


def test_dexnet_qp_unscaled_torques_on_a_tiny_grasp():
    P, N, M = G.case("tiny-3d", 0, 1)  # 1e-150 across: torques vanish beside the forces
    assert closure.check(P, N, M).verdict.name == NO
    assert verdict("dexnet-qp", P, N, M) == FC
    assert verdict("dexnet-qp", P * 2.0 ** 497, N, M) == NO  # the same grasp at unit size


def test_dexnet_ferrari_canny_weight_count_and_qhull_error():
    P, N, M = G.case("near-marginal-3d", 0, 0)  # force closure by a hair
    assert closure.check(P, N, M).verdict.name == FC
    r = oracles.get("dexnet-ferrari-canny")(P, N, M)
    assert r.verdict.name == NO and r.details["status"] == "zero-on-boundary" and r.details["nonzero_weights"] <= 5
    # a frictionless contact: qhull cannot build the hull (pyhull's empty output): quality 0
    r = oracles.get("dexnet-ferrari-canny")(*RING, [0.5, 0.5, 0.0])
    assert r.verdict.name == NO and r.details["status"] == "qhull-error"
    q = dexnet.ferrari_canny(*RING, 0.5, quality=True).details["quality"]
    assert q >= np.sqrt(dexnet.WRENCH_REGULARIZER / 6)


def test_dexnet_antipodal_two_contacts():
    p1, p2 = [0.0, 0.0, 0.0], [1.0, 0.0, 0.0]
    # frictionless contacts exactly along their line pass (arccos 1 = 0 is not > arctan 0): two
    # frictionless contacts are never force closure
    assert dexnet.antipodal_test(p1, [1, 0, 0], p2, [-1, 0, 0], 0.0, 0.0) == (True, "within-cones")
    # use_abs_value: outward normals (pulling fingers) pass too
    assert dexnet.antipodal_test(p1, [-1, 0, 0], p2, [1, 0, 0], 0.5, 0.5)[0] is True
    # on the cone's boundary: angle atan(1/2) exactly representable up to rounding either way
    assert dexnet.antipodal_test(p1, [1, 0.25, 0], p2, [-1, 0, 0], 0.5, 0.5)[0] is True
    assert dexnet.antipodal_test(p1, [1, 0.75, 0], p2, [-1, 0, 0], 0.5, 0.5) == (False, "outside-cone")
    assert dexnet.antipodal_test(p1, [1, 0, 0], p1, [-1, 0, 0], 0.5, 0.5) == (False, "same-point")
    r = oracles.get("dexnet-antipodal")(*RING, 0.5)
    assert r.verdict.name == UNK and r.details["status"] == "not-two-contacts"


def test_graspnet_soft_fingers_always_close_three_contacts():
    # +tau n_i and -tau n_i are both columns: their midpoint is the origin, whatever the grasp
    P, N, M = G.case("random-3d", 0, 0)
    assert closure.check(P, N, M).verdict.name == NO
    r = oracles.get("graspnet-soft")(P, N, M)
    assert r.verdict.name == FC and r.details["min_norm"] < 1e-4
    W = graspnet.wrenches(P, N, M)
    assert W.shape == (24 + 6, 6) and np.all(W[24:, :3] == 0)
    assert np.allclose(W[24:27, 3:], np.pi * 0.005 ** 2 * 0.01 * np.asarray(M)[:, None]
                       * (np.asarray(N) / np.linalg.norm(N, axis=1)[:, None]))


# ---- FRoGGeR ----

def test_dexnet_solver_failure_stops_the_tool():
    """RING 2^100 times as large: torques 2^100 beside unit forces, a Gram matrix near 2^200 and a
    1e-10 regulariser lost in it; cvxopt raises there (Rank(A) < p or Rank([P; A; G]) < n), which
    Dex-Net does not catch: ToolError (ERROR), not "not force closure"."""
    P = RING[0] * 2.0 ** 100
    for name in ("dexnet-qp", "graspnet-soft"):
        with pytest.raises(ToolError, match="min-norm QP fails"):
            oracles.get(name)(P, RING[1], 0.5)
    from closure.testing import harness as H
    assert H.run_method("dexnet-qp", P, RING[1], [0.5] * 3, H.resolve("dexnet-qp"))[0] == "ERROR"


def test_graspnet_soft_three_contacts_is_always_force_closure():
    """Its torsion columns +tau n_i and -tau n_i have the origin as midpoint: the weights 1/2, 1/2
    on them give min-norm at most sqrt(reg / 2) ~ 7e-6 < 1e-3 for any grasp: three contacts on a plane all
    pushing the same way (no equilibrium at all) are force closure to it."""
    P, N = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], [[0.0, 0.0, 1.0]] * 3
    assert closure.check(P, N, 0.1).verdict.name == NO
    r = graspnet.check(P, N, 0.1)
    # the optimum is at most sqrt(1e-10 / 2); the solver stops within its own tolerance above it
    assert r.verdict.name == FC and r.details["min_norm"] < 1e-4


def test_frogger_frictionless_contact_stops_the_tool():
    for name in ("frogger-min-weight", "frogger-ferrari-canny"):
        with pytest.raises(ToolError, match="mu > 0"):
            oracles.get(name)(*RING, [0.5, 0.5, 0.0])


def test_frogger_min_weight_has_no_rank_check_and_a_tolerance():
    assert closure.check(*COINCIDENT).verdict.name == "EQUILIBRIUM"
    r = oracles.get("frogger-min-weight")(*COINCIDENT)
    assert r.verdict.name == FC and r.details["l_star"] > 0  # the origin in the relative interior of a flat hull
    r = oracles.get("frogger-min-weight")(*RING, 0.5)
    assert r.details["l_bar"] == pytest.approx(1.0) and r.details["accept_at"] == pytest.approx(1e-6 / 12 - 1e-5)
    # an equilibrium on the hull's boundary: l* = 0, below the metric's cut-off 1e-6 / 12, but the
    # success flag's tolerance (g <= 1e-5) accepts it (reports/cases/peers/6d77bcf045c340e0.json)
    P = [[-1.25, 0.75, -1.5], [-0.125, 1.5, 0.25], [-1.125, 0.375, 1.5]]
    N = [[0.0, 0.0, 1.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]]
    M = [0.5, 1.0, 0.5]
    assert closure.check(P, N, M).verdict.name == "EQUILIBRIUM"
    loose, strict = frogger.min_weight(P, N, M), frogger.min_weight(P, N, M, strict=True)
    assert loose.details["l_star"] == 0 and loose.verdict.name == FC and strict.verdict.name == NO
    assert loose.details["accept_at"] < 0 < strict.details["accept_at"]


def test_frogger_min_weight_infeasible_lp_is_accepted_as_frogger_does():
    """Three contacts on the plane z = 0 all pushing up (+z): every primitive force has the same
    z-component 1/sqrt(1 + mu^2) > 0, so with weights summing to 1 the force sum has that
    z-component too: W a = 0 has no solution, the LP is infeasible. FRoGGeR ignores the status and
    reads quantecon's unwritten x (zeros): l* = 0 >= 1e-6/12 - 1e-5, accepted."""
    P, N, M = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], [[0.0, 0.0, 1.0]] * 3, 0.1
    assert closure.check(P, N, M).verdict.name == NO
    r = frogger.min_weight(P, N, M)
    assert r.verdict.name == FC and r.details["status"] == "lp-infeasible" and r.details["l_star"] == 0.0
    assert r.details["lp_status"] == 2 and "l* read as 0" in r.settings["on_infeasible"]
    assert frogger.min_weight(P, N, M, strict=True).verdict.name == NO  # 0 < 1e-6 / 12


def test_frogger_ferrari_canny_flat_set_raises_and_frame():
    with pytest.raises(ToolError, match="ConvexHull"):
        oracles.get("frogger-ferrari-canny")(*COINCIDENT)
    tx, ty = frogger.frame(np.array([[0.0, 0.0, 1.0]]))
    z = np.array([1.2, 2.3, 0.0])
    assert np.allclose(tx[0], z / np.linalg.norm(z)) and np.allclose(ty[0], np.cross([0, 0, 1], tx[0]))
    W = frogger.wrenches(*RING, 0.5)
    assert W.shape == (12, 6) and np.allclose(np.linalg.norm(W[:, :3], axis=1), 1.0)  # unit primitive forces


def test_wrench_builders_take_k_contacts():
    """closure.check takes three contacts today; the conventions' own parts take any k (two for
    the antipodal test above, up to 16), so they follow their tools once check does."""
    from oracles.conventions._wrench import Contacts

    for k in (2, 4, 16):
        rng = np.random.default_rng(k)
        C = Contacts(rng.standard_normal((k, 3)), rng.standard_normal((k, 3)), np.full(k, 0.5))
        assert graspit.wrenches(None, None, None, C=C).shape == (8 * k, 6)
        assert dexnet.grasp_matrix(C).shape == (8 * k, 6)
        assert dexnet.grasp_matrix(C, soft_fingers=True).shape == (10 * k, 6)
        W = frogger.wrenches(None, None, None, C=C)
        assert W.shape == (4 * k, 6)
        lstar, outcome, _ = frogger.min_weight_lp(W)
        assert outcome in ("solved", "infeasible", "failed") and (lstar is None or lstar <= 1.0 / (4 * k) + 1e-9)


def test_two_contact_squeeze_through_the_methods():
    """Two antipodal point contacts with friction: never force closure in 3-D (nothing resists a
    torque about their line), yet the antipodal test (Nguyen's, no torsion) accepts them, as do the
    threshold and the rank-blind min-weight LP; GraspIt!'s pre-merge makes the flat set a qhull error."""
    P, N = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]], [[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]]
    assert verdict("dexnet-antipodal", P, N, 0.5) == FC
    assert oracles.get("graspnet-soft")(P, N, 0.5).details["test"] == "antipodal"
    assert verdict("dexnet-qp", P, N, 0.5) == FC
    assert verdict("frogger-min-weight", P, N, 0.5) == FC
    r = oracles.get("graspit-qhull")(P, N, 0.5)
    assert r.verdict.name == NO and r.details["status"] == "qhull-error"
    with pytest.raises(ToolError):
        oracles.get("frogger-ferrari-canny")(P, N, 0.5)


# ---- rules pinned by cases whose answers are derived beside them ----

class _Hull:
    """A stand-in for scipy's ConvexHull with given facet offsets (equations' last column)."""

    def __init__(self, offsets):
        self.equations = np.c_[np.eye(len(offsets), 6), offsets]


def test_graspit_zero_offset_counts_as_force_closure(monkeypatch):
    """GraspIt!'s computeHyperplaneMetrics (gws.cpp): only a positive offset breaks force closure,
    so a largest offset of exactly 0 (the origin on a facet) is force closure with epsilon 0."""
    monkeypatch.setattr(graspit, "ConvexHull", lambda W, qhull_options: _Hull([0.0, -0.5, -1.0]))
    r = graspit.check(*RING, 0.5)
    assert r.verdict.name == FC and r.details["status"] == "no-positive-offset" and r.details["epsilon"] == 0.0
    monkeypatch.setattr(graspit, "ConvexHull", lambda W, qhull_options: _Hull([2.0 ** -60, -0.5, -1.0]))
    r = graspit.check(*RING, 0.5)
    assert r.verdict.name == NO and r.details["epsilon"] == -1.0


@pytest.mark.parametrize("d,want", [(0.01, NO), (0.001, FC), (0.0018, FC), (0.0022, NO)])
def test_dexnet_threshold_on_a_derived_distance(d, want):
    """Two frictionless contacts pushing against each other along z, offset by d along x. Their
    16 (equal) edge wrenches about the centroid are (0, 0, +-1, 0, d/2, 0): with weights L1 + L2 = 1
    on the two, |G l|^2 = (L1 - L2)^2 + d^2 / 4, least at L1 = L2, and the regulariser adds
    1e-10 * 16 (1/16)^2: min_norm = sqrt(d^2 / 4 + 6.25e-12) ~ d / 2 against 1e-3."""
    P, N = [[0.0, 0.0, 0.0], [d, 0.0, 1.0]], [[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]]
    assert closure.check(P, N, 0.0).verdict.name == NO  # the torque d/2 about y is never cancelled
    r = dexnet.qp(P, N, 0.0)
    assert r.details["min_norm"] == pytest.approx((d * d / 4 + 6.25e-12) ** 0.5, rel=1e-3)
    assert r.verdict.name == want


def test_frogger_ferrari_canny_answers_no_where_every_force_points_up():
    """Three contacts on the plane z = 0 with normals tilted at most 5.7 degrees from +z and mu = 0.3
    (cones 16.7 degrees wide): every primitive force has a positive z-component, so the plane
    f_z = 0 separates the origin from the (full-dimensional) wrench hull: a facet has a positive
    offset, Q = -1, not force closure."""
    P = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]
    N = [[0.0, 0.0, 1.0], [0.1, 0.0, 1.0], [0.0, 0.1, 1.0]]
    assert np.all(frogger.wrenches(P, N, 0.3)[:, 2] > 0)
    r = frogger.ferrari_canny(P, N, 0.3)
    assert r.verdict.name == NO and r.details["status"] == "not-contained" and r.details["quality"] == -1.0
    assert frogger.ferrari_canny(*RING, 0.5).verdict.name == FC


def test_huge_inputs_warn_nothing():
    """mu = 1e300 and points at 1e300 overflow inside the conventions (inf edges or torques, as
    the tools get): the overflow is silenced where it happens, never process-wide."""
    import warnings

    P = RING[0] * 1e300
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for name in ("graspit", "dexnet", *oracles.registry.OPT_IN):
            for args in ((*RING, 1e300), (P, RING[1], 0.5)):
                try:
                    oracles.get(name)(*args)
                except ToolError:
                    pass


def test_dexnet_no_answer_where_every_force_points_up():
    """The tilted upward contacts above with Dex-Net's unnormalised edges n + mu t: every edge's
    z-component is at least cos(5.7 deg) - 0.3 sin(5.7 deg) > 0.96, so |G l| >= 0.96 for weights
    summing to 1: min_norm far above 1e-3, not force closure for both QP-based conventions."""
    P = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]
    N = [[0.0, 0.0, 1.0], [0.1, 0.0, 1.0], [0.0, 0.1, 1.0]]
    for r in (dexnet.qp(P, N, 0.3), dexnet.ferrari_canny(P, N, 0.3)):
        assert r.verdict.name == NO and r.details["status"] == "min-norm-above-threshold"
        assert r.details["min_norm"] > 0.96
