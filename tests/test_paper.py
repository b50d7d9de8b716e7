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
