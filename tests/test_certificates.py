"""closure.verify: accepts the certificates closure makes, rejects tampered ones."""

import copy
import math
from fractions import Fraction

import pytest
from cases_known import CASES

import closure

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
    flipped["internal_force"] = [[("-" + x if not x.startswith("-") else x[1:]) for x in f]
                                 for f in cert["internal_force"]]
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
              "radicands": ["2"],
              "internal_force": [["0", ["0", "-1"], ["0", "1"]], ["0"] * 3, ["0", ["0", "1"], ["0", "-1"]]],
              "wrench": r.certificate["wrench"]}
    assert closure.verify(p, n, 1.0, forged)
    forged["radicands"] = ["3"]  # same shape, still on the boundary: scaling does not matter
    assert closure.verify(p, n, 1.0, forged)
    forged["internal_force"][0][1] = ["1", "-1"]  # 1 - sqrt(3) != -sqrt(3): leaves the cone boundary
    assert not closure.verify(p, n, 1.0, forged)


def test_equal_radicands_share_one_root():
    # sqrt(q^2 D) is q sqrt(D) on the generator already there, so the signs of sums over
    # equal cones need no products of independent roots
    from closure.exact.surd import Field, exact_sign

    f = Field()
    r2 = f.root(Fraction(2))
    r8 = f.root(Fraction(8))
    r18 = f.root(Fraction(9, 2))  # 3 / sqrt(2) = (3/2) sqrt(2)
    assert len(f.radicands) == 1 and exact_sign(r8 - 2 * r2) == 0 and exact_sign(r18 * 2 - 3 * r2) == 0
    assert exact_sign(r8 - r2 * Fraction(2) - Fraction(1, 10**30)) == -1
    f.root(Fraction(3))
    assert len(f.radicands) == 2


def test_parallel_normals_on_a_box():
    # a grasp of the paper's cube (side 3, 10 degrees) with an exactly zero sign: two fingers on
    # the face x = 1.5, the third on x = -1.5 where its cone reaches between them (the class
    # "2 + 1 on opposite faces", force closure). The three planar cones are equal (parallel
    # normals, one mu), so their radicands are equal and share one root
    mu = math.tan(math.radians(10))
    p = [[1.5, 0.8495389274249003, 0.1594724265288141], [1.5, 1.2996639563256687, 1.3302599420476136],
         [-1.5, 1.4646812372564275, 0.6573506746785922]]
    n = [[-1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]]
    r = closure.check(p, n, mu)
    assert r.verdict == closure.Verdict.FORCE_CLOSURE and closure.verify(p, n, mu, r.certificate)
    codes, decided = closure.check_batch([p], [n], mu, return_filter=True)
    # a sign is exactly zero, which floats cannot certify; the kernel's probe point (the sum of
    # the candidates that may pass) is strictly inside every row, which certifies force closure
    assert codes[0] == r.verdict and decided[0]


def test_binary_filter_of_surd_signs_never_contradicts_the_exact_sign():
    # the filter in front of the exact recursion: a sign where it is sure, None where not
    # (exact zeros, and values closer to zero than its 200 bits resolve)
    import random

    from closure.exact.surd import Field, Surd, _float_sign, _sign

    f = Field()
    f.radicands = [Fraction(2), Fraction(3), Fraction(8)]  # sqrt(8) = 2 sqrt(2): independent generators
    assert _float_sign({4: Fraction(1), 1: Fraction(-2)}, f.radicands) is None  # sqrt(8) - 2 sqrt(2) = 0
    assert Surd(f, {4: Fraction(1), 1: Fraction(-2)}).sign() == 0
    # continued-fraction convergents of sqrt(2): p/q - sqrt(2) is about 1/q^2, of alternating sign
    p, q = 1, 1
    decided = 0
    for _ in range(120):
        p, q = p + 2 * q, p + q
        c = {0: Fraction(p, q), 1: Fraction(-1)}
        s = _float_sign(c, f.radicands)
        assert s in (None, _sign(c, f.radicands))
        decided += s is not None
    assert 0 < decided < 120  # the filter settles the coarse ones and hands the fine ones on
    rng = random.Random(3)
    for _ in range(300):
        c = {m: Fraction(rng.randint(-50, 50), rng.randint(1, 9)) for m in range(8) if rng.random() < 0.6}
        c = {m: v for m, v in c.items() if v}
        if len(c) > 1:
            s = _float_sign(c, f.radicands)
            assert s in (None, _sign(c, f.radicands))


def test_each_precision_of_the_surd_ladder_is_right_where_it_speaks():
    # LADDER: the binary filter at 200, 2,400 and 9,600 bits before the exact recursion. Values
    # p - q sqrt(2) from the solutions of p^2 - 2 q^2 = +-1 are +-1 / (p + q sqrt 2): terms of size
    # 2^k cancelling to 2^-k, so a sign needs about 2k bits (the bench's near-degenerate rows are
    # such: O(1) terms cancelling to 2^-1074-scale ones). Every step returns the exact sign or
    # None, each step decides what the one below it left, and an exact zero stays None.
    import random

    from closure.exact.surd import LADDER, Field, _float_sign, _sign

    f = Field()
    f.radicands = [Fraction(2)]
    rng = random.Random(11)
    first_steps = set()
    p, q = 1, 1
    for _ in range(4200):  # p about (1 + sqrt 2)^n: n up to 4,200 is about 2^5300
        p, q = p + 2 * q, p + q
        if rng.random() > 0.03:
            continue
        scale = Fraction(1, 2 ** rng.randint(0, 1074)) * rng.choice((1, 3, 5))
        c = {0: p * scale, 1: -q * scale}
        exact = _sign(c, f.radicands)
        first = None
        for bits in LADDER:
            s = _float_sign(c, f.radicands, bits)
            assert s in (None, exact)
            if s is not None and first is None:
                first = bits
        first_steps.add(first)
    assert first_steps == {*LADDER, None}  # every step is the first to decide some, and some go exact
    f.radicands = [Fraction(12), Fraction(3)]  # sqrt(12) - 2 sqrt(3) = 0 at every precision
    for bits in LADDER:
        assert _float_sign({1: Fraction(1), 2: Fraction(-2)}, f.radicands, bits) is None


def test_only_the_radicands_the_evidence_uses_are_written():
    # the exact point test in planes through a collinear grasp's line took 18 square roots
    # on the way; all were written, so each number had 2^18 coefficients (11.8 MB), beyond
    # the format's bounds: verify refused check's own certificate. The evidence uses two.
    p = [[4.0, -1.75, 0.5], [3.0, -0.75, -2.5], [1.25, 1.0, -7.75]]
    n = [[-1.0, 2.0, 2.0], [3.0, -3.0, 1.0], [0.0, -3.0, 1.0]]
    r = closure.check(p, n, 2.0)
    assert r.verdict == closure.Verdict.EQUILIBRIUM
    assert len(r.certificate.get("radicands", [])) <= 3
    assert closure.verify(p, n, 2.0, r.certificate)


def test_surd_approximation_by_shift_equals_the_division():
    # `_approx` shifts where the denominator is a power of two (coefficients built from floats):
    # the same floor as the long division it replaces, for every size and sign
    import random

    from closure.exact.surd import _approx

    rng = random.Random(7)
    for _ in range(3000):
        p = rng.choice((-1, 1)) * rng.randint(1, 2 ** rng.randint(1, 3000))
        q, bits = 1 << rng.randint(0, 3000), rng.choice((200, 2400, 9600))
        s = bits + q.bit_length() - abs(p).bit_length() + 1
        m = (abs(p) << s) // q if s >= 0 else abs(p) // (q << -s)
        assert _approx(p, q, bits) == ((m if p > 0 else -m), -s)
    assert _approx(0, 8, 200) == (0, 0)
