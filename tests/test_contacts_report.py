"""reports/make_contacts.py: its pipeline runs end to end on a few grasps a family, the markdown
is a function of the json (and of reports/k_rates.json, section 5, where it exists), and its exact
planar reference gives the known answers."""

import importlib.util
import json
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def mod():
    spec = importlib.util.spec_from_file_location("make_contacts", ROOT / "reports" / "make_contacts.py")
    m = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(m)
    return m


def test_reference_known_answers(mod):
    from closure.verdict import Verdict

    # antipodal planar pair with friction: force closure; offset sideways by exactly mu: equilibrium
    assert mod.reference_planar([[0, 0], [2, 0]], [[1, 0], [-1, 0]], [0.5, 0.5]) == Verdict.FORCE_CLOSURE
    assert mod.reference_planar([[0, 0], [2, 1]], [[1, 0], [-1, 0]], [0.5, 0.5]) == Verdict.EQUILIBRIUM
    assert mod.reference_planar([[0, 0], [2, 3]], [[1, 0], [-1, 0]], [0.5, 0.5]) == Verdict.NO_EQUILIBRIUM
    # two frictionless fingers squeezing: equilibrium, never force closure
    assert mod.reference_planar([[0, 0], [2, 0]], [[1, 0], [-1, 0]], [0, 0]) == Verdict.EQUILIBRIUM
    assert mod.reference_pair([[0, 0, 0], [2, 0, 0]], [[1, 0, 0], [-1, 0, 0]], [0.5, 0.5]) == Verdict.EQUILIBRIUM
    assert mod.reference_pair([[0, 0, 0], [2, 3, 0]], [[1, 0, 0], [-1, 0, 0]], [0.5, 0.5]) == Verdict.NO_EQUILIBRIUM


def test_pipeline_small(mod, tmp_path):
    res = mod.main(n=1, n_spatial=1, out=tmp_path)
    saved = json.loads((tmp_path / "contacts.json").read_text())
    assert (tmp_path / "contacts.md").read_text() == mod.markdown(saved, tmp_path)  # no k_rates.json there
    assert all(r["disagree"] == 0 for part in ("planar", "pairs", "spatial") for r in res[part])
    assert all(r["FORCE_CLOSURE"] == 0 for r in res["pairs"])
    assert all(b["differ"] == 0 for b in res["batch"])


def test_committed_markdown_matches_json(mod):
    saved = json.loads((ROOT / "reports" / "contacts.json").read_text())
    assert (ROOT / "reports" / "contacts.md").read_text() == mod.markdown(saved)
