"""The cause classifier (closure/testing/causes.py): the exact hull relation, and one constructed
case per cause."""

from pathlib import Path

import numpy as np
import pytest
from test_peers_conventions import COINCIDENT, RING, TANGENT

import closure
from closure.testing import generators as G
from closure.testing import harness as H
from closure.testing.case import inputs, load_case, replay
from closure.testing.causes import CAUSES, classify, exact_rank, hull_relation, shrink_cause

FRICTIONLESS_ONE = (*RING, [0.5, 0.5, 0.0])


def test_hull_relation_is_exact():
    assert hull_relation([[1, 0], [-1, 0], [0, 1], [0, -1]]) == "inside"
    assert hull_relation([[1, 0], [-1, 0], [0, 1]]) == "boundary"
    assert hull_relation([[1, 0], [-1, 0]]) == "boundary"  # flat: never inside
    assert hull_relation([[1, 0], [0, 1]]) == "outside"
    # one ulp decides: the origin exactly on a facet, and just inside it
    e = 2.0 ** -52
    assert hull_relation([[1, 1], [1, -1], [-1, 0]]) == "inside"
    assert hull_relation([[0, 1], [0, -1], [1, 0]]) == "boundary"
    assert hull_relation([[-e, 1], [-e, -1], [1, 0]]) == "inside"
    assert hull_relation([[e, 1], [e, -1], [1, 0]]) == "outside"
    assert hull_relation([[np.inf, 0], [-1, 0]]) is None
    assert exact_rank([[1, 2, 3], [2, 4, 6], [1, 0, 0]]) == 2


def cause(name, case):
    P, N, M = (np.asarray(a, dtype=float) for a in case)
    true = closure.check(P, N, M).verdict.name
    v = H.run_method(name, P, N, M)[0]
    return classify(name, P, N, M, v, true), true, v


@pytest.mark.parametrize("name,case,want,how", [
    ("frogger-ferrari-canny", FRICTIONLESS_ONE, "crash", None),          # assert mu > 0
    ("graspnet-soft", G.case("random-3d", 0, 0), "soft-finger", None),   # +-tau n_i
    ("dexnet-qp", COINCIDENT, "rank", None),                             # coincident contacts
    ("frogger-min-weight", COINCIDENT, "rank", None),
    ("dexnet-qp", G.case("tiny-3d", 0, 1), "scale", None),               # 1e-150 across
    ("dexnet-qp", TANGENT, "rounding", None),                            # float pyramid exactly FC
    ("dexnet-qp", FRICTIONLESS_ONE, "rounding", None),  # cos 120 deg rounded
    ("dexnet-qp", G.case("marginal-3d", 0, 7), "equilibrium", "threshold"),  # hull touches the origin
    ("dexnet-qp", G.case("near-marginal-3d", 0, 3), "tolerance", "threshold"),
    ("graspit-qhull", G.case("near-marginal-3d", 0, 39), "equilibrium", "joggle"),
    ("graspit", G.case("near-marginal-3d", 0, 0), "pyramid", None),      # its pyramid misses FC
    ("graspit-qhull", G.case("near-marginal-3d", 0, 0), "rule", "positive-offset"),
])
def test_one_case_per_cause(name, case, want, how):
    got, true, v = cause(name, case)
    assert got is not None and got["cause"] == want, (got, true, v)
    if how is not None:
        assert got["how"] == how


def test_joggle_is_established_by_the_seeds():
    """near-marginal-3d #39: graspit-qhull's default seed (1) says force closure, seed 17 does not:
    the answer depends on qhull's joggle, so the cause's ``how`` is ``joggle``."""
    from oracles.conventions import graspit

    P, N, M = G.case("near-marginal-3d", 0, 39)
    assert graspit.check(P, N, M).verdict.name == "FORCE_CLOSURE"
    assert graspit.check(P, N, M, seed=17).verdict.name == "NO_EQUILIBRIUM"


def test_agreement_unknown_and_unexplained():
    assert classify("graspit-qhull", *RING, 0.5, "FORCE_CLOSURE", "FORCE_CLOSURE") is None
    assert classify("dexnet-antipodal", *RING, 0.5, "UNKNOWN", "FORCE_CLOSURE") is None
    assert classify("graspit", *RING, 0.5, "NO_EQUILIBRIUM", "INVALID") is None
    # a test without a hull (the antipodal rule) has no exact wrench set to blame
    got = classify("dexnet-antipodal", *RING, 0.5, "NO_EQUILIBRIUM", "FORCE_CLOSURE")
    assert got["cause"] == "unexplained" and set(CAUSES) >= {got["cause"]}


def test_harness_hook_only_for_peers():
    P, N, M = G.case("marginal-3d", 0, 7)
    assert H.peer_cause("dexnet-qp", P, N, M, "FORCE_CLOSURE", "EQUILIBRIUM")["cause"] == "equilibrium"
    assert H.peer_cause("hull-inner", P, N, M, "NO_EQUILIBRIUM", "EQUILIBRIUM") is None


def test_shrinking_keeps_the_cause():
    P, N, M = G.case("tiny-3d", 0, 1)
    Ps, Ns, Ms = shrink_cause("dexnet-qp", P, N, M, "NO_EQUILIBRIUM", "FORCE_CLOSURE", "scale", budget=6)
    got = classify("dexnet-qp", Ps, Ns, Ms, H.run_method("dexnet-qp", Ps, Ns, Ms)[0],
                   closure.check(Ps, Ns, Ms).verdict.name)
    assert got["cause"] == "scale"


PEER_CASES = sorted((Path(__file__).resolve().parent.parent / "reports" / "cases" / "peers").glob("*.json"))


@pytest.mark.parametrize("path", PEER_CASES, ids=[p.stem for p in PEER_CASES])
def test_report_case_files_replay_with_their_cause(path):
    """reports/cases/peers/: each shrunk case replays, and each peer it records still has the cause
    its note names (reports/make_peers.py)."""
    case = load_case(path)
    assert replay(case) == {}
    P, N, M = inputs(case)
    true = closure.check(P, N, M).verdict.name
    for part in case["note"].removeprefix("peer causes: ").split("; "):
        name, _, rest = part.partition(": ")
        got = classify(name, P, N, M, case["results"][name]["verdict"], true)
        assert got is not None, (name, rest)
        key = got["cause"] + (f" ({got['how']})" if got["how"] else "")  # the cause and its bracket
        assert rest.startswith(key + " ("), (name, rest, got)


def _make_peers():
    import importlib.util

    root = Path(__file__).resolve().parent.parent
    spec = importlib.util.spec_from_file_location("make_peers", root / "reports" / "make_peers.py")
    mp = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mp)
    return mp


def test_make_peers_pipeline_runs(tmp_path, monkeypatch):
    """reports/make_peers.py's whole pipeline (every family it names, every peer, causes, case
    files, figure, markdown) on one grasp per family, writing under a temporary directory."""
    mp = _make_peers()
    monkeypatch.setattr(mp, "CASES_DIR", tmp_path / "cases")
    monkeypatch.setattr(mp, "FIG", tmp_path / "peers.png")
    monkeypatch.setattr(mp, "BATCH", 16)
    out = mp.run(1, 0, 0)
    out["wall_seconds"] = 0.0
    out["figure"] = mp.figure(out)
    md = mp.markdown(out, "python reports/make_peers.py --n 1")
    assert set(out["families"]) == {f for fams in mp.GROUPS.values() for f in fams}
    assert "two contacts (3-D)" in md and (tmp_path / "peers.png").exists()
    for fam in mp.TWO_CONTACTS:  # the two-contact path of the antipodal tests answers
        assert sum(out["families"][fam]["answers"]["dexnet-antipodal"].values()) >= 1


def test_report_is_written_from_its_json():
    """reports/peers.md is reports/make_peers.py's markdown of reports/peers.json."""
    import importlib.util
    import json

    root = Path(__file__).resolve().parent.parent
    spec = importlib.util.spec_from_file_location("make_peers", root / "reports" / "make_peers.py")
    mp = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mp)
    out = json.loads((root / "reports" / "peers.json").read_text())
    md = (root / "reports" / "peers.md").read_text()
    command = md.split("Command: `", 1)[1].split("`", 1)[0]
    assert mp.markdown(out, command) == md
    assert set(out["peers"]) == set(mp.PEERS) and out["cases"]
    for per in out["cases"].values():  # every cause's case file is committed
        for cid in per.values():
            assert (root / "reports" / "cases" / "peers" / f"{cid}.json").exists()


def test_rank_cause_from_the_peers_own_flat_wrenches():
    """RING without friction: three contacts on a circle (not collinear) pushing to its centre.
    Equal weights cancel the forces and the torques are zero, so dexnet-qp calls it force closure;
    its wrenches are three distinct rows (8 equal edges each): rank 3 < 6, flat. The cause is
    the missing rank check, established from those wrenches' exact rank, not from the contacts."""
    from closure.testing.causes import peer_wrenches

    P, N, M = RING[0], RING[1], [0.0, 0.0, 0.0]
    assert closure.check(P, N, M).verdict.name == "EQUILIBRIUM"
    assert exact_rank(peer_wrenches("dexnet-qp", P, N, M)) == 3
    got, true, v = cause("dexnet-qp", (P, N, M))
    assert v == "FORCE_CLOSURE" and got == {"cause": "rank", "how": None, "detail": "flat wrench set"}
