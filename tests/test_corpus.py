"""Every case in reports/cases/ replays with the verdicts it recorded."""

from pathlib import Path

import pytest

import closure
from closure.testing.case import inputs, load_case, replay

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
    for path in (CASES[0], CASES[-1]):  # a campaign case (method "check") and a hand-made one ("exact")
        case = load_case(path)
        m = "exact" if "exact" in case["results"] else "check"
        was = case["results"][m]["verdict"]
        case["results"][m]["verdict"] = "NO_EQUILIBRIUM" if was != "NO_EQUILIBRIUM" else "EQUILIBRIUM"
        assert m in replay(case)


def test_campaign_cases_replay_their_finding():
    # each campaign case records the method that disagreed, with its wrong verdict
    found = 0
    for path in CASES:
        case = load_case(path)
        sig = case.get("signature")
        if not sig:
            continue
        method = sig.split(":")[0]
        assert case["results"][method]["verdict"] != case["truth"] or method in ("graspit", "dexnet")
        found += 1
    assert found >= 10
