"""Every case in reports/cases/ replays with the verdicts it recorded."""

from pathlib import Path

import pytest

import closure
from closure.case import inputs, load_case, replay

CASES = sorted((Path(__file__).resolve().parent.parent / "reports" / "cases").glob("*.json"))


def test_corpus_is_not_empty():
    assert len(CASES) >= 5


@pytest.mark.parametrize("path", CASES, ids=[p.stem for p in CASES])
def test_case_replays(path):
    case = load_case(path)
    assert replay(case) == {}
    p, n, mu = inputs(case)
    r = closure.check(p, n, mu)
    assert closure.verify(p, n, mu, r.certificate)


def test_replay_detects_a_changed_verdict(tmp_path):
    case = load_case(CASES[0])
    case["results"]["exact"]["verdict"] = "NO_EQUILIBRIUM" if case["results"]["exact"]["verdict"] != "NO_EQUILIBRIUM" else "EQUILIBRIUM"
    assert "exact" in replay(case)
