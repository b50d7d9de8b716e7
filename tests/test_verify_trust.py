"""closure.verify on hostile certificates (issue 11: items 1, 3, 4 and the inf of item 11).

Each test says what it guards against; the reproducers are the issue's.
"""

import copy
import json
import math
import random
import sys
import threading
from decimal import Decimal, getcontext
from fractions import Fraction

import pytest
from cases_known import CASES
from forgeries import zero_root_fc_forgery, zero_root_forgery
from verifier_work import counted

import closure
from closure.checker.arith import Arith, parse_int
from closure.core.certificate import BOUNDS, rational_str

BY_NAME = {c[0]: c for c in CASES}


def grasp(name):
    _, p, n, mu, v, *_ = BY_NAME[name]
    return p, n, mu, v


def cert_of(name):
    p, n, mu, _ = grasp(name)
    return p, n, mu, closure.check(p, n, mu).certificate


def times(cert, lam, radicands):
    """The certificate with every number multiplied by the algebraic lam (a list of
    Fraction coefficients over `radicands`): still valid if lam > 0."""
    def mul(x):
        r = Fraction(x)
        return [rational_str(r * v) for v in lam]
    out = {k: cert[k] for k in ("format", "verdict", "dimension")}
    out["radicands"] = list(radicands)
    if "internal_force" in cert:
        out["internal_force"] = [[mul(x) for x in f] for f in cert["internal_force"]]
    if "wrench" in cert:
        w = cert["wrench"]
        out["wrench"] = {"force": [mul(x) for x in w["force"]],
                         "torque": mul(w["torque"]) if isinstance(w["torque"], str) else [mul(x) for x in w["torque"]]}
    return out


# -- item 1: forged radicands -----------------------------------------------------------


def test_issue_reproducer_zero_radicand_2d():
    # sqrt(0) = 0 makes every force zero, but a checker that assumes sqrt(D) > 0 read
    # the signs of the sqrt(0) parts: FORCE_CLOSURE "proved" for a NO_EQUILIBRIUM grasp
    p, n = [[0, 0], [1, 0], [0, 1]], [[1, 1], [-1, 1], [1, -2]]
    assert closure.check(p, n, 0.0).verdict == closure.Verdict.NO_EQUILIBRIUM
    forged = {"format": "closure-certificate/1", "verdict": "FORCE_CLOSURE", "dimension": 2, "radicands": ["0"],
              "internal_force": [[["0", "1"], ["0", "1"]], [["0", "-2"], ["0", "1"]], [["0", "1"], ["0", "-2"]]]}
    assert closure.verify(p, n, 0.0, forged) is False


# (grasp, claimed verdict): zero-root forgeries the old checker accepted (2-D and 3-D)
ZERO_ROOT = [("antiparallel-offset", "FORCE_CLOSURE"), ("antiparallel-offset", "EQUILIBRIUM"),
             ("plane-misses-cone", "EQUILIBRIUM"), ("tilted-too-far-3d", "EQUILIBRIUM"),
             ("tilted-normals-3d", "EQUILIBRIUM")]


@pytest.mark.parametrize("name,claim", ZERO_ROOT, ids=[f"{a}:{b}" for a, b in ZERO_ROOT])
def test_zero_root_forgeries_are_rejected(name, claim):
    p, n, mu, truth = grasp(name)
    assert truth.name != claim
    forged = zero_root_forgery(p, n, claim)
    assert forged is not None
    assert closure.verify(p, n, mu, forged) is False
    for bad in ("-1", "-1/2"):  # negative radicands: no real root at all
        assert closure.verify(p, n, mu, dict(forged, radicands=[bad])) is False


@pytest.mark.parametrize("name", ["squeeze-plus-pusher-frictionless", "B-on-a-contact", "cube-frictionless",
                                  "collinear-3d-marginal"])
def test_zero_root_force_closure_on_equilibrium(name):
    # a + sqrt(0) b with a the true equilibrium force: a checker reading sqrt(0) > 0
    # sees it strictly inside wherever a is on a cone boundary or zero on a ray
    p, n, mu, truth = grasp(name)
    assert truth == closure.Verdict.EQUILIBRIUM
    forged = zero_root_fc_forgery(p, n, mu, closure.check(p, n, mu).certificate)
    assert forged is not None
    assert closure.verify(p, n, mu, forged) is False


# FORCE_CLOSURE on 3-D EQUILIBRIUM grasps, accepted by the old checker: two radicands "0"
# act as nested positive infinitesimals, so the forces a + e1 b + e2 c (a the true
# equilibrium squeeze, b and c squeezes) looked strictly inside every cone
FC_ON_EQ_3D = {
    "tangent-plane": [[["45/131072", "10", "-20", "0"], ["0", "6", "-4", "0"], ["0", "0", "0", "0"]],
                      [["-45/131072", "-10", "8", "0"], ["0", "6", "8", "0"], ["0", "0", "0", "0"]],
                      [["0", "0", "12", "0"], ["0", "-12", "-4", "0"], ["0", "0", "0", "0"]]],
    "plane-misses-cone-squeeze": [[["0", "-6", "12", "0"], ["0", "6", "0", "0"], ["0", "0", "0", "0"]],
                                  [["-1/2", "10", "-2", "0"], ["0", "-6", "6", "0"], ["0", "0", "0", "0"]],
                                  [["1/2", "-4", "-10", "0"], ["0", "0", "-6", "0"], ["0", "0", "0", "0"]]],
}


@pytest.mark.parametrize("name", sorted(FC_ON_EQ_3D))
def test_issue_force_closure_forged_on_a_3d_equilibrium(name):
    p, n, mu, truth = grasp(name)
    assert truth == closure.Verdict.EQUILIBRIUM
    forged = {"format": "closure-certificate/1", "verdict": "FORCE_CLOSURE", "dimension": 3,
              "radicands": ["0", "0"], "internal_force": FC_ON_EQ_3D[name]}
    assert closure.verify(p, n, mu, forged) is False
    for rads in (["0", "1"], ["1", "0"], ["-1", "-1"]):
        assert closure.verify(p, n, mu, dict(forged, radicands=rads)) is False


def test_squares_and_dependent_radicands_are_exact():
    # every root is the positive one: a valid certificate times a positive algebraic
    # number over a perfect square and dependent radicands (sqrt 8 = 2 sqrt 2,
    # sqrt(2) sqrt(8) = 4) still verifies; times a negative one it must not
    for name in ("edge-on-both-cone-boundaries", "tangent-plane", "plane-misses-cone", "squeeze-plus-pusher"):
        p, n, mu, cert = cert_of(name)
        rads = ["2", "8", "9/4"]
        pos = [Fraction(1), Fraction(3), Fraction(-1), Fraction(0), Fraction(2, 7), Fraction(0), Fraction(0),
               Fraction(1)]
        # value 1 + 3 sqrt2 - 2 sqrt2 + 0 + (2/7)(3/2) + ... > 0
        assert closure.verify(p, n, mu, times(cert, pos, rads)), name
        neg = [-x for x in pos]
        assert not closure.verify(p, n, mu, times(cert, neg, rads)), name
        # zero in value (sqrt 8 - 2 sqrt 2) but not in its coefficients
        zero = [Fraction(0), Fraction(-2), Fraction(1), Fraction(0), Fraction(0), Fraction(0), Fraction(0), Fraction(0)]
        assert not closure.verify(p, n, mu, times(cert, zero, rads)), name


def _decimal_value(c, radicands):
    total = Decimal(0)
    for m, v in enumerate(c):
        t = Decimal(v.numerator) / Decimal(v.denominator)
        for j, d in enumerate(radicands):
            if m >> j & 1:
                t *= (Decimal(d.numerator) / Decimal(d.denominator)).sqrt()
        total += t
    return total


def test_signs_agree_with_high_precision_evaluation():
    # the recursive sign is right for any D > 0: squares, dependent radicands, rationals
    getcontext().prec = 120
    rng = random.Random(11)
    pool = [Fraction(2), Fraction(8), Fraction(9, 4), Fraction(3), Fraction(6), Fraction(1, 2), Fraction(50),
            Fraction(10**30 + 1), Fraction(4)]
    checked = zeros = 0
    for trial in range(600):
        R = rng.randint(1, 4)
        rads = [rng.choice(pool) for _ in range(R)]
        c = [Fraction(rng.randint(-30, 30), rng.randint(1, 5)) if rng.random() < 0.6 else Fraction(0)
             for _ in range(1 << R)]
        if trial % 3 == 0 and R >= 2:  # build an exact zero from a dependent pair
            c = [Fraction(0)] * (1 << R)
            rads[0], rads[1] = Fraction(2), Fraction(8)
            k = Fraction(rng.randint(1, 9))
            c[1], c[2] = 2 * k, -k  # 2k sqrt 2 - k sqrt 8 = 0
        A = Arith(10**12)
        A.set_radicands([rational_str(d) for d in rads])
        num = A.number([rational_str(x) for x in c])[0]
        s = A.sign(num)
        v = _decimal_value(c, rads)
        if abs(v) > Decimal(10) ** -60:
            assert s == (1 if v > 0 else -1), (rads, c, v)
            checked += 1
        else:
            assert s == 0, (rads, c, v)
            zeros += 1
    assert checked > 300 and zeros > 100


# -- item 3: bounded cost ----------------------------------------------------------------


#: issue 11, item 3: a small hostile input is refused by its shape, before any arithmetic and
#: with no list or string read whole (SHAPE_CALLS calls; about 360 measured), or within the
#: minimum work budget (arith.WORK_MIN, for any certificate of fewer than ~32,000 digits)
SHAPE_CALLS = 1_000
WORK_MIN = 3_000_000


def test_issue_small_hostile_inputs_are_rejected_fast():
    p, n, mu, cert = cert_of("squeeze-plus-pusher")
    hostile = [  # (refused by its shape, input): what each cost before, in the comment
        # an 11-character exponent (took > 120 s)
        (True, lambda: dict(cert, internal_force=[["1e100000000", "0"], ["0", "0"], ["0", "0"]])),
        # a 10^6-digit string (6.7 s)
        (True, lambda: dict(cert, internal_force=[["1" * 10**6, "0"], ["0", "0"], ["0", "0"]])),
        # ten radicands, 8 KB of JSON (27 s, 4.5x per radicand): well formed, so it is computed
        (False, lambda: dict(cert, radicands=[str(k) for k in range(2, 12)],
                             internal_force=[[[str(j + 1) for j in range(1024)], "0"], ["0", "0"], ["0", "0"]])),
        # 10^7 force rows, rejected by their count before any is read (900 MB before)
        (True, lambda: dict(cert, internal_force=[object()] * 10**7)),
        (True, lambda: dict(cert, internal_force=[["1", "0"]] * 10**7)),
        # a 10^7-entry algebraic number
        (True, lambda: dict(cert, radicands=["2"], internal_force=[[["1"] * 10**7, "0"], ["0", "0"], ["0", "0"]])),
    ]
    for by_shape, make in hostile:
        bad = make()
        ok, calls, units = counted(lambda bad=bad: closure.verify(p, n, mu, bad))
        del bad
        assert ok is False
        if by_shape:
            assert units == 0 and calls <= SHAPE_CALLS, (calls, units)
        else:
            assert units <= WORK_MIN, units


def test_valid_but_oversized_evidence_is_bounded():
    # a valid certificate times a positive algebraic number over 6-8 dependent radicands:
    # every test passes and every exact zero takes the recursion, the costliest input
    # found; under 64 KB it is answered within the work budget (True while the budget
    # lasts, False beyond it), at most work_budget(64,000 digits) = 12,288,000 units
    # (about 3,000,000 are charged here)
    p, n, mu, cert = cert_of("edge-on-both-cone-boundaries")
    rng = random.Random(5)
    for R, digits in ((6, 200), (7, 50), (8, 10)):
        lam = [Fraction(rng.randrange(10 ** (digits - 1), 10 ** digits)) for _ in range(1 << R)]
        big = times(cert, lam, [str(2 * (j + 1) ** 2) for j in range(R)])
        assert len(json.dumps(big)) < 64 * 1024
        ok, _, units = counted(lambda big=big: closure.verify(p, n, mu, big))
        assert ok in (True, False) and units <= 12_288_000, (R, digits, units)


def test_bounds_admit_what_check_writes():
    # the bounds are generous for check's certificates: the largest corpus and family
    # numbers are recorded in closure/core/certificate.py; here the known cases
    assert BOUNDS["MAX_RADICANDS"] >= 12 and BOUNDS["MAX_INT_DIGITS"] >= 10_000
    for name, p, n, mu, *_ in CASES:
        assert closure.verify(p, n, mu, closure.check(p, n, mu).certificate), name


# -- item 4: no process-wide state ---------------------------------------------------------


def test_ten_thousand_digit_numbers_round_trip_without_the_int_limit():
    # a valid certificate times an odd 10,000-digit integer: written by rational_str and
    # read by verify under the default int-string limit (4,300 digits), which stays put
    limit = sys.get_int_max_str_digits()
    p, n, mu, cert = cert_of("squeeze-plus-pusher")
    K = 10**9999 + 7
    s = rational_str(Fraction(K, 2**5))
    num, den = s.split("/")
    assert len(num) == 10_000 and den == "32" and parse_int(num, {}) == K
    scaled = copy.deepcopy(cert)
    scaled["internal_force"] = [[rational_str(Fraction(x) * K) for x in f] for f in cert["internal_force"]]
    assert closure.verify(p, n, mu, scaled)
    assert sys.get_int_max_str_digits() == limit


def test_verify_works_under_the_smallest_int_limit_and_leaves_it():
    p, n, mu, cert = cert_of("squeeze-plus-pusher")
    scaled = copy.deepcopy(cert)
    scaled["internal_force"] = [[rational_str(Fraction(x) * (10**3000 + 1)) for x in f] for f in cert["internal_force"]]
    old = sys.get_int_max_str_digits()
    try:
        sys.set_int_max_str_digits(640)
        assert closure.verify(p, n, mu, scaled)
        assert sys.get_int_max_str_digits() == 640
    finally:
        sys.set_int_max_str_digits(old)


def test_concurrent_verify_leaves_the_int_limit_unchanged():
    # two threads used to leave the limit at 0 (unlimited) for the whole process
    limit = sys.get_int_max_str_digits()
    cases = [cert_of(name) for name in ("squeeze-plus-pusher", "tangent-plane", "plane-misses-cone")]
    errors = []

    def work():
        try:
            for _ in range(20):
                for p, n, mu, cert in cases:
                    assert closure.verify(p, n, mu, cert)
        except Exception as exc:  # pragma: no cover - reported below
            errors.append(exc)

    threads = [threading.Thread(target=work) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
    assert sys.get_int_max_str_digits() == limit


# -- item 5 and 11: one validation path; inf in a certificate ----------------------------------


def test_issue_reproducer_inexact_integer_grasp_raises_like_check():
    # 2^53 + 1 is not a float: check rejects the grasp; verify used to round it and
    # accept an EQUILIBRIUM certificate for the exactly NO_EQUILIBRIUM grasp
    p = [[0, 0], [2**53, 1], [0, 5]]
    n = [[2**53 + 1, 1], [-2**53, -1], [0, -1]]
    with pytest.raises(closure.InvalidGrasp) as from_check:
        closure.check(p, n, 0)
    rounded = [[float(x) for x in r] for r in n]
    cert = closure.check(p, rounded, 0).certificate
    with pytest.raises(closure.InvalidGrasp) as from_verify:
        closure.verify(p, n, 0, cert)
    assert str(from_verify.value) == str(from_check.value)


def test_inf_and_other_non_strings_in_a_certificate_are_false():
    p, n, mu, cert = cert_of("squeeze-plus-pusher")
    for x in (math.inf, -math.inf, math.nan, 1e308, 1, 0, True, None, Fraction(1, 2), Decimal("1"), b"1", [1]):
        bad = copy.deepcopy(cert)
        bad["internal_force"][0][0] = x
        assert closure.verify(p, n, mu, bad) is False, x
