"""`closure paper` and `closure plot` end to end on small inputs."""

import json

import numpy as np

from closure.cli import main
from closure.studies import reproduce as R
from closure.testing.objects import Box, Cone


def test_configuration_classes_of_the_cube():
    box = Box(3.0)
    # faces: 0 = +x, 1 = -x, 2 = +y, ...; the paper's two force-closure types are the first two
    assert R.configuration(box, [[0, 0, 1]]) == ["2 + 1 on opposite faces"]
    assert R.configuration(box, [[0, 1, 2]]) == ["1 + 1 on opposite faces, 1 on a side face"]
    assert R.configuration(box, [[0, 2, 4]]) == ["1 + 1 + 1 on three mutually adjacent faces"]
    assert R.configuration(box, [[3, 3, 3]]) == ["3 on one face"]
    assert R.configuration(box, [[0, 0, 2]]) == ["2 + 1 on adjacent faces"]
    assert R.configuration(Cone(1.0, height=3.0), [[1, 0, 1]]) == ["base + lateral + lateral"]


def test_paper_command_small(tmp_path, capsys):
    out = tmp_path / "paper.json"
    figs = tmp_path / "figs"
    rc = main(["paper", "--n", "300", "--oracle-n", "20", "--json", str(out), "--figures", str(figs), "--quiet"])
    assert rc == 0
    text = capsys.readouterr().out
    assert "cube" in text and "cone-slant-10" in text
    res = json.loads(out.read_text())
    assert len(res["experiments"]) == 1 + 4 + 4  # cube; two cones x two angles x two conventions
    for e in res["experiments"]:
        v = e["verdicts"]
        assert sum(v.values()) == 300 and v["FORCE_CLOSURE"] == e["force_closure"]
        lo, hi = e["force_closure_ci95"]
        assert lo <= e["force_closure"] / 300 <= hi
        assert sum(e["classes_force_closure"].values()) == e["force_closure"]
        for o in e["oracles"].values():
            assert o["rows"] == 20 and o["wrong"] == 0
    # more friction, never fewer force-closure grasps (same triples for both angles)
    by = {(e["experiment"], e["convention"], e["half_angle_degrees"]): e["force_closure"] for e in res["experiments"]}
    assert by[("cone", "area", 20)] >= by[("cone", "area", 10)]
    assert (figs / "planar-double-side-cones.png").stat().st_size > 1000
    assert len(list(figs.glob("cube-10deg-*.png"))) >= 1


def test_plot_command(tmp_path):
    g = tmp_path / "g.json"
    g.write_text(json.dumps({"points": [[0, 0], [2, 0], [0.75, 1.5]], "normals": [[0.5, 1], [-0.75, 1], [0.125, -1]],
                             "mu": 0.5}))
    assert main(["plot", str(g), "-o", str(tmp_path / "g.png")]) == 0
    assert (tmp_path / "g.png").read_bytes()[:4] == b"\x89PNG"
    g3 = tmp_path / "g3.json"
    g3.write_text(json.dumps({"points": [[1.5, 0, 0], [-1.5, 0.5, 0], [-1.5, -0.5, 0.2]],
                              "normals": [[-1, 0, 0], [1, 0, 0], [1, 0, 0]], "mu": 0.2}))
    assert main(["plot", str(g3)]) == 0
    assert (tmp_path / "g3.png").exists()
    assert main(["plot", str(tmp_path / "missing.json")]) == 2


def test_same_triples_for_each_angle():
    a = R.run_one(Box(3.0), 10, "area", 50, [0, 0, 0], 0)
    b = R.run_one(Box(3.0), 30, "area", 50, [0, 0, 0], 0)
    assert np.array_equal(a["_samples"][0], b["_samples"][0])
    assert b["force_closure"] >= a["force_closure"]


# --- the published counts and the cone study (closure.studies.paper_counts) ---

def test_the_published_counts_are_the_papers():
    from closure.studies import paper_counts as S

    # Section IV: 284 of 10,000 on the cube (10 degrees); 33 and 217 on the cone (10 and 20 degrees)
    assert S.PUBLISHED == {("cube", 10): 284, ("cone", 10): 33, ("cone", 20): 217} and S.PAPER_N == 10_000


def test_compare_is_fishers_two_sided_test():
    from scipy.stats import fisher_exact

    from closure.studies import paper_counts as S

    assert S.compare(284, 10_000, 284)["p_value"] == 1.0  # identical samples: nothing to reject
    # the figures: 255 vs 284 is within noise; 20 vs 33 and 150 vs 217 are not
    assert S.compare(255, 10_000, 284)["p_value"] > 0.05
    assert S.compare(20, 10_000, 33)["p_value"] < 0.1 and S.compare(150, 10_000, 217)["p_value"] < 0.001
    p = S.compare(150, 10_000, 217)["p_value"]
    assert p == fisher_exact([[150, 9850], [217, 9783]])[1]
    assert S.compare(217, 10_000, 150)["p_value"] == p  # symmetric in the two samples


def test_scan_orders_the_readings():
    from closure.studies import paper_counts as S

    res = S.scan([1.0, 3.0], n=4000, seed=1, pyramid_n=400)
    for k in range(2):
        row = {r: {a: res[r][a][k] for a in (10, 20)} for r in res}
        for r in res:  # more friction never loses force closure: the same triples at both angles
            assert row[r][20]["force_closure"] >= row[r][10]["force_closure"], r
        # counting equilibria too adds rows; a half-angle of a/2 is less friction than a
        assert row["equilibria-as-fc"][20]["force_closure"] >= row["area"][20]["force_closure"]
        assert row["apex-angle"][20]["force_closure"] == row["area"][10]["force_closure"]
        # an inscribed pyramid lies inside the cone (never more force closure on the same rows); a
        # circumscribed one contains it
        for a in (10, 20):
            inner = row["pyramid-4"][a]["force_closure"]
            exact_first = S._fc_count(*_first_samples(1.0 if k == 0 else 3.0, 400, k), mu=_mu(a))
            assert inner <= exact_first <= row["pyramid-4-outer"][a]["force_closure"]


def _mu(a):
    import math

    return math.tan(math.radians(a))


def _first_samples(h, m, k):
    P, N, _ = Cone(1.0, height=h).sample_grasps(4000, np.random.default_rng([1, 2000, k]))
    return P[:m], N[:m]


def test_fit_finds_a_reading_that_matches_and_rejects_one_that_does_not():
    from closure.studies import paper_counts as S

    def rows(counts):
        return [{"height": h, "force_closure": k, "n": 10_000, "per_10000": k, "ci95_per_10000": (k, k)}
                for h, k in counts]

    scanned = {"good": {10: rows([(1.0, 5), (2.0, 33)]), 20: rows([(1.0, 90), (2.0, 217)])},
               "bad": {10: rows([(1.0, 33), (2.0, 80)]), 20: rows([(1.0, 90), (2.0, 217)])}}
    f = S.fit(scanned)
    assert f["good"]["joint"]["fits_both"] and f["good"]["joint"]["height"] == 2.0
    assert not f["bad"]["joint"]["fits_both"]
    assert f["bad"]["per_angle"][10]["heights_consistent"] == [1.0]
    assert f["bad"]["per_angle"][20]["heights_consistent"] == [2.0]


def test_paper_command_prints_the_published_counts(tmp_path, capsys):
    out = tmp_path / "p.json"
    assert main(["paper", "--n", "200", "--oracle-n", "0", "--experiments", "cube", "--json", str(out),
                 "--quiet"]) == 0
    text = capsys.readouterr().out
    assert "paper's FC" in text and "| 284 |" in text
    e = json.loads(out.read_text())["experiments"][0]
    assert e["published"]["paper"] == 284 and 0 <= e["published"]["p_value"] <= 1
    assert e["published"]["here"] == e["force_closure"]


def test_paper_help_says_95_percent(capsys):
    import pytest

    with pytest.raises(SystemExit):
        main(["paper", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "95% intervals" in text and "95%%" not in text
