"""Bad input: closure.InvalidGrasp naming the argument, the contact and the value."""

from decimal import Decimal
from fractions import Fraction

import numpy as np
import pytest

import closure

P2 = [[0.0, 0.0], [4.0, 0.0], [2.0, 2.0]]
N2 = [[1.0, 0.0], [-1.0, 0.0], [0.0, -1.0]]
NAN, INF = float("nan"), float("inf")


def with_(base, i, j, value):
    out = [list(r) for r in base]
    out[i][j] = value
    return out


BAD = [
    # (kind, points, normals, mu, text the message must contain)
    ("nan point", with_(P2, 1, 0, NAN), N2, 0.5, ["points[1]", "nan"]),
    ("inf point", with_(P2, 2, 1, -INF), N2, 0.5, ["points[2]", "inf"]),
    ("inf normal", P2, with_(N2, 0, 1, INF), 0.5, ["normals[0]", "inf"]),
    ("zero normal", P2, [[1.0, 0.0], [0.0, 0.0], [0.0, -1.0]], 0.5, ["normals[1]", "nonzero"]),
    ("negative mu", P2, N2, -0.5, ["mu", "-0.5", ">= 0"]),
    ("negative mu per contact", P2, N2, [0.5, 0.5, -1.0], ["mu[2]", "-1.0"]),
    ("nan mu", P2, N2, [0.5, NAN, 0.5], ["mu[1]", "nan"]),
    ("inf mu", P2, N2, INF, ["mu", "inf"]),
    ("one contact", P2[:1], N2[:1], 0.5, ["points", "shape (1, 2)", "2 <= k <= 16"]),
    ("seventeen contacts", [[0.0, 0.0]] * 17, [[1.0, 0.0]] * 17, 0.5, ["points", "shape (17, 2)", "2 <= k <= 16"]),
    ("four coordinates", [[0.0] * 4] * 3, [[1.0] * 4] * 3, 0.5, ["points", "(3, 4)"]),
    ("one coordinate", [[0.0]] * 3, [[1.0]] * 3, 0.5, ["points", "(3, 1)"]),
    ("ragged", [[0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0]], N2, 0.5, ["points", "ragged", "row 1"]),
    ("string coordinate", with_(P2, 0, 1, "1.0"), N2, 0.5, ["points[0][1]", "'1.0'"]),
    ("boolean coordinate", P2, with_(N2, 2, 0, True), 0.5, ["normals[2][0]", "boolean"]),
    ("boolean array", np.ones((3, 2), dtype=bool), N2, 0.5, ["points", "boolean"]),
    ("boolean mu", P2, N2, False, ["mu", "boolean"]),
    ("shape mismatch", P2, [[1.0, 0.0, 0.0]] * 3, 0.5, ["normals", "(3, 3)", "(3, 2)"]),
    ("mu wrong length", P2, N2, [0.5, 0.5], ["mu", "2 entries"]),
    ("None points", None, N2, 0.5, ["points", "None"]),
    ("scalar normals", P2, 1.0, 0.5, ["normals", "scalar"]),
    ("string mu", P2, N2, "0.5", ["mu", "'0.5'"]),
    ("complex coordinate", with_(P2, 1, 1, 1j), N2, 0.5, ["points[1][1]", "complex"]),
    ("inexact integer", with_(P2, 0, 0, 2**53 + 1), N2, 0.5, ["points[0][0]", "9007199254740993"]),
    ("fraction", with_(P2, 0, 0, Fraction(1, 3)), N2, 0.5, ["points[0][0]", "Fraction"]),
    ("decimal mu", P2, N2, Decimal("0.1"), ["mu", "Decimal"]),
    ("dict points", {"a": 1}, N2, 0.5, ["points"]),
    ("nested too deep", [[[0.0, 0.0]]] * 3, N2, 0.5, ["points[0][0]"]),
    ("object array with None", np.array([[0.0, None], [1.0, 0.0], [0.0, 1.0]], dtype=object), N2, 0.5,
     ["points[0][1]", "None"]),
    ("complex array", np.zeros((3, 2), dtype=complex), N2, 0.5, ["points", "complex"]),
]


@pytest.mark.parametrize("kind,points,normals,mu,needles", BAD, ids=[b[0] for b in BAD])
def test_bad_input_is_named(kind, points, normals, mu, needles):
    with pytest.raises(closure.InvalidGrasp) as info:
        closure.check(points, normals, mu)
    msg = str(info.value)
    for needle in needles:
        assert needle in msg, (kind, msg)
    assert isinstance(info.value, ValueError)


def test_at_least_fifteen_kinds():
    assert len(BAD) >= 15


def test_unknown_method_is_named():
    with pytest.raises(closure.InvalidArgument, match="method is 'fast'"):
        closure.check(P2, N2, 0.5, method="fast")


def test_method_is_keyword_only():
    with pytest.raises(TypeError):
        closure.check(P2, N2, 0.5, "paper")


@pytest.mark.parametrize("points,normals,mu", [
    (np.array(P2), np.array(N2), np.float64(0.5)),
    (tuple(map(tuple, P2)), N2, [0.5, 0.5, 0.5]),
    (np.array(P2, dtype=np.float32), np.array(N2, dtype=np.int64), np.array([0.5, 0.5, 0.5])),
    ([[0, 0], [4, 0], [2, 2]], [[1, 0], [-1, 0], [0, -1]], 0),
    (P2, [[3.0, 0.0], [-0.001, 0.0], [0.0, -1e300]], 0.5),  # any nonzero length
])
def test_accepted_input_forms(points, normals, mu):
    r = closure.check(points, normals, mu)
    assert r.certified and closure.verify(points, normals, mu, r.certificate)


def test_negative_zero_mu_is_zero():
    assert closure.check(P2, N2, -0.0).verdict == closure.check(P2, N2, 0.0).verdict


# -- one validation path (issue 11, items 5 and 11) ------------------------------------------

CERT2 = closure.check(P2, N2, 0.5).certificate


@pytest.mark.parametrize("kind,points,normals,mu,needles", BAD, ids=[b[0] for b in BAD])
def test_verify_rejects_what_check_rejects(kind, points, normals, mu, needles):
    # verify validates the grasp exactly as check does (closure.contact.as_grasp), and
    # raises the same InvalidGrasp: it used to round 2^53 + 1, strings, Fractions, ...
    with pytest.raises(closure.InvalidGrasp) as from_check:
        closure.check(points, normals, mu)
    with pytest.raises(closure.InvalidGrasp) as from_verify:
        closure.verify(points, normals, mu, CERT2)
    assert str(from_verify.value) == str(from_check.value)


@pytest.mark.parametrize("mu", [np.array([0.5]), [0.5], np.array([[0.5, 0.5, 0.5]])])
def test_mu_of_the_wrong_shape(mu):
    for fn in (lambda: closure.check(P2, N2, mu), lambda: closure.verify(P2, N2, mu, CERT2)):
        with pytest.raises(closure.InvalidGrasp, match="mu"):
            fn()


def test_longdouble_is_not_rounded_silently():
    third = np.longdouble(1) / np.longdouble(3)
    if float(third) == third:
        pytest.skip("longdouble is float64 on this platform")
    pts = np.array(P2, dtype=np.longdouble)
    pts[2, 0] = third
    for fn in (lambda: closure.check(pts, N2, 0.5), lambda: closure.verify(pts, N2, 0.5, CERT2),
               lambda: closure.check(P2, N2, third), lambda: closure.check(with_(P2, 0, 0, third), N2, 0.5)):
        with pytest.raises(closure.InvalidGrasp, match="exactly"):
            fn()
    # a longdouble that a float holds is fine
    assert closure.check(np.array(P2, dtype=np.longdouble), N2, np.longdouble(0.5)).certified


def test_grasp_constructor_validates():
    # closure.Grasp(...) used to skip validation: mu = -0.5 gave a "certified" FORCE_CLOSURE
    with pytest.raises(closure.InvalidGrasp, match="mu"):
        closure.Grasp(P2, N2, -0.5)
    with pytest.raises(closure.InvalidGrasp, match="normals\\[1\\]"):
        closure.Grasp(P2, [[1.0, 0.0], [0.0, 0.0], [0.0, -1.0]], 0.5)
    g = closure.Grasp(P2, N2, 0.5)
    assert g.points.dtype == np.float64 and not g.points.flags.writeable and g.mu.shape == (3,)


def test_check_takes_a_grasp_alone():
    # check(grasp) with normals and mu omitted; giving them beside a Grasp is an error, not
    # silently ignored
    g = closure.Grasp(P2, N2, 0.5)
    r = closure.check(g)
    assert r.verdict == closure.check(P2, N2, 0.5).verdict
    assert closure.verify(g, certificate=r.certificate)
    with pytest.raises(closure.InvalidGrasp, match="Grasp"):
        closure.check(g, N2, 0.0)
    with pytest.raises(closure.InvalidGrasp, match="Grasp"):
        closure.check(g, None, 0.0)
    with pytest.raises(closure.InvalidGrasp, match="Grasp"):
        closure.verify(g, N2, 0.5, r.certificate)
    with pytest.raises(closure.InvalidGrasp, match="normals is missing"):
        closure.check(P2)
    with pytest.raises(TypeError, match="certificate"):
        closure.verify(P2, N2, 0.5)
