"""The friction cone's one membership test (closure.core.cone) on every number type it serves.

`in_cone` / `in_dual` take exact signs (Fraction, Surd); the numpy batch
kernel takes the signs of the same `cone_form` on float arrays with error
bounds (`closure.batch.driver.F`). Where the kernel is certain, its signs
must be the exact ones.
"""

from fractions import Fraction

import numpy as np

import closure
from closure.batch.driver import F, _in_cone
from closure.core.cone import ConeKind, cone_form, dual_form, in_cone, in_dual
from closure.exact.surd import Field, exact_sign


def _samples(rng, k):
    f = rng.integers(-8, 9, size=(k, 3)).astype(float) / 4
    n = rng.integers(-8, 9, size=(k, 3)).astype(float) / 2
    mu = rng.integers(0, 9, size=k).astype(float) / 4
    n[~np.any(n, axis=1), 2] = 1.0
    # boundary rows: f = (3, 4, 5) on the cone of n = z, mu = 1 (q = 50 - 2 * 25 = 0), and f = n
    f[:4], n[:4], mu[:4] = [3, 4, 5], [0, 0, 1], 1.0
    f[4:8], n[4:8], mu[4:8] = [0, 0, 2], [0, 0, 1], 0.0
    f[8:12] = 0.0
    return f, n, mu


def _exact(f, n, mu):
    return [Fraction(x) for x in f], [Fraction(x) for x in n], Fraction(mu)


def test_array_kernel_agrees_with_the_exact_test():
    rng = np.random.default_rng(5)
    f, n, mu = _samples(rng, 400)

    def cols(a):
        return [F(a[:, t]) for t in range(3)]

    s1, s2, (c1, c2) = _in_cone(cols(f), cols(n), F(np.ones(len(mu))) + F(mu) * F(mu))
    for k in range(len(mu)):
        fx, nx, mx = _exact(f[k], n[k], mu[k])
        lin, quad = cone_form(fx, nx, 1 + mx * mx)
        if c1[k]:
            assert s1[k] == exact_sign(lin), k
        if c2[k]:
            assert s2[k] == exact_sign(quad), k
        # the predicate is the sign rule on the same two numbers
        assert in_cone(fx, nx, mx) == (lin >= 0 and quad <= 0)
        assert in_cone(fx, nx, mx, strict=True) == (lin > 0 and quad < 0)
    assert c1.sum() > 300 and c2.sum() > 300  # the kernel is certain on most rows


def test_boundary_and_interior():
    z, one = [0, 0, 1], Fraction(1)
    assert in_cone([3, 4, 5], z, one) and not in_cone([3, 4, 5], z, one, strict=True)
    assert in_cone([1, 1, 5], z, one, strict=True)
    assert not in_cone([3, 4, -5], z, one)  # in the double cone, on the wrong side
    assert in_cone([0, 0, 1], z, Fraction(0)) and not in_cone([0, 0, 1], z, Fraction(0), strict=True)
    # the dual cone of half-angle atan(mu) has half-angle atan(1/mu): (1, 0, 1) is on the boundary at mu = 1
    assert in_dual([1, 0, 1], z, one) and not in_dual([1, 0, 1], z, one, strict=True)
    assert in_dual([1, 0, 3], z, Fraction(2), strict=True) and not in_dual([1, 0, 1], z, Fraction(2))
    assert dual_form([1, 0, 1], z, one)[1] == 0


def test_surd_forces():
    field = Field()
    r = field.root(Fraction(2))
    f = [r, 0, 1]  # |f|^2 = 3, f.n = 1: inside iff 1 + mu^2 > 3
    z = [0, 0, 1]
    assert not in_cone(f, z, Fraction(1))
    assert in_cone(f, z, Fraction(2), strict=True)
    assert in_cone(f, z, field.root(Fraction(2)), strict=False)  # mu = sqrt 2: the boundary
    assert not in_cone(f, z, field.root(Fraction(2)), strict=True)


def test_details_name_the_kinds():
    r = closure.check([[1, 0], [-1, 0], [0, 1]], [[-1, 0], [1, 0], [0, -1]], [0.5, 0.5, 0.0])
    assert r.details["cones"] == ["wedge", "wedge", "ray"]
    assert all(type(k) is str for k in r.details["cones"])
    assert {k.value for k in ConeKind} == {"wedge", "ray", "zero", "line"}
