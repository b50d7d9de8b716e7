"""`closure bench --scaling` (closure.studies.scaling): structure on tiny sizes, no timed assertions."""

import numpy as np
import pytest

from closure import check_batch
from closure.studies import scaling as S
from closure.verdict import Verdict


@pytest.fixture(scope="module")
def res():
    return S.run(top=10**4, bottom=10**2, chunk=4096, threads=(), mix_count=3, campaign_n=0)


def test_structure(res):
    assert set(res) >= {"seed", "chunk", "machine", "sizes", "threads", "mix"}
    m = res["machine"]
    assert m["cores"] >= 1 and m["cpu"] and len(m["load_start"]) == 3 and len(m["load_end"]) == 3
    for d in ("3d", "2d"):
        ns = [r["n"] for r in res["sizes"][d]]
        assert ns == [100, 1000, 10000] and ns == sorted(ns)
        for r in res["sizes"][d]:
            assert sum(r["verdicts"].values()) == r["n"] and r["grasps_per_second"] > 0
    text = S.table(res)
    assert "Degenerate mix" in text and "against N" in text


def test_verdicts_equal_check_batch(res):
    """The counts of each N are check_batch's on the same rows, taken at once (one chunk)."""
    for dim in (3, 2):
        r = res["sizes"][f"{dim}d"][-1]
        parts = list(S.chunks(dim, r["n"], res["seed"], res["chunk"]))
        assert len(parts) == 3  # 10000 rows in chunks of 4096
        P, N, M = (np.concatenate([p[i] for p in parts]) for i in range(3))
        codes = check_batch(P, N, M)
        want = {Verdict(int(v)).name: int(c) for v, c in zip(*np.unique(codes, return_counts=True))}
        assert r["verdicts"] == want


def test_memory_reported(res):
    for rows in res["sizes"].values():
        for r in rows:
            mem = r["memory"]
            assert mem["peak_mib"] > 0
            if mem["peak_reset"]:  # Linux: the peak above the start of that N
                assert mem["above_mib"] is not None and mem["above_mib"] >= 0


def test_mix_shares(res):
    x = res["mix"]
    assert x["families"] == list(S.MIX_FAMILIES) and x["rows"] == 3 * len(S.MIX_FAMILIES)
    assert sum(x["verdicts"].values()) == x["rows"]
    for part in [x, *x["per_family"].values()]:
        assert 0 <= part["kernel_share"] <= 1
        st = part["scalar_signs"]
        assert st["filter"] + st["expansion"] + st["exact"] == st["sign_tests"]
        if st["sign_tests"]:
            assert sum(part["sign_shares"].values()) == pytest.approx(1.0)
    assert sum(r["count"] for r in x["per_family"].values()) == x["rows"]


def test_mix_reproducible():
    a, b, c = S.mix(4, seed=7), S.mix(4, seed=7), S.mix(4, seed=8)
    for u, v in zip(a, b):
        assert np.array_equal(u, v)
    assert not all(np.array_equal(u, v) for u, v in zip(a[:3], c[:3]))
    assert list(a[3][:4]) == [S.MIX_FAMILIES[0]] * 4


def test_sizes():
    assert S.sizes(10**7) == [10**3, 10**4, 10**5, 10**6, 10**7]
    assert S.sizes(1e8, 1e6) == [10**6, 10**7, 10**8]


def test_campaign_rates_in_process():
    c = S.campaign_run(n=8, jobs=(1,), families=("random-3d",), shard_size=4, dask=False)
    (r,) = c["runs"]
    assert r["executor"] == "process pool" and r["jobs"] == 1 and r["cases"] == 8
    assert sum(r["verdicts"]["random-3d"].values()) == 8
    assert "campaign" in S.table({"seed": 0, "chunk": 1, "machine": S.machine() | {"load_start": None},
                                  "sizes": {}, "threads": {}, "mix": S.mix_run(1, families=("huge-3d",)),
                                  "campaigns": c}).lower()


def test_threads_in_a_fresh_process():
    r = S.thread_run(3, 1, n=2000, repeats=1)
    assert r["threads"] == 1 and r["numba_threads"] == 1 and r["n"] == 2000
    assert r["grasps_per_second"] > 0 and r["small_call_ms"] > 0


def test_cli_scaling(tmp_path, capsys, monkeypatch, res):
    import json

    from closure.cli import main

    seen = {}

    def fake_run(**kw):
        seen.update(kw)
        return res

    monkeypatch.setattr(S, "run", fake_run)
    out = tmp_path / "scaling.json"
    assert main(["bench", "--scaling", "--scaling-top", "1e4", "--no-campaigns", "--json", str(out)]) == 0
    assert seen["top"] == 1e4 and seen["campaign_n"] == 0
    assert "Degenerate mix" in capsys.readouterr().out
    assert json.loads(out.read_text())["mix"]["rows"] == res["mix"]["rows"]
