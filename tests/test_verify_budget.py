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
