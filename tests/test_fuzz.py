"""The differential-testing harness: generators, classification, shrinking, resume, replay, dask."""

import json
import os

import numpy as np
import pytest
from hypothesis import given, settings

import closure
from closure.cli import main
from closure.testing import fuzz as F
from closure.testing import generators as G
from closure.testing import harness as H
from closure.testing.case import load_case, replay
from closure.testing.fuzz.files import LOG
from closure.testing.fuzz.log import read_log
from closure.testing.fuzz.shrinking import complexity
from closure.testing.strategies import grasps

FAST = ["check", "paper", "plain-float", "batch-numpy"]


def _strip(summary):
    """A summary without what legitimately varies between runs (timings, plot files)."""
    s = json.loads(json.dumps(summary))
    s.pop("speed", None)
    s.pop("plots", None)
    return s


def test_generators_deterministic_and_valid():
    for fam in G.FAMILIES:
        a = G.case(fam, 3, 17)
        b = G.case(fam, 3, 17)
        for x, y in zip(a, b):
            assert np.array_equal(x, y), fam
        P, N, M = a
        k = G.FAMILIES[fam].contacts
        assert P.shape == (k, G.FAMILIES[fam].dim) and M.shape == (k,)
        closure.contact.as_grasp(P, N, M)  # valid input: finite, nonzero normals, mu >= 0
    assert not np.array_equal(G.case("random-3d", 0, 0)[0], G.case("random-3d", 0, 1)[0])
    with pytest.raises(closure.InvalidArgument, match="family is 'nope'"):
        G.case("nope", 0, 0)


def test_degenerate_families_are_exactly_degenerate():
    for i in range(20):
        # marginal-2d: the squeeze between contacts 0 and 1 lies exactly on a cone boundary
        P, N, M = G.case("marginal-2d", 0, i)
        d = P[1] - P[0]
        n = N[0]
        assert (d @ n) ** 2 * (1 + M[0] ** 2) == (d @ d) * (n @ n)
        # concurrent-2d: a boundary line of each cone passes through one point
        P, N, M = G.case("concurrent-2d", 0, i)
        assert M[0] == 0.5
        # tangent-plane-3d: contact plane tangent to cone 0
        P, N, M = G.case("tangent-plane-3d", 0, i)
        nu = np.cross(P[1] - P[0], P[2] - P[0])
        n = N[0]
        assert (n @ nu) ** 2 * (1 + M[0] ** 2) == M[0] ** 2 * (n @ n) * (nu @ nu)


@settings(max_examples=30, deadline=None)
@given(grasps(dim=2))
def test_strategies_give_valid_planar_grasps(g):
    P, N, M = g
    r = closure.check(P, N, M)
    assert closure.verify(P, N, M, r.certificate)


def test_relations():
    assert H.relation("socp", "UNKNOWN", "FORCE_CLOSURE", 3) == "unknown"
    assert H.relation("hull-inner", "EQUILIBRIUM", "FORCE_CLOSURE", 3) == "expected"
    assert H.relation("hull-inner", "FORCE_CLOSURE", "EQUILIBRIUM", 3) == "real"
    assert H.relation("hull-inner", "EQUILIBRIUM", "FORCE_CLOSURE", 2) == "real"  # 2-D cones are exact
    assert H.relation("hull-outer", "FORCE_CLOSURE", "EQUILIBRIUM", 3) == "expected"
    assert H.relation("graspit", "NO_EQUILIBRIUM", "EQUILIBRIUM", 3) == "agree"  # binary: FC or not
    assert H.relation("graspit", "FORCE_CLOSURE", "EQUILIBRIUM", 3) == "real"  # a marginal grasp called FC
    assert H.relation("dexnet", "NO_EQUILIBRIUM", "FORCE_CLOSURE", 3) == "expected"  # inscribed pyramids
    assert H.relation("dexnet", "NO_EQUILIBRIUM", "FORCE_CLOSURE", 2) == "real"
    assert H.relation("paper", "ERROR", "EQUILIBRIUM", 3) == "real"
    assert H.relation("paper", "EQUILIBRIUM", H.LIMIT, 3) is None


def test_plugin_answers_and_crashes_are_recorded():
    P, N, M = G.case("random-2d", 0, 0)
    plugins = H.load_plugins(["wrong_plugin:right", "wrong_plugin:flat_is_fc", "math:sqrt", "check"])
    assert H.run_method("wrong_plugin:right", P, N, M, plugins=plugins)[0] == closure.check(P, N, M).verdict.name
    v = H.run_method("wrong_plugin:flat_is_fc", P, N, M, plugins=plugins)[0]
    assert v in ("FORCE_CLOSURE", "NO_EQUILIBRIUM")  # a bool
    v, _, raw = H.run_method("math:sqrt", P, N, M, plugins=plugins)  # wrong signature: a crash is an answer
    assert v == H.ERROR and "TypeError" in raw["error"]
    with pytest.raises(closure.InvalidArgument, match="cannot import"):
        H.load_plugin("no_such_module_x:f")
    # a plug-in name that was not loaded explicitly is never imported by resolve or run_method
    with pytest.raises(closure.InvalidArgument, match="--method wrong_plugin:right"):
        H.resolve("wrong_plugin:right")
    v, _, raw = H.run_method("wrong_plugin:right", P, N, M)
    assert v == H.ERROR and "not given explicitly" in raw["error"]


def test_wrong_plugin_is_caught_classified_and_shrunk(tmp_path):
    out = tmp_path / "c"
    s = F.campaign(str(out), n=60, seed=1, families=["marginal-2d", "edge-in-cone-2d"],
                   methods=["check", "wrong_plugin:flat_is_fc"], shard_size=10, progress=False)
    sigs = [d for d in s["disagreements"] if d["signature"].startswith("wrong_plugin:flat_is_fc")]
    assert sigs and all("EQUILIBRIUM -> FORCE_CLOSURE" in d["signature"] for d in sigs)
    assert s["relations"]["check"].get("real", 0) == 0
    case = load_case(out / "cases" / f"{sigs[0]['cases'][0]}.json")
    assert case["truth"] == "EQUILIBRIUM"
    assert case["results"]["wrong_plugin:flat_is_fc"]["verdict"] == "FORCE_CLOSURE"
    # shrunk: small dyadic numbers, and no bigger than the case it came from
    pts = np.vectorize(float.fromhex)(np.array(case["inputs"]["points"], dtype=object)).astype(float)
    orig = np.vectorize(float.fromhex)(np.array(case["original_inputs"]["points"], dtype=object)).astype(float)
    assert complexity(pts, [[1.0]], [0.0]) <= complexity(orig, [[1.0]], [0.0])
    assert np.all(pts * 4 == np.round(pts * 4))
    assert (out / "summary.md").read_text().count("wrong_plugin:flat_is_fc") >= 1
    assert (out / "agreement.png").exists() and (out / "throughput.png").exists()


def test_replay_detects_a_changed_verdict(tmp_path, capsys):
    P, N, M = G.case("marginal-2d", 0, 2)
    cid, path = F.write_case(str(tmp_path), P, N, M, ["check", "paper"],
                             generator={"family": "marginal-2d", "seed": 0, "index": 2})
    assert main(["replay", path]) == 0
    data = json.loads(open(path).read())
    data["results"]["check"]["verdict"] = "FORCE_CLOSURE" if data["truth"] != "FORCE_CLOSURE" else "EQUILIBRIUM"
    with open(path, "w") as fh:
        json.dump(data, fh)
    assert main(["replay", path]) == 1
    assert "CHANGED" in capsys.readouterr().out
    assert replay(load_case(path))


def test_resume_after_kill_gives_the_same_summary(tmp_path):
    kw = dict(n=48, seed=2, families=["random-2d", "marginal-3d", "parallel-2d"], methods=FAST, shard_size=4,
              progress=False)
    whole = F.campaign(str(tmp_path / "a"), **kw)
    b = tmp_path / "b"
    F.campaign(str(b), **kw)
    log = b / LOG
    lines = log.read_bytes().split(b"\n")
    # a kill -9 in the middle of writing: five shards logged, the sixth cut mid-line
    log.write_bytes(b"\n".join(lines[:5]) + b"\n" + lines[5][: len(lines[5]) // 2])
    for f in (b / "summary.json", b / "summary.md"):
        f.unlink()
    with pytest.raises(closure.InvalidArgument, match="--resume"):
        F.campaign(str(b), **{**kw, "n": 50})  # other settings: refused, nothing lost
    resumed = F.campaign(str(b), resume=True, **{**kw, "n": 999})  # resume keeps the stored settings
    assert _strip(resumed) == _strip(whole)
    assert len(read_log(str(log))[0]) == len(F.plan(48, 2, kw["families"], 4))


def test_same_seed_same_case_ids(tmp_path):
    kw = dict(n=40, seed=3, families=["coincident-2d", "collinear-2d"], methods=["check", "paper", "plain-float"],
              shard_size=10, progress=False)
    a = F.campaign(str(tmp_path / "a"), **kw)
    b = F.campaign(str(tmp_path / "b"), jobs=2, **kw)  # parallel workers: the same findings
    assert a["disagreements"] == b["disagreements"]
    assert sorted(os.listdir(tmp_path / "a" / "cases")) == sorted(os.listdir(tmp_path / "b" / "cases"))


def test_dask_local_cluster_same_summary(tmp_path):
    distributed = pytest.importorskip("distributed")
    kw = dict(n=24, seed=4, families=["random-3d", "box"], methods=["check", "plain-float"], shard_size=6,
              progress=False)
    local = F.campaign(str(tmp_path / "local"), **kw)
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        remote = F.campaign(str(tmp_path / "dask"), scheduler=client, **kw)
    assert _strip(local) == _strip(remote)


def test_fuzz_command(tmp_path, capsys):
    rc = main(["fuzz", "--n", "20", "--families", "random-2d", "--methods", "check", "plain-float",
               "--out", str(tmp_path / "z"), "--jobs", "1", "--quiet"])
    assert rc == 0 and "20 cases" in capsys.readouterr().out
    assert main(["fuzz", "--n", "20", "--families", "bogus", "--out", str(tmp_path / "y"), "--quiet"]) == 2


def test_real_kill_9_then_resume(tmp_path):
    import signal
    import subprocess
    import sys
    import time

    args = ["--n", "60", "--seed", "5", "--families", "random-2d", "marginal-2d", "--methods", "check", "paper",
            "plain-float", "--shard-size", "3", "--jobs", "1", "--quiet"]
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(os.path.dirname(os.path.dirname(closure.__file__))),
                                                        os.path.dirname(__file__)])}
    killed = tmp_path / "killed"
    proc = subprocess.Popen([sys.executable, "-m", "closure", "fuzz", "--out", str(killed), *args], env=env)
    log = killed / LOG
    deadline = time.time() + 120
    while time.time() < deadline and (not log.exists() or log.read_bytes().count(b"\n") < 3):
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert log.read_bytes().count(b"\n") < 20  # it was killed part way
    rc = subprocess.run([sys.executable, "-m", "closure", "fuzz", "--out", str(killed), "--resume", *args],
                        env=env).returncode
    assert rc == 0
    whole = tmp_path / "whole"
    assert subprocess.run([sys.executable, "-m", "closure", "fuzz", "--out", str(whole), *args],
                          env=env).returncode == 0
    a = json.loads((killed / "summary.json").read_text())
    b = json.loads((whole / "summary.json").read_text())
    assert _strip(a) == _strip(b)


def test_strategies_shrink_to_small_exact_grasps():
    from hypothesis import find

    g = find(grasps("random-2d"), lambda g: closure.check(*g).verdict == closure.Verdict.FORCE_CLOSURE,
             settings=settings(max_examples=500, database=None))
    P, N, M = g
    assert np.all(P * 16 == np.round(P * 16)) and np.abs(P).max() <= 4  # dyadic and small
    assert closure.check(P, N, M).verdict == closure.Verdict.FORCE_CLOSURE


def test_vector_methods_one_case_at_a_time():
    # the per-row path of a vectorised method (taken when a shard hits the exactness limit)
    for fam in ("random-3d", "collinear-3d", "marginal-2d"):
        P, N, M = G.case(fam, 0, 1)
        for m in H.VECTOR:
            v = H.run_method(m, P, N, M)[0]
            assert v in ("FORCE_CLOSURE", "EQUILIBRIUM", "NO_EQUILIBRIUM", "UNKNOWN"), (fam, m, v)


def test_truth_failures_are_kept_not_lost(monkeypatch):
    import closure.batch.driver as B

    real = B.check_batch

    def flaky(P, N, M, **kw):
        if len(P) > 1:
            raise RuntimeError("simulated failure of the batch")
        if P[0, 0, 0] > 0:
            raise RuntimeError("simulated failure of one row")
        return real(P, N, M, **kw)

    monkeypatch.setattr(B, "check_batch", flaky)
    P, N, M = G.cases("random-3d", 0, 0, 12)
    names, _ = H.truth(P, N, M)
    assert len(names) == 12 and H.ERROR in names
    assert all(n == H.ERROR for n, p in zip(names, P) if p[0, 0] > 0)
    assert H.relation("paper", "EQUILIBRIUM", H.ERROR, 3) is None
