"""Hostile inputs that were mishandled: each is refused with InvalidGrasp, or
decided and certified, the same by check and verify."""

import copy
import pickle

import numpy as np
import pytest

import closure as C

P = [[0, 0], [1, 0], [0, 1]]
N = [[1, 1], [-1, 1], [1, -2]]


def cert():
    return C.check(P, N, 0.5).certificate


@pytest.mark.parametrize("bad", [
    {"mu": 10 ** 400},                                  # an int beyond the float range: OverflowError before
    {"mu": np.timedelta64(1, "s")},                     # an np.integer that float() refuses: TypeError before
    {"points": [[10 ** 400, 0], [1, 0], [0, 1]]},
    {"points": np.ma.array([[0, 0], [1, 0], [np.nan, 1]], mask=[[0, 0], [0, 0], [1, 0]])},  # a masked NaN
    {"points": np.ma.array([[0, 0], [1, 0], [0, 1]], mask=[[0, 0], [0, 0], [1, 0]])},      # a hidden value
    {"points": [{0: 9, 1: 9}, [1, 0], [0, 1]]},         # a dict row was read as its keys
    {"points": [{0.0, 1.0}, [1, 0], [0, 1]]},           # a set row has no order
])
def test_refused_by_check_verify_and_grasp(bad):
    args = {"points": P, "normals": N, "mu": 0.5, **bad}
    with pytest.raises(C.InvalidGrasp):
        C.check(**args)
    with pytest.raises(C.InvalidGrasp):
        C.verify(args["points"], args["normals"], args["mu"], cert())
    with pytest.raises(C.InvalidGrasp):
        C.Grasp(args["points"], args["normals"], args["mu"])


@pytest.mark.filterwarnings("ignore::PendingDeprecationWarning")
def test_matrix_is_read_as_a_plain_array():
    # np.matrix rows are 2-D: validation used to fail inside numpy ("truth value ... ambiguous")
    r = C.check(np.matrix(P, float), np.matrix(N, float), 0.5)
    assert r.verdict == C.check(P, N, 0.5).verdict
    assert C.verify(np.matrix(P, float), np.matrix(N, float), 0.5, r.certificate)


@pytest.mark.parametrize("clone", [lambda g: g, copy.deepcopy, lambda g: pickle.loads(pickle.dumps(g))])
def test_a_grasp_changed_after_validation_is_validated_again(clone):
    # Grasp arrays can be made writeable (setflags on the owner, deepcopy, pickle) and
    # changed; check then reached an internal assertion. It validates the Grasp again.
    g = clone(C.Grasp(P, N, 0.5))
    mu = g.mu
    while mu.base is not None:
        mu = mu.base
    mu.setflags(write=True)
    g.mu[...] = -0.5
    with pytest.raises(C.InvalidGrasp):
        C.check(g)
    with pytest.raises(C.InvalidGrasp):
        C.verify(g, certificate=cert())


def test_a_certificate_that_is_not_plain_data_gives_false():
    class Key(str):
        def __hash__(self):
            return hash(str(self))

        def __eq__(self, other):
            raise RuntimeError("hostile key")
    c = dict(cert())
    c[Key("verdict")] = c.pop("verdict")
    assert C.verify(P, N, 0.5, c) is False


def test_mixed_scale_certificate_verifies():
    # check wrote a 16,308-digit wrench integer (822,215 digits in all) for this non-collinear
    # grasp, beyond the format's old bounds, so verify refused check's own certificate
    p = [[-7.983674700015283e-110, 1.0726667505799252e-247, -2.9273397577908224e+16],
         [-8.29072181333874e-76, 8.426686569667106e+306, -1.498797955988901e+19],
         [1.08825376648166e+175, 3.10130032290503e-266, -2.0773386239459676e+276]]
    n = [[6.123604138420603e+200, -8.655577600107373e+273, 4e-323],
         [1.4757395261563676e+20, -3.18950238493599e-204, 2.284057971781017e+287],
         [6.64613997944956e+35, 3.05175781263771e-05, -1.302346569127238e+238]]
    mu = 0.7000000000000001
    r = C.check(p, n, mu)
    assert r.verdict == C.Verdict.NO_EQUILIBRIUM and r.certified
    assert C.verify(p, n, mu, r.certificate)
    assert C.check_batch([p], [n], [[mu] * 3])[0] == int(r.verdict)


def test_check_batch_refuses_masked_arrays():
    # np.asarray drops the mask, so check_batch decided from the hidden values
    p = np.ma.array([[[0, 0], [1, 0], [0, 1]]], mask=[[[0, 0], [0, 0], [1, 0]]])
    with pytest.raises(C.InvalidGrasp, match="masked"):
        C.check_batch(p, [N], 0.5, on_invalid="code")
