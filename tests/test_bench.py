"""closure bench runs end to end and reports consistent numbers (no timing assertions)."""

import json

import numpy as np

import closure
from closure.studies import bench


def test_workloads_are_seeded_and_valid():
    for wl in bench.WORKLOADS:
        a = bench.workload(wl, 50, 3)
        b = bench.workload(wl, 50, 3)
        assert all(np.array_equal(x, y) for x, y in zip(a, b))
        codes = closure.check_batch(*a)
        assert set(np.unique(codes)) <= {0, 1, 2}


def test_cube_contacts_are_on_the_surface_with_inward_normals():
    P, N, M = bench.workload("cube", 500, 1)
    assert np.allclose(np.max(np.abs(P), axis=2), 1.5)
    # the normal points from the face towards the centre
    assert np.all(np.sum(P * N, axis=2) < 0)
    assert np.allclose(M, np.tan(np.radians(10)))


def test_near_degenerate_rows_need_more_than_the_float_bounds():
    P, N, M = bench.workload("near-degenerate", 12, 2)
    codes, decided = closure.check_batch(P, N, M, return_filter=True, kernel="numpy")
    assert decided.mean() < 0.5  # the float bounds leave them (the compiled kernel's double-double stage
    # takes them: tests/test_kernel_degenerate.py)
    assert np.array_equal(closure.check_batch(P, N, M), codes)
    for k in range(12):
        r = closure.check(P[k], N[k], M[k])
        assert codes[k] == r.verdict and closure.verify(P[k], N[k], M[k], r.certificate)


def test_bench_end_to_end(tmp_path, capsys):
    from closure.cli import main

    out = tmp_path / "bench.json"
    assert main(["bench", "--n", "3000", "--sample", "3", "--workloads", "2d-random", "cube",
                 "--no-compile", "--json", str(out)]) == 0
    text = capsys.readouterr().out
    assert "| check_batch |" in text and "| plain-float |" in text and "| socp-direct |" in text
    res = json.loads(out.read_text())
    for wl in ("2d-random", "cube"):
        rows = res["workloads"][wl]["methods"]
        assert rows["check_batch"]["ratio"] == 1.0
        assert rows["closure.check"]["wrong"] == 0  # the scalar check is the batch's reference
        assert 0.0 <= res["workloads"][wl]["filter_decided"] <= 1.0
        st = res["workloads"][wl]["scalar_signs"]  # the rows left to decide, by stage
        assert st["filter"] + st["expansion"] + st["exact"] == st["sign_tests"]


def test_the_first_compile_is_timed_in_fresh_processes_and_reported(monkeypatch):
    # the probe itself compiles from an empty cache (about a minute of CPU): here a probe that
    # answers at once shows what the bench does with it; the numbers come from the real probe
    # in `closure bench` (reports/bench.md)
    import os

    from closure.studies import first_compile as F

    seen = []

    def probe(d, cache, with_check):
        seen.append((d, with_check, cache, sorted(os.listdir(cache))))
        if with_check:
            open(os.path.join(cache, "kernel.nbi"), "w").close()  # what a compile leaves
        t = {"cpu": 1.5 if with_check else 0.1, "wall": 1.6}
        r = {"import": t, "first_check_batch": t, "second_check_batch": t, "stderr_notes": ["closure: compiling"]}
        if with_check:
            r["prepare_check"] = t
        return r

    monkeypatch.setattr(F, "_probe", probe)
    res = bench.run(n=10, sample=1, workloads=("2d-random",), oracles_too=False)
    assert [(d, w) for d, w, _, _ in seen] == [(3, True), (3, False), (3, False), (3, False),
                                               (2, True), (2, False), (2, False), (2, False)]
    # each dimension: an empty cache of its own, then a second process on the cache the first wrote,
    # then two more first calls, each on an empty cache of its own (the median of three)
    assert seen[0][3] == [] and seen[1][2] == seen[0][2] and seen[1][3] == ["kernel.nbi"]
    assert all(s[3] == [] for s in seen[2:4]) and len({s[2] for s in seen[:4]}) == 3
    assert seen[4][2] != seen[0][2] and seen[4][3] == []
    assert res["first_compile"]["3d"]["cold_cpu"] == [1.5, 0.1, 0.1] and res["first_compile"]["3d"]["median_cpu"] == 0.1
    text = bench.table(res)
    assert "First call from an empty numba cache" in text and "| 3d | 1.60 | 0.1 (1.5, 0.1, 0.1) |" in text


def test_a_failing_first_compile_probe_says_why(monkeypatch):
    from closure.studies import first_compile as F

    monkeypatch.setattr(F, "_PROBE", "import sys; sys.stderr.write('boom'); sys.exit(3)")
    with __import__("pytest").raises(RuntimeError, match="boom"):
        F.measure(3)
