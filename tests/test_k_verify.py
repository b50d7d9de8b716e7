"""closure.verify on grasps of k contacts: certificates written by hand, valid and forged.

The rules (docs/design.md, section "Certificates"): FORCE_CLOSURE needs internal forces whose
support S (the nonzero rows) lies in the cones' relative interiors and whose cones' span is
mapped onto the wrench space; the wrench conditions hold at all k contacts; one row per contact.
"""

from __future__ import annotations

import pytest

import closure
from closure.checker.format import FORMAT

# four fingers on a cross, pushing inward; contact i is at CROSS[i]
CROSS = [[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]]
CROSS_N = [[-1.0, 0.0], [1.0, 0.0], [0.0, -1.0], [0.0, 1.0]]


def cert(verdict, d, forces=None, wrench=None):
    out = {"format": FORMAT, "verdict": verdict, "dimension": d}
    if forces is not None:
        out["internal_force"] = forces
    if wrench is not None:
        out["wrench"] = {"force": wrench[0], "torque": wrench[1]}
    return out


SQUEEZE4 = [["-1", "0"], ["1", "0"], ["0", "-1"], ["0", "1"]]


def test_four_finger_force_closure_verifies():
    # two antipodal squeezes, along the normals: internal, strictly inside the cones (mu > 0)
    assert closure.verify(CROSS, CROSS_N, 0.5, cert("FORCE_CLOSURE", 2, SQUEEZE4))


def test_force_closure_of_a_subset_with_zero_forces_elsewhere_verifies():
    # one antipodal frictional pair is already in force closure in the plane; the other two
    # contacts carry zero force (S = {0, 1}) and are frictionless
    forces = [["-1", "0"], ["1", "0"], ["0", "0"], ["0", "0"]]
    assert closure.verify(CROSS, CROSS_N, [0.5, 0.5, 0.0, 0.0], cert("FORCE_CLOSURE", 2, forces))


def test_two_contact_antipodal_force_closure_verifies():
    c = cert("FORCE_CLOSURE", 2, [["-1", "0"], ["1", "0"]])
    assert closure.verify(CROSS[:2], CROSS_N[:2], 0.5, c)
    assert not closure.verify(CROSS[:2], CROSS_N[:2], 0.0, c)  # frictionless: the span has rank 1


def test_force_closure_whose_support_does_not_span_fails():
    # S = {0, 1} are frictionless: their span maps to rank 1, although the whole grasp (with the
    # frictional contacts 2 and 3) spans the wrench space
    forces = [["-1", "0"], ["1", "0"], ["0", "0"], ["0", "0"]]
    assert not closure.verify(CROSS, CROSS_N, [0.0, 0.0, 0.5, 0.5], cert("FORCE_CLOSURE", 2, forces))


def test_zero_force_vectors_fail():
    zero = [["0", "0"]] * 4
    assert not closure.verify(CROSS, CROSS_N, 0.5, cert("FORCE_CLOSURE", 2, zero))
    assert not closure.verify(CROSS, CROSS_N, 0.0, cert("EQUILIBRIUM", 2, zero, (["0", "0"], "1")))


@pytest.mark.parametrize("rows", [2, 3, 5, 16])
def test_wrong_row_counts_fail(rows):
    forces = (SQUEEZE4 + [["0", "0"]] * 16)[:rows]
    assert not closure.verify(CROSS, CROSS_N, 0.5, cert("FORCE_CLOSURE", 2, forces))
    assert not closure.verify(CROSS, CROSS_N, 0.0, cert("EQUILIBRIUM", 2, forces, (["0", "0"], "1")))


def test_frictionless_cross_equilibrium_verifies():
    # the squeezes are an equilibrium; the pure torque is resisted by no contact (g_i . n_i = 0)
    c = cert("EQUILIBRIUM", 2, SQUEEZE4, (["0", "0"], "1"))
    assert closure.verify(CROSS, CROSS_N, 0.0, c)
    assert not closure.verify(CROSS, CROSS_N, 0.5, c)  # with friction the torque is resisted
    # not force closure: the support's span has rank 2
    assert not closure.verify(CROSS, CROSS_N, 0.0, cert("FORCE_CLOSURE", 2, SQUEEZE4))


def test_a_wrench_that_fails_at_the_fourth_contact_fails():
    # three fingers pushing along +x: the wrench w_f = (-1, 0) separates them strictly;
    # a fourth finger pushing along -x is not separated by it
    pts = [[0.0, 0.0], [0.0, 1.0], [0.0, 2.0], [3.0, 1.0]]
    nrm = [[1.0, 0.0], [1.0, 0.0], [1.0, 0.0], [-1.0, 0.0]]
    w = cert("NO_EQUILIBRIUM", 2, wrench=(["-1", "0"], "0"))
    assert closure.verify(pts[:3], nrm[:3], 0.1, w)
    assert not closure.verify(pts, nrm, 0.1, w)
    e = cert("EQUILIBRIUM", 2, [["1", "0"], ["0", "0"], ["0", "0"], ["-1", "0"]], (["-1", "0"], "0"))
    assert not closure.verify(pts, nrm, 0.1, e)


def test_a_force_outside_the_fifth_cone_fails():
    # five contacts in 3-D; the internal force is an antipodal squeeze of contacts 0 and 4,
    # valid inside the cones, forged at contact 4 (outside its cone)
    pts = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0], [-1.0, 0.0, 0.0]]
    nrm = [[-1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0], [1.0, 0.0, 0.0]]
    z = ["0", "0", "0"]
    good = [["-1", "0", "0"], z, z, z, ["1", "0", "0"]]
    wrench = (z, ["1", "0", "0"])  # the pure torque about the x axis: contacts 0 and 4 cannot resist it
    assert closure.verify(pts[:1] + pts[4:], nrm[:1] + nrm[4:], 0.0,
                          cert("EQUILIBRIUM", 3, [good[0], good[4]], wrench))
    assert closure.verify(pts, nrm, 0.0, cert("EQUILIBRIUM", 3, good, wrench))  # g_i . n_i = 0 at 1, 2, 3
    assert not closure.verify(pts, nrm, 0.5, cert("EQUILIBRIUM", 3, good, wrench))  # friction at 1, 2, 3 resists
    bent = [["-1", "0", "0"], z, z, z, ["1", "0", "1"]]
    assert not closure.verify(pts, nrm, 0.5, cert("FORCE_CLOSURE", 3, bent))
    assert not closure.verify(pts, nrm, 0.5, cert("FORCE_CLOSURE", 3, good))  # a pair: rank 5


def test_a_force_closure_whose_fourth_loaded_contact_leaves_its_cone_fails():
    # every cone (mu = 1/2) lies in z > 0 and c_i = -n_i for the first three: no equilibrium.
    # The forged rows are internal (sum f = 0, sum c x f = 0: c_3 lies on the line of f_3) and
    # the first three are strictly inside their cones; f_3 . n_3 = -3 < 0. A check that reads
    # the cones of only three loaded contacts accepts it.
    n = [[1.0, 0, 1], [-1.0, 1, 1], [-1.0, -1, 1], [0, 0, 1.0]]
    c = [[-1.0, 0, -1], [1.0, -1, -1], [1.0, 1, -1], [-1.0, 0, 3]]
    forged = cert("FORCE_CLOSURE", 3, [["1", "0", "1"], ["-1", "1", "1"], ["-1", "-1", "1"], ["1", "0", "-3"]])
    assert not closure.verify(c, n, 0.5, forged)
    assert closure.verify(c, n, 0.5, cert("NO_EQUILIBRIUM", 3, wrench=(["0", "0", "-1"], ["0", "0", "0"])))
    # the same rows in another order (the bad row first, last, in the middle) fail too
    for perm in ([3, 0, 1, 2], [0, 3, 1, 2], [1, 2, 0, 3]):
        rows = [forged["internal_force"][i] for i in perm]
        assert not closure.verify([c[i] for i in perm], [n[i] for i in perm], 0.5, cert("FORCE_CLOSURE", 3, rows))


def test_algebraic_forces_are_three_contact_only():
    # a well-formed algebraic certificate (a marginal collinear equilibrium over a quadratic
    # irrational) verifies on its three contacts; the format gives algebraic forces three rows
    # only, so on the same grasp plus a copy of contact 0 (where the wrench condition and the
    # force claims would still hold) it is refused, with three rows or four
    import copy
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).parent))
    from test_collinear_exact import ALGEBRAIC

    p, n, mu = ALGEBRAIC
    c = closure.check(p, n, mu).certificate
    assert "algebraic_force" in c and closure.verify(p, n, mu, c)
    p4, n4 = p + [p[0]], n + [n[0]]
    assert not closure.verify(p4, n4, mu, c)
    c4 = copy.deepcopy(c)
    c4["algebraic_force"]["force"].append([[["0", "0"]], [["0", "0"]], [["0", "0"]]])
    assert not closure.verify(p4, n4, mu, c4)


def test_the_balance_modulo_a_prime_is_not_only_a_fixed_prime():
    # a balance that fails by exactly the fixed prime 2^61 - 1 passes that prime; the random
    # prime drawn per call refuses it (a certificate cannot be written for a prime it cannot know)
    from closure.checker import claims
    from closure.checker.arith import Arith

    A = Arith(10**9)
    p = claims._PRIME
    cs = [([0, 0, 0], 1)] * 4
    forces = [([{0: p}, {}, {}], 1), ([{}, {}, {}], 1), ([{}, {}, {}], 1), ([{}, {}, {}], 1)]
    assert not claims._balance_mod(A, cs, forces)
    assert claims._balance_mod(A, cs, [([{}, {}, {}], 1)] * 4)
