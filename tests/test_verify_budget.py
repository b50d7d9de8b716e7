"""check's certificates fit verify's bounds and work budget with room to spare.

The bounds (closure.checker.format.BOUNDS) and the budget (closure.verify.work_budget)
were measured on what check writes; if check starts writing bigger evidence
(more radicands, longer numbers), this fails before a campaign finds a
certified verdict whose certificate verify rejects.
"""

import pytest

import closure
from closure.checker import arith
from closure.testing.generators import cases

#: check's certificates must need at most this share of the budget
SHARE = 0.6
HEAVY = ["near-marginal-3d", "marginal-3d", "collinear-3d", "tangent-plane-3d", "near-marginal-2d", "huge-3d",
         "tiny-3d"]


@pytest.fixture
def spend(monkeypatch):
    """The work of the last verify call, as a share of its budget."""
    seen = {}

    class Counting(arith.Arith):
        def __init__(self, budget):
            super().__init__(budget)
            seen["arith"] = self

    monkeypatch.setattr(arith, "Arith", Counting)
    return lambda: seen["arith"].work / seen["arith"].budget


@pytest.mark.parametrize("family", HEAVY)
def test_check_certificates_use_a_fraction_of_the_budget(family, spend):
    P, N, M = cases(family, seed=7, start=0, count=25)
    worst = 0.0
    for p, n, mu in zip(P, N, M):
        try:
            r = closure.check(p, n, mu)
        except closure.ExactnessLimit:
            continue
        assert closure.verify(p, n, mu, r.certificate)
        worst = max(worst, spend())
    assert worst < SHARE, worst


def _garbage(k, digits, inside, seed=1):
    """A 16-row EQUILIBRIUM / FORCE_CLOSURE certificate of independent big rationals for k
    contacts with normals +z, mu = 1/2: random rows (outside their cones), or (inside) rows
    within their cones whose sum is not zero."""
    import random
    from fractions import Fraction

    from closure.checker.format import FORMAT
    from closure.core.certificate import rational_str

    rng = random.Random(seed)

    def big():
        lo, hi = 10 ** (digits - 1), 10 ** digits
        return Fraction(rng.randrange(lo, hi), rng.randrange(lo, hi))

    rows = []
    for _ in range(k):
        f = [big(), big(), big()]
        if inside:
            f = [f[0] / 8, f[1] / 8, f[2] + 1]  # |f_t| < |f_z| / 2 (f_z > 1 > |f_t|)
        rows.append([rational_str(x) for x in f])
    w = [rational_str(big()) for _ in range(6)]
    pts = [[float(i), float(i * i % 7), float(i ** 3 % 5)] for i in range(k)]
    eq = {"format": FORMAT, "verdict": "EQUILIBRIUM", "dimension": 3, "internal_force": rows,
          "wrench": {"force": w[:3], "torque": w[3:]}}
    fc = {"format": FORMAT, "verdict": "FORCE_CLOSURE", "dimension": 3, "internal_force": rows}
    return pts, [[0.0, 0.0, 1.0]] * k, 0.5, (eq, fc)


@pytest.mark.parametrize("inside", [False, True])
def test_garbage_k_row_certificates_are_refused_early(inside, spend):
    # 16 rows of independent 6,000-digit rationals: the common denominator of all 48 is a
    # product of big integers whose gcds are quadratic (a 3.9 MB certificate of this kind took
    # 97 s of CPU within its budget). A row outside its cone is refused as it is read; rows
    # inside their cones whose balance fails are refused by the balance modulo a prime (what
    # remains is reading the rows: their canonical-form gcds).
    pts, nrm, mu, certs = _garbage(16, 6000, inside)
    for cert in certs:
        assert closure.verify(pts, nrm, mu, cert) is False
        assert spend() < 0.1, (cert["verdict"], spend())  # reading the rows: 0.055; 0.6 before
