"""Known answers: each case carries its reason (tests/cases_known.py)."""

import pytest
from cases_known import CASES

import closure


@pytest.mark.parametrize("name,points,normals,mu,expected,paper,reason", CASES, ids=[c[0] for c in CASES])
def test_known_verdict_and_certificate(name, points, normals, mu, expected, paper, reason):
    r = closure.check(points, normals, mu)
    assert r.verdict == expected, reason
    assert r.certified
    assert r.certificate["verdict"] == expected.name
    assert closure.verify(points, normals, mu, r.certificate)


@pytest.mark.parametrize("name,points,normals,mu,expected,paper,reason", CASES, ids=[c[0] for c in CASES])
def test_paper_literal_procedure(name, points, normals, mu, expected, paper, reason):
    r = closure.check(points, normals, mu, method="paper")
    assert r.verdict == (expected if paper is None else paper)
    assert not r.certified and r.certificate is None


def test_enough_cases_of_each_kind():
    dims = [len(c[1][0]) for c in CASES]
    assert dims.count(2) >= 12 and dims.count(3) >= 10
    assert {c[4] for c in CASES} == {closure.Verdict.FORCE_CLOSURE, closure.Verdict.EQUILIBRIUM,
                                       closure.Verdict.NO_EQUILIBRIUM}
