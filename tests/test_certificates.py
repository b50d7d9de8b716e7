"""closure.verify: accepts the certificates closure makes, rejects tampered ones."""

import copy
import math
from fractions import Fraction

import pytest

import closure
from cases_known import CASES

BY_NAME = {c[0]: c for c in CASES}


def case(name):
    _, p, n, mu, *_ = BY_NAME[name]
    return p, n, mu, closure.check(p, n, mu).certificate


def ulp_up(s):
    x = Fraction(s) if isinstance(s, str) else Fraction(0)
    f = float(x)
    return str(Fraction(math.nextafter(f, math.inf)) if f != 0 else Fraction(1, 2**1074))


def test_known_certificates_verify():
    for name, p, n, mu, *_ in CASES:
        r = closure.check(p, n, mu)
        assert closure.verify(p, n, mu, r.certificate), name


@pytest.mark.parametrize("name", ["disc-120-mu-quarter", "squeeze-plus-pusher", "cube-two-opposite-one-side"])
def test_fc_force_tampering(name):
    p, n, mu, cert = case(name)
    assert cert["verdict"] == "FORCE_CLOSURE"
    flipped = copy.deepcopy(cert)
    flipped["internal_force"] = [[("-" + x if not x.startswith("-") else x[1:]) for x in f] for f in cert["internal_force"]]
    assert not closure.verify(p, n, mu, flipped), "negated forces point out of the cones"
    swapped = copy.deepcopy(cert)
    swapped["internal_force"] = [cert["internal_force"][1], cert["internal_force"][0], cert["internal_force"][2]]
    assert not closure.verify(p, n, mu, swapped), "forces belong to their contacts"
    nudged = copy.deepcopy(cert)
    nudged["internal_force"][0][0] = ulp_up(nudged["internal_force"][0][0])
    assert not closure.verify(p, n, mu, nudged), "one ulp breaks sum f = 0"
    relabel = dict(cert, verdict="EQUILIBRIUM")
    assert not closure.verify(p, n, mu, relabel), "an EQUILIBRIUM claim needs a wrench too"


def test_certificate_is_for_its_grasp():
    p, n, mu, cert = case("squeeze-plus-pusher")
    moved = [list(r) for r in p]
    moved[2][0] = math.nextafter(moved[2][0], math.inf)  # one ulp: the moments no longer balance
    assert not closure.verify(moved, n, mu, cert)


def test_marginal_equilibrium_is_tight():
    # the squeeze on both cone boundaries: one ulp less friction and the
    # internal force leaves the cones
    p, n, mu, cert = case("edge-on-both-cone-boundaries")
    assert cert["verdict"] == "EQUILIBRIUM"
    assert closure.verify(p, n, mu, cert)
    assert not closure.verify(p, n, math.nextafter(mu, 0), cert)


@pytest.mark.parametrize("name", ["all-push-up", "plane-misses-cone", "collinear-3d-all-up"])
def test_no_equilibrium_wrench_tampering(name):
    p, n, mu, cert = case(name)
    assert cert["verdict"] == "NO_EQUILIBRIUM"
    neg = copy.deepcopy(cert)
    w = neg["wrench"]
    w["force"] = [("-" + x if not x.startswith("-") else x[1:]) if x != "0" else x for x in w["force"]]
    if isinstance(w["torque"], list):
        w["torque"] = [("-" + x if not x.startswith("-") else x[1:]) if x != "0" else x for x in w["torque"]]
    elif w["torque"] != "0":
        w["torque"] = w["torque"][1:] if w["torque"].startswith("-") else "-" + w["torque"]
    assert not closure.verify(p, n, mu, neg), "the opposite wrench is produced by every grasp force"
    zero = copy.deepcopy(cert)
    zero["wrench"] = {"force": ["0"] * len(w["force"]), "torque": ["0"] * 3 if isinstance(w["torque"], list) else "0"}
    assert not closure.verify(p, n, mu, zero)
    claim_fc = dict(cert, verdict="FORCE_CLOSURE")
    assert not closure.verify(p, n, mu, claim_fc)


def test_malformed_certificates_are_rejected_not_raised():
    p, n, mu, cert = case("disc-120-mu-quarter")
    for bad in [None, {}, [], "x", dict(cert, dimension=3), dict(cert, format=1, verdict="MAYBE"),
                dict(cert, internal_force=[["a", "b"]] * 3), dict(cert, internal_force=[[1, 2]]),
                dict(cert, radicands=["-1"], internal_force=[[[0, 1], "0"]] * 3)]:
        assert closure.verify(p, n, mu, bad) is False


def test_algebraic_numbers_are_checked_exactly():
    # sqrt(2) * (0, -1, 1) is the ray where the cones touch; claim it with the wrong radicand
    p = [[0.0, 0.0, 0.0]] * 3
    n = [[0.0, 0.0, 1.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]]
    r = closure.check(p, n, 1.0)
    assert r.verdict == closure.Verdict.EQUILIBRIUM and closure.verify(p, n, 1.0, r.certificate)
    forged = {"format": "closure-certificate/1", "verdict": "EQUILIBRIUM", "dimension": 3,
              "radicands": ["2"], "internal_force": [["0", ["0", "-1"], ["0", "1"]], ["0"] * 3, ["0", ["0", "1"], ["0", "-1"]]],
              "wrench": r.certificate["wrench"]}
    assert closure.verify(p, n, 1.0, forged)
    forged["radicands"] = ["3"]  # same shape, still on the boundary: scaling does not matter
    assert closure.verify(p, n, 1.0, forged)
    forged["internal_force"][0][1] = ["1", "-1"]  # 1 - sqrt(3) != -sqrt(3): leaves the cone boundary
    assert not closure.verify(p, n, 1.0, forged)
