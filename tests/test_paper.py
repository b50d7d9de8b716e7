"""`closure paper` and `closure plot` end to end on small inputs."""

import json
from collections import Counter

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
    with_paper = {(e["experiment"], e["half_angle_degrees"], e["convention"])
                  for e in res["experiments"] if e["published"]}
    assert with_paper == {("cube", 10, "area"), ("cone", 10, "area"), ("cone", 20, "area")}  # the paper's reading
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


def test_compare_is_barnards_unconditional_test():
    from scipy.stats import barnard_exact, fisher_exact

    from closure.studies import paper_counts as S

    assert S.compare(284, 10_000, 284)["p_value"] == 1.0  # identical samples: nothing to reject
    assert "Barnard" in S.compare(20, 10_000, 33)["test"] and "Barnard" in S.TEST
    # over the whole nuisance range (gamma 0) it is scipy's exact Barnard test with the pooled z statistic
    for k1, n1, k2, n2 in [(3, 1000, 2, 100), (5, 60, 14, 50), (12, 300, 9, 300)]:
        ref = barnard_exact([[k1, k2], [n1 - k1, n2 - k2]], pooled=True, n=200).pvalue
        assert abs(S.barnard(k1, n1, k2, n2, gamma=0) - ref) < 1e-6 * max(ref, 1e-3)
    # the figures: 255 vs 284 within noise; 20 vs 33 borderline; 150 vs 217 not
    p20 = S.compare(20, 10_000, 33)["p_value"]
    assert 0.07 < p20 < 0.085 and p20 < fisher_exact([[20, 9980], [33, 9967]])[1]  # Fisher is conservative
    assert S.compare(255, 10_000, 284)["p_value"] > 0.2 and S.compare(150, 10_000, 217)["p_value"] < 5e-4
    # unbalanced samples: the reviewed 229 of 100,000 against 33 of 10,000 is just below 0.05
    assert 0.045 < S.compare(229, 100_000, 33)["p_value"] < 0.05
    assert S.compare(217, 10_000, 150)["p_value"] == S.compare(150, 10_000, 217)["p_value"]  # symmetric
    assert S.compare(0, 10_000, 33)["p_value"] >= S.GAMMA  # never below gamma


def test_paper_interval():
    from scipy.stats import binomtest

    from closure.studies import paper_counts as S

    lo, hi = S.paper_interval(("cone", 10))
    assert round(lo, 1) == 22.7 and round(hi, 1) == 46.3
    ci = binomtest(217, 10_000).proportion_ci(confidence_level=0.95, method="exact")
    assert S.paper_interval(("cone", 20)) == (1e4 * ci.low, 1e4 * ci.high)


def test_pyramid_prefilters_change_nothing():
    """The hull oracle on every row and on the pre-filtered rows give the same force-closure rows."""
    import math

    from closure.studies import paper_counts as S

    P, N, _ = Cone(1.0, height=2.5).sample_grasps(300, np.random.default_rng([7, 7]))
    mu = math.tan(math.radians(20))
    exact = S._fc_count(P, N, mu)
    for model in ("inner-4", "outer-4"):
        fast, unk = S._fc_rows(P, N, mu, "fc", model)
        full, unk_full = S._fc_rows(P, N, mu, "fc", model, prefilter=False)
        assert list(fast) == list(full) and unk <= unk_full, model  # UNKNOWN: among the rows run
    inner, outer = S._fc_count(P, N, mu, model="inner-4"), S._fc_count(P, N, mu, model="outer-4")
    # the sample is one where the approximations differ from the cone: a wrong pre-filter would show
    assert 0 < inner < exact < outer


def test_pyramid_turn():
    import math

    import oracles._common as C
    import oracles.hull as hull

    P = C.prepare([[1, 0, 0], [-1, 0, 0], [0, 1, 0]], [[-1, 0, 0], [1, 0, 0], [0, -1, 0]], 0.3)
    E0, E1 = C.cone_edges(P, 4, "inner")[0], C.cone_edges(P, 4, "inner", math.pi / 2)[0]
    assert np.allclose(E0[1], E1[0]) and np.allclose(C.cone_edges(P, 4, "inner", 0.0)[0], E0)
    g = ([[1, 0, 0], [-1, 0.2, 0], [0, 1, 0.1]], [[-1, 0, 0], [1, 0, 0], [0, -1, 0]], 0.3)
    assert hull.check(*g, edges=4).verdict == hull.check(*g, edges=4, turn=2 * math.pi).verdict
    assert "turn" not in hull.check(*g, edges=4).settings and hull.check(*g, edges=4, turn=0.1).settings["turn"] == 0.1


def test_scan_orders_the_readings():
    from closure.studies import paper_counts as S

    readings = ["area", "equal", "apex-angle", "equilibria-as-fc", "pyramid-4", "pyramid-4-outer",
                "no-rim-apex-0.05", "no-rim-apex-0.2"]
    res = S.scan([1.0, 3.0], n=4000, seed=1, readings=readings, pyramid_n=400)
    for k in range(2):
        row = {r: {a: res[r][a][k] for a in (10, 20)} for r in res}
        for r in res:  # more friction never loses force closure: the same triples at both angles
            assert row[r][20]["force_closure"] >= row[r][10]["force_closure"], r
            for a in (10, 20):
                x = row[r][a]
                assert x["per_10000"] == 1e4 * x["force_closure"] / x["n"]
                assert x["ci95_per_10000"] == tuple(1e4 * v for v in S._interval(x["force_closure"], x["n"]))
        assert row["apex-angle"][20]["force_closure"] == row["area"][10]["force_closure"]
        # an inscribed pyramid lies inside the cone (never more force closure on the same rows); a
        # circumscribed one contains it
        for a in (10, 20):
            inner = row["pyramid-4"][a]["force_closure"]
            exact_first = S._fc_count(*_first_samples(1.0 if k == 0 else 3.0, 400, k), mu=_mu(a))
            assert inner <= exact_first <= row["pyramid-4-outer"][a]["force_closure"]
        assert row["area"][20]["kept"] == 1.0 > row["no-rim-apex-0.05"][20]["kept"] > row["no-rim-apex-0.2"][20]["kept"]
    at3 = {r: {a: res[r][a][1]["force_closure"] for a in (10, 20)} for r in res}
    # at height 3 and 20 degrees there are EQUILIBRIUM grasps; equal weight per surface is another sample
    assert at3["equilibria-as-fc"][20] > at3["area"][20]
    assert at3["equal"][20] != at3["area"][20] and at3["no-rim-apex-0.2"][20] != at3["area"][20]
    # the equal reading's triples: half the contacts on the base (by area it would be about a quarter)
    P, N, L, _ = S._sample(Cone(1.0, height=3.0), 4000, np.random.default_rng([1, 2001, 1]), "equal")
    assert abs(float(np.mean(L == 0)) - 0.5) < 0.03
    assert S._fc_count(P, N, _mu(20)) == at3["equal"][20]


def test_rim_apex_band_rejects_and_redraws():
    from closure.studies import paper_counts as S

    obj = Cone(1.0, height=3.0)
    P, N, L, kept = S._sample(obj, 2000, np.random.default_rng(3), "area", 0.2)
    assert P.shape == (2000, 3, 3) and N.shape == (2000, 3, 3) and L.shape == (2000, 3)
    r = np.hypot(P[..., 0], P[..., 1])
    assert np.all(np.hypot(r - 1.0, P[..., 2]) >= 0.2) and np.all(np.hypot(r, P[..., 2] - 3.0) >= 0.2)
    assert 0.6 < kept < 0.95 and float(np.max(obj.distance(P.reshape(-1, 3)))) < 1e-9


def _mu(a):
    import math

    return math.tan(math.radians(a))


def _first_samples(h, m, k):
    P, N, _ = Cone(1.0, height=h).sample_grasps(4000, np.random.default_rng([1, 2000, k]))
    return P[:m], N[:m]


def test_confirm():
    import math

    from closure.studies import paper_counts as S

    c = S.confirm("area", 3.5, n=20_000, turns=False)
    # 20 degrees fits, 10 does not: "holds" needs both
    assert c[20]["p_value"] > 0.05 > c[10]["p_value"] and not c["holds"]
    for a in (10, 20):
        assert c[a]["per_10000"] == 1e4 * c[a]["here"] / 20_000 and sum(c[a]["classes"].values()) == c[a]["here"]
    obj, (P, N, L, _) = S.confirm_samples("apex-angle", 3.0, 5000)
    d = S.confirm("apex-angle", 3.0, n=5000)
    assert d[20]["here"] == S._fc_count(P, N, math.tan(math.radians(10)))  # the full angle read as 2 x half
    assert d[20]["classes"] == dict(Counter(R.configuration(obj, L)[i]
                                            for i in S._fc_rows(P, N, math.tan(math.radians(10)))[0]).most_common())
    # a fresh stream per reading and per height
    assert d["seed"] == [1, 3000, list(S.READINGS).index("apex-angle"), 3000]
    a1 = S.confirm_samples("area", 9.0, 10)[1][0]
    assert np.array_equal(a1, Cone(1.0, height=9.0).sample_grasps(10, np.random.default_rng([1, 3000, 0, 9000]))[0])
    assert not np.array_equal(a1, S.confirm_samples("pyramid-4", 9.0, 10)[1][0])
    # a pyramid reading consistent with a count reports its count at other turns of the edges
    e = S.confirm("pyramid-4", 9.0, n=1500)
    if max(e[a]["p_value"] for a in (10, 20)) > 0.05:
        assert set(e[20]["turns"]) == {"22.5", "45"}


def test_big_rates():
    from closure.studies import paper_counts as S

    b = S.big_rates(2000)
    assert list(b) == list(S.ORDER)
    assert len({tuple(v["seed"]) for v in b.values()}) == 3  # every row its own triples
    for key, v in b.items():
        assert v["paper"] == S.PUBLISHED[key] and v["rate"] == v["force_closure"] / 2000
        assert v["p_value"] == S._one_sample(S.PUBLISHED[key], v["rate"])
        assert v["p_two_sample"] == S.compare(v["force_closure"], 2000, S.PUBLISHED[key])["p_value"]
        name, angle = key
        P, N, _ = S._object(name).sample_grasps(2000, np.random.default_rng(v["seed"]))
        assert S._fc_count(P, N, _mu(angle)) == v["force_closure"]


def test_fit_finds_a_reading_that_matches_and_rejects_one_that_does_not():
    from closure.studies import paper_counts as S

    def rows(counts):
        return [{"height": h, "force_closure": k, "n": 10_000, "per_10000": k,
                 "ci95_per_10000": tuple(1e4 * v for v in S._interval(k, 10_000))} for h, k in counts]

    scanned = {"good": {10: rows([(1.0, 5), (2.0, 33)]), 20: rows([(1.0, 90), (2.0, 217)])},
               "bad": {10: rows([(1.0, 33), (2.0, 80)]), 20: rows([(1.0, 90), (2.0, 217)])},
               # p about 0.036 and 0.032: below 0.05, above 0.01
               "near": {10: rows([(1.0, 18), (2.0, 18)]), 20: rows([(1.0, 175), (2.0, 175)])}}
    f = S.fit(scanned)
    assert f["good"]["joint"]["fits_both"] and f["good"]["joint"]["height"] == 2.0
    assert not f["bad"]["joint"]["fits_both"] and not f["near"]["joint"]["fits_both"]
    assert f["bad"]["per_angle"][10]["heights_consistent"] == [1.0]
    assert f["bad"]["per_angle"][20]["heights_consistent"] == [2.0]
    # 33 at height 1, then 80: the crossing is at 1, its interval open towards lower heights
    cr = f["bad"]["per_angle"][10]["crossings"]
    assert len(cr) == 1 and cr[0]["heights"] == [1.0] and cr[0]["open"] == [True, False]
    assert 1.0 < cr[0]["interval"][1] < 2.0


def test_crossings_intervals():
    import math

    from closure.studies import paper_counts as S

    def rows(ys, n=10_000):
        return [{"height": float(i), "per_10000": y, "ci95_per_10000": tuple(1e4 * v for v in S._interval(
            round(y * n / 1e4), n))} for i, y in enumerate(ys)]

    band = S.paper_interval(("cone", 20))
    cr = S.crossings(rows([50, 100, 150, 300, 600], n=10 ** 7), 217, band)
    (c,) = cr
    h = c["heights"][0]
    g2, g3 = math.log(150.5 / 217.5), math.log(300.5 / 217.5)  # linear in log(count + 0.5)
    assert abs(h - (2 + g2 / (g2 - g3))) < 1e-12 and c["open"] == [False, False]
    lo, hi = c["interval"]
    assert 2 < lo < h < hi < 3  # narrow curve bands: the paper's band sets the interval
    assert S.crossings(rows([10, 20, 30]), 217, band) == []


def _study(fits):
    """A synthetic paper-study.json: with fits, pyramid-4 fits both and holds with Fig. 12's classes."""
    def row(h, k):
        return {"height": h, "force_closure": k, "n": 10_000, "per_10000": float(k),
                "ci95_per_10000": [k * 0.8, k * 1.2], "unknown": 1, "kept": 1.0}

    def conf(reading, h, k10, k20, p10, p20, classes10):
        return {"reading": reading, "height": h, "n": 100_000, "seed": 1, "kept": 1.0,
                "holds": p10 > 0.05 and p20 > 0.05,
                "angles": {"10": {"here": k10 * 10, "per_10000": float(k10), "p_value": p10, "unknown": 0,
                                  "classes": classes10, "turns": None},
                           "20": {"here": k20 * 10, "per_10000": float(k20), "p_value": p20, "unknown": 0,
                                  "classes": {"base + lateral + lateral": 150, "lateral + lateral + lateral": 60},
                                  "turns": None}}}

    fit = {r: {"per_angle": {a: {"crossings": [], "heights_consistent": []} for a in ("10", "20")},
               "joint": {"height": 3.0, "p_10": 0.001, "p_20": 0.002, "fits_both": False,
                         "per_10000": {"10": 15.0, "20": 160.0}}} for r in ("area", "pyramid-4")}
    fit["area"]["per_angle"]["20"]["crossings"] = [{"heights": [3.4], "interval": [3.1, 3.6], "open": [False, False]}]
    confirmed = []
    if fits:
        fit["pyramid-4"]["joint"].update(height=9.0, p_10=0.4, p_20=0.3, fits_both=True)
        confirmed = [conf("pyramid-4", 9.0, 30, 230, 0.4123, 0.3, {"base + lateral + lateral": 300})]
    return {"big_n": 1_000_000, "scan_n": 100_000, "pyramid_n": 10_000, "confirm_n": 100_000, "heights": [3.0, 9.0],
            "test": "Barnard's unconditional test", "paper_ci95": {"10": [22.7, 46.3], "20": [189.3, 247.5]},
            "big_rates": [{"experiment": "cube", "half_angle_degrees": 10, "force_closure": 25645, "n": 10 ** 6,
                           "rate": 0.025645, "ci95": [0.0253, 0.0260], "paper": 284, "p_value": 0.0823,
                           "p_two_sample": 0.083}],
            "readings": {"area": "by area", "pyramid-4": "pyramids"},
            "scan": {r: {a: [row(3.0, 15 if a == "10" else 160), row(9.0, 50 if a == "10" else 320)]
                         for a in ("10", "20")} for r in ("area", "pyramid-4")},
            "fit": fit, "confirmed": confirmed,
            "literal_slant_10": [conf("area", 9.95, 54, 325, 0.004, 1e-9, {"lateral + lateral + lateral": 500})],
            "paper_height": 3.0,
            "rim_apex_at_paper_height": [conf("no-rim-apex-0.1", 3.0, 16, 190, 0.001, 0.2,
                                              {"base + lateral + lateral": 160})],
            "figure": "reports/figures/paper-cone-height-scan.png"}


def _md():
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parent.parent / "reports" / "make_paper_md.py"
    spec = importlib.util.spec_from_file_location("make_paper_md", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_conclusion_from_the_numbers():
    md = _md()
    no = " ".join(md.conclusion(_study(False)))
    assert "**Answer:** no single reading tried fits 33 and 217 together" in no
    assert "None of the other 1 readings" in no and "no scanned height fits both" in no
    assert "p = 0.082" in no and "is consistent with the paper's 284" in no  # the cube's own p
    assert "consistent with both counts at no d tried" in no and "stays below the paper's interval" in no
    # the crossing and its interval, read from the JSON
    assert "never crosses 33" in no and "crosses 217 at height 3.4 (3.1 to 3.6)" in no
    yes = " ".join(md.conclusion(_study(True)))
    assert "Of the other readings, pyramid-4 fits both" in yes and "consistent again: pyramid-4 at height 9" in yes
    assert "**Answer:** the one reading consistent with both counts" in yes and "p 0.41 and 0.3" in yes
    assert "not a confirmation" in yes and "Proposition 5" in yes
    # the same fit with the classes of the literal slant 10 (lateral + lateral + lateral at 10 degrees)
    st = _study(True)
    st["confirmed"][0]["angles"]["10"]["classes"] = {"lateral + lateral + lateral": 220, "base + lateral + lateral": 73}
    bad = " ".join(md.conclusion(st))
    assert "contradicts the figure" in bad and "**Answer:** no single reading" in bad
    # a pyramid that fails at another turn of its edges is no answer either
    st = _study(True)
    st["confirmed"][0]["angles"]["20"]["turns"] = {"22.5": {"per_10000": 228.0, "p_value": 0.3},
                                                   "45": {"per_10000": 190.8, "p_value": 0.03}}
    turned = " ".join(md.conclusion(st))
    assert "depends on the turn" in turned and "**Answer:** no single reading" in turned
    st = _study(False)  # a rim/apex band consistent with both counts, with Fig. 12's classes
    st["rim_apex_at_paper_height"][0]["angles"]["10"].update(per_10000=30.0, p_value=0.5)
    st["rim_apex_at_paper_height"][0]["holds"] = True
    rim = " ".join(md.conclusion(st))
    assert "consistent with both counts at d = 0.1" in rim and "is no-rim-apex-0.1 at height 3" in rim
    st = _study(False)
    st["big_rates"][0]["p_value"] = 1e-7
    assert "is not consistent with the paper's 284 (p = < 1e-5)" in " ".join(md.conclusion(st))


def test_study_section_tables():
    md = _md()
    text = "\n".join(md.study_section(_study(True)))
    assert "| cube | 10 | 25645 |" in text and "| 0.082 | 0.083 |" in text  # p as stored, not 1 - p
    assert "| pyramid-4 | 9 | 30.0 (0.41) | 230.0 (0.3) |" in text and "| yes | 4 |" in text  # hull UNKNOWN of the scan
    assert "22.7 to 46.3 per 10,000" in text and "fits both | hull UNKNOWN" in text
    assert "| no-rim-apex-0.1 | 100% | 16.0 (0.001) |" in text
    rows = md.results_rows({"n": 10_000, "experiments": [
        {"experiment": "cone", "half_angle_degrees": 10, "convention": "area", "force_closure": 20,
         "force_closure_ci95": [0.0012, 0.0031], "verdicts": {"EQUILIBRIUM": 14, "NO_EQUILIBRIUM": 9966},
         "published": {"paper": 33, "p_value": 0.0774}}]})
    assert "| 33 | 0.077 |" in rows[0]


def test_figure_marks_the_published_counts():
    from closure.studies import paper_counts as S

    def rows(ys):
        return [{"height": float(h), "per_10000": y, "ci95_per_10000": (0.8 * y, 1.2 * y)} for h, y in enumerate(ys, 1)]

    fig = S.draw({"area": {10: rows([10, 20, 40]), 20: rows([100, 200, 300])}}, marks=[("area", 2.0, {10: 20.0})])
    for ax, k in zip(fig.axes, (33, 217)):
        ys = [tuple(line.get_ydata()) for line in ax.get_lines()]
        assert (k, k) in ys  # the published count's line
        assert any(p.get_label() == "paper's 95% interval" for p in ax.patches)
        assert 50 in list(ax.get_yticks()) and 200 in list(ax.get_yticks())
    assert any(len(line.get_xdata()) == 1 for line in fig.axes[0].get_lines())  # the confirmed point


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
