"""Forgery suite: certificates mutated field by field never prove a wrong verdict.

For random and degenerate grasps (the generator families, through
closure.testing.strategies) take check's certificate, mutate it (radicands, signs,
verdict, dimension, forces, wrench, sizes, types, extra keys, nesting) and
claim any verdict: `verify` may accept only the verdict check found, and
answers every input under 64 KB with bounded work (issue 11), counted in function
calls and arithmetic units (tests/verifier_work.py), never timed.
"""

import copy
import json
from fractions import Fraction

from forgeries import zero_root_fc_forgery, zero_root_forgery
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from verifier_work import counted

import closure
from closure.testing.strategies import grasps

VERDICTS = ["FORCE_CLOSURE", "EQUILIBRIUM", "NO_EQUILIBRIUM"]
FAMILIES = ["random-2d", "random-3d", "marginal-2d", "marginal-3d", "parallel-2d", "parallel-3d", "collinear-2d",
            "collinear-3d", "coincident-2d", "coincident-3d", "frictionless-2d", "frictionless-3d", "concurrent-2d",
            "edge-in-cone-2d", "tangent-plane-3d"]
RADICANDS = ["0", "-1", "-1/2", "1", "4", "9/4", "2", "8", "3", "1/3", "10" * 40]
NUMBERS = ["0", "1", "-1", "1/2", "-3/7", "1" + "0" * 60, "-0", "01", "1/1", "2/4", "1/0", "+1", "1e5", "1.0",
           " 1", "1 ", "0x1p+2000", "inf", "nan", "\u0661", "1/-2", "--1", ""]
ODD = [1, 0, -1, 1.5, float("inf"), float("nan"), True, None, Fraction(1, 3), b"1", {}, [], ["1"], [[["1"]]]]
LIMIT = 64 * 1024
#: the work any input under LIMIT may cost, counted (tests/verifier_work.py) rather than timed:
#: function calls and the arithmetic units `Arith` charges; the most measured in this suite is
#: about 9,000 calls and 11,000 units, a hundredth of these bounds (and of arith.WORK_MIN, the
#: smallest work budget, 3,000,000 units)
MAX_CALLS = 1_000_000
MAX_UNITS = 1_000_000


def negate(x):
    if isinstance(x, list):
        return [negate(y) for y in x]
    return x[1:] if x.startswith("-") else (x if x == "0" else "-" + x)


def scale(x, k):
    if isinstance(x, list):
        return [scale(y, k) for y in x]
    v = Fraction(x) * k
    return str(v)


def numbers(cert):
    """(container, key) of every number slot in cert."""
    out = []
    for f in cert.get("internal_force", []):
        out += [(f, j) for j in range(len(f))]
    w = cert.get("wrench")
    if w:
        out += [(w["force"], j) for j in range(len(w["force"]))]
        if isinstance(w["torque"], list):
            out += [(w["torque"], j) for j in range(len(w["torque"]))]
        else:
            out.append((w, "torque"))
    return out


def algebraic(x, R, where):
    """x as an algebraic number over R radicands, its rational part at bit mask `where`."""
    v = ["0"] * (1 << R)
    if isinstance(x, list):
        x = x[0]
    v[where % (1 << R)] = x
    return v


@st.composite
def mutated(draw, cert, dim):
    c = copy.deepcopy(cert)
    kind = draw(st.sampled_from([
        "verdict", "radicand", "radicand-wrap", "negate", "scale-row", "permute", "zero-row", "number", "odd-type",
        "dimension", "extra-key", "drop-key", "wrench", "size", "nesting", "format", "swap-fields"]))
    slots = numbers(c)
    if kind == "verdict":
        c["verdict"] = draw(st.sampled_from(VERDICTS + ["MAYBE", "force_closure", 1, None]))
    elif kind in ("radicand", "radicand-wrap"):
        R = draw(st.integers(1, 4))
        c["radicands"] = [draw(st.sampled_from(RADICANDS)) for _ in range(R)]
        for cont, key in slots:  # every number over the new radicands, the rational part at mask 0 or elsewhere
            if kind == "radicand-wrap" or draw(st.booleans()):
                cont[key] = algebraic(cont[key], R, draw(st.integers(0, 15)))
        if kind == "radicand-wrap":
            c["verdict"] = draw(st.sampled_from(VERDICTS))
    elif kind == "negate" and slots:
        for cont, key in draw(st.lists(st.sampled_from(slots), min_size=1, max_size=4)):
            cont[key] = negate(cont[key])
    elif kind == "scale-row" and "internal_force" in c:
        i = draw(st.integers(0, 2))
        k = draw(st.sampled_from([Fraction(-1), Fraction(2), Fraction(1, 3), Fraction(-5, 2), Fraction(10**20)]))
        c["internal_force"][i] = [scale(x, k) for x in c["internal_force"][i]]
    elif kind == "permute" and "internal_force" in c:
        c["internal_force"] = draw(st.permutations(c["internal_force"]))
    elif kind == "zero-row" and "internal_force" in c:
        c["internal_force"][draw(st.integers(0, 2))] = ["0"] * dim
    elif kind == "number" and slots:
        cont, key = draw(st.sampled_from(slots))
        cont[key] = draw(st.sampled_from(NUMBERS))
    elif kind == "odd-type" and slots:
        cont, key = draw(st.sampled_from(slots))
        cont[key] = draw(st.sampled_from(ODD))
    elif kind == "dimension":
        c["dimension"] = draw(st.sampled_from([5 - dim, True, float(dim), str(dim), None, -dim]))
    elif kind == "extra-key":
        where = draw(st.sampled_from(["top", "wrench"]))
        if where == "wrench" and "wrench" in c:
            c["wrench"]["moment"] = "0"
        else:
            c[draw(st.sampled_from(["note", "wrench", "internal_force", "radicands"]))] = c.get("wrench") or "x"
    elif kind == "drop-key":
        c.pop(draw(st.sampled_from(sorted(c))))
    elif kind == "wrench":
        w = {"force": ["1"] + ["0"] * (dim - 1), "torque": "0" if dim == 2 else ["0"] * 3}
        if draw(st.booleans()):
            w["torque"] = ["0"] * 3 if dim == 2 else "0"  # the other dimension's torque
        c["wrench"] = w
        c["verdict"] = draw(st.sampled_from(VERDICTS))
    elif kind == "size":
        target = draw(st.sampled_from(["rows", "row", "wrench", "radicands"]))
        if target == "rows" and "internal_force" in c:
            f = c["internal_force"]
            c["internal_force"] = f + [["0"] * dim] if draw(st.booleans()) else f[:2]
        elif target == "row" and "internal_force" in c:
            f0 = c["internal_force"][0]
            c["internal_force"][0] = f0 + ["0"] if draw(st.booleans()) else f0[:-1]
        elif target == "wrench" and "wrench" in c:
            c["wrench"]["force"] = c["wrench"]["force"] + ["0"]
        else:
            c["radicands"] = ["2"] * draw(st.sampled_from([17, 100]))
    elif kind == "nesting":
        deep = "0"
        for _ in range(draw(st.sampled_from([10, 1000, 50_000]))):
            deep = [deep]
        if slots:
            cont, key = slots[0]
            cont[key] = deep
        else:
            c["internal_force"] = deep
    elif kind == "format":
        c["format"] = draw(st.sampled_from(["closure-certificate/2", "closure-certificate/1 ", "", 1, None]))
    elif kind == "swap-fields":
        if "internal_force" in c and "wrench" in c:
            c["internal_force"], c["wrench"] = c["wrench"], c["internal_force"]
        c["verdict"] = draw(st.sampled_from(VERDICTS))
    return c


def size(cert):
    try:
        return len(json.dumps(cert))
    except (TypeError, ValueError, RecursionError):
        return 0  # not JSON at all (a Python caller's objects): small by construction here


def check_claim(p, n, mu, cert, truth):
    ok, calls, units = counted(lambda: closure.verify(p, n, mu, cert))
    assert ok in (True, False)
    if ok:
        assert cert["verdict"] == truth, ("forged", cert)
    if size(cert) < LIMIT:
        assert calls <= MAX_CALLS and units <= MAX_UNITS, (calls, units)


def certified(g):
    p, n, mu = g
    try:
        r = closure.check(p, n, mu)
    except closure.ExactnessLimit:
        assume(False)
    assert closure.verify(p, n, mu, r.certificate)
    return p, n, mu, r


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(g=st.sampled_from(FAMILIES).flatmap(grasps), data=st.data())
def test_mutated_certificates_never_prove_a_wrong_verdict(g, data):
    p, n, mu, r = certified(g)
    dim = len(p[0])
    for _ in range(4):
        forged = data.draw(mutated(r.certificate, dim))
        check_claim(p, n, mu, forged, r.verdict.name)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(g=st.sampled_from(FAMILIES).flatmap(grasps), claim=st.sampled_from(VERDICTS),
       radicand=st.sampled_from(["0", "-1", "1", "4"]))
def test_zero_root_forgeries_never_verify(g, claim, radicand):
    # sqrt(0) parts that satisfy every sign test a checker assuming sqrt(D) > 0 makes
    p, n, mu, r = certified(g)
    for forged in (zero_root_forgery(p, n, claim), zero_root_fc_forgery(p, n, list(mu), r.certificate)):
        if forged is None:
            continue
        forged["radicands"] = [radicand]
        check_claim(p, n, mu, forged, r.verdict.name)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(g=st.sampled_from(FAMILIES).flatmap(grasps), claim=st.sampled_from(VERDICTS))
def test_a_certificate_proves_only_its_own_verdict(g, claim):
    # check's own evidence relabelled: an FC force as an equilibrium, a wrench as the other
    # wrench verdict, and so on
    p, n, mu, r = certified(g)
    check_claim(p, n, mu, dict(r.certificate, verdict=claim), r.verdict.name)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(g=st.sampled_from(FAMILIES).flatmap(grasps), data=st.data())
def test_infinitesimal_perturbations_never_verify(g, data):
    # forces a + e1 b + e2 c with b, c internal (squeezes) and radicands whose roots a
    # checker could take for positive infinitesimals (0) or that have none (< 0): the
    # trick that forged FORCE_CLOSURE on 3-D equilibria
    from forgeries import _squeezes

    p, n, mu, r = certified(g)
    cert = r.certificate
    if "internal_force" not in cert or "radicands" in cert:
        return
    c = [[Fraction(float(x)) for x in row] for row in p]
    coeffs = st.lists(st.integers(-4, 4).map(Fraction), min_size=3, max_size=3)
    b, e = _squeezes(c, data.draw(coeffs)), _squeezes(c, data.draw(coeffs))
    forces = [[[str(Fraction(x)), str(y), str(z), "0"] for x, y, z in zip(fa, fb, fe)]
              for fa, fb, fe in zip(cert["internal_force"], b, e)]
    rads = data.draw(st.sampled_from([["0", "0"], ["0", "-1"], ["-1", "0"], ["0", "4"]]))
    forged = {"format": cert["format"], "verdict": "FORCE_CLOSURE", "dimension": cert["dimension"],
              "radicands": rads, "internal_force": forces}
    check_claim(p, n, mu, forged, r.verdict.name)
