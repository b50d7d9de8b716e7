"""Methods as data: the registry of the closure.methods entry points (installed or the built-in
table), descriptions the harness classifies by, and options that raise InvalidArgument."""

import importlib.metadata
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import tomllib

import closure
import oracles
from closure.testing import harness as H
from oracles import registry
from oracles.method import FAILED, INFEASIBLE, SOLVED, Method

ROOT = Path(__file__).resolve().parent.parent

PLUGIN = '''
import pathlib
from oracles.method import Method
import closure

pathlib.Path(__file__).with_suffix(".imported").write_text("imported")


def _run(points, normals, mu):
    return closure.check(points, normals, mu)


METHOD = Method("myplug", _run, approximation="exact")
'''


def _fake_entry_points(monkeypatch, table):
    eps = [importlib.metadata.EntryPoint(name=k, value=v, group=registry.GROUP) for k, v in table.items()]

    def entry_points(**kw):  # the real API's result type: others (numba's extensions) call .select
        found = importlib.metadata.EntryPoints(eps)
        return found.select(**kw) if kw else found

    monkeypatch.setattr(importlib.metadata, "entry_points", entry_points)
    registry.clear()


@pytest.fixture(autouse=True)
def _fresh_registry():
    yield
    registry.clear()  # the next test reads the real entry points again


@pytest.fixture
def plugin(tmp_path, monkeypatch):
    (tmp_path / "myplug_mod.py").write_text(PLUGIN)
    monkeypatch.syspath_prepend(str(tmp_path))
    yield tmp_path / "myplug_mod.imported"
    sys.modules.pop("myplug_mod", None)
    registry.clear()


def test_pyproject_declares_the_builtin_table():
    with open(ROOT / "pyproject.toml", "rb") as fh:
        declared = tomllib.load(fh)["project"]["entry-points"][registry.GROUP]
    assert declared == registry.BUILTIN
    assert list(declared) == list(registry.BUILTIN)  # the harness's order


def test_harness_names_come_from_the_registry():
    assert H.ORACLE_METHODS == tuple(registry.BUILTIN) == tuple(oracles.available())
    assert H.METHODS == ("check", "paper", "plain-float", "batch-numpy") + H.ORACLE_METHODS
    assert H.BINARY == oracles.BINARY == ("graspit", "dexnet") + registry.OPT_IN
    # the code-faithful conventions run in a campaign only when named
    assert H.DEFAULT_METHODS == tuple(m for m in H.METHODS if m not in registry.OPT_IN)
    assert set(registry.OPT_IN) <= set(registry.BUILTIN)
    for name in H.ORACLE_METHODS:
        m = oracles.get(name)
        assert isinstance(m, Method) and m.name == name and m is H.describe(name)


def test_missing_entry_points_fall_back_to_the_table(monkeypatch):
    _fake_entry_points(monkeypatch, {})
    assert registry.source() == "built-in table" and registry.plugin_names() == ()
    assert H.resolve("socp") is oracles.get("socp")


def test_stale_entry_points_are_ignored_for_builtin_names(monkeypatch):
    # an editable install made from another checkout: its entry point for a built-in name is stale
    _fake_entry_points(monkeypatch, {**registry.BUILTIN, "socp": "oracles.old_socp:check"})
    assert registry.source() == "built-in table" and registry.plugin_names() == ()
    assert registry.load("socp") is oracles.socp.METHOD


def test_installed_entry_points_add_plugins_imported_only_when_named(monkeypatch, plugin):
    _fake_entry_points(monkeypatch, {**registry.BUILTIN, "myplug": "myplug_mod:METHOD"})
    assert registry.source() == "entry points" and registry.plugin_names() == ("myplug",)
    assert H.is_plugin("myplug") and H.is_method_name("myplug") and H.method_class("myplug") == "plugin"
    assert not H.is_plugin("socp") and not H.is_plugin("check")
    assert "myplug_mod" not in sys.modules and not plugin.exists()
    with pytest.raises(closure.InvalidArgument, match="--method myplug"):
        H.resolve("myplug")  # never imported because a name was read somewhere
    assert "myplug_mod" not in sys.modules
    f = H.load_plugin("myplug")  # named by a person (--method myplug)
    assert plugin.exists() and isinstance(f, Method)
    p, n = [[0, 0], [1, 0], [0, 1]], [[1, 0], [-1, 0], [0, -1]]
    assert H.run_method("myplug", p, n, 0.5, plugins={"myplug": f})[0] == closure.check(p, n, 0.5).verdict.name
    # a plug-in is compared on "force closure or not", whatever it declares, in every process alike
    assert H.relation("myplug", "EQUILIBRIUM", "NO_EQUILIBRIUM", 3) == "agree"


def test_a_case_file_naming_a_registered_plugin_is_reported_not_loaded(monkeypatch, plugin, tmp_path):
    from closure.testing.case import load_case, make_case, replay_report

    _fake_entry_points(monkeypatch, {**registry.BUILTIN, "myplug": "myplug_mod:METHOD"})
    case = make_case([[0, 0], [1, 0], [0, 1]], [[1, 0], [-1, 0], [0, -1]], 0.5)
    case["results"]["myplug"] = {"verdict": "FORCE_CLOSURE"}
    path = tmp_path / "c.json"
    path.write_text(json.dumps(case))
    rep = replay_report(load_case(str(path)))
    assert rep["skipped"] == ["myplug"] and "myplug_mod" not in sys.modules and not plugin.exists()


def test_a_plug_in_name_reads_the_same_whether_or_not_it_is_installed(monkeypatch):
    # a case file or campaign naming an entry-point plug-in must be read alike on every machine:
    # the name's grammar decides, never the installed metadata
    _fake_entry_points(monkeypatch, {})
    bare = (H.is_plugin("myplug"), H.is_method_name("myplug"), H.is_method_name("a:b;c"), H.is_plugin("socp"))
    _fake_entry_points(monkeypatch, {"myplug": "json:dumps"})
    assert bare == (H.is_plugin("myplug"), H.is_method_name("myplug"), H.is_method_name("a:b;c"),
                    H.is_plugin("socp")) == (True, True, False, False)


def test_loading_an_unregistered_or_broken_plug_in_is_one_clear_error(monkeypatch, tmp_path):
    _fake_entry_points(monkeypatch, {})
    with pytest.raises(closure.InvalidArgument, match="no installed package registers it"):
        H.load_plugin("myplug")
    with pytest.raises(closure.InvalidArgument, match="a plug-in is module:function"):
        H.load_plugin("a:b;c")
    (tmp_path / "broken_plugin_mod.py").write_text("raise RuntimeError('half-installed')\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    _fake_entry_points(monkeypatch, {"brk": "broken_plugin_mod:check"})
    with pytest.raises(closure.InvalidArgument, match="RuntimeError: half-installed"):
        H.load_plugin("brk")
    with pytest.raises(closure.InvalidArgument, match="RuntimeError: half-installed"):
        H.load_plugin("broken_plugin_mod:check")


def test_listing_imports_no_oracle():
    code = ("import sys, oracles, closure.testing.harness as H; H.METHODS; oracles.available(); "
            "print(sorted(m for m in sys.modules if m.startswith('oracles.')))")
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True)
    assert r.stdout.strip() == "['oracles.method', 'oracles.registry']"


def test_relation_reads_the_declared_approximation():
    # what the harness's rule was written out as, per name, before the descriptions
    verdicts = ("FORCE_CLOSURE", "EQUILIBRIUM", "NO_EQUILIBRIUM")
    rank = {"NO_EQUILIBRIUM": 0, "EQUILIBRIUM": 1, "FORCE_CLOSURE": 2}
    for name in H.ORACLE_METHODS:
        for dim in (2, 3):
            for v in verdicts:
                for t in verdicts:
                    got = H.relation(name, v, t, dim)
                    if v == t:
                        want = "agree"
                    elif name in ("graspit", "dexnet") + registry.OPT_IN:
                        fc = t == "FORCE_CLOSURE"
                        want = "agree" if (v == "FORCE_CLOSURE") == fc else (
                            "expected" if dim == 3 and fc else "real")
                    elif name in ("hull-inner", "lp") and dim == 3 and v != "FORCE_CLOSURE" and rank[t] >= rank[v]:
                        want = "expected"
                    elif name == "hull-outer" and dim == 3 and v != "NO_EQUILIBRIUM" and rank[t] <= rank[v]:
                        want = "expected"
                    else:
                        want = "real"
                    assert got == want, (name, v, t, dim)


def test_status_maps_are_closed():
    for name in ("socp", "socp-cvxpy"):
        m = oracles.get(name)
        assert m.outcome("Solved") == SOLVED and m.outcome("PrimalInfeasible") == INFEASIBLE
        assert m.outcome("AlmostSolved") == FAILED and m.outcome("cvxpy:user_limit") == FAILED
        assert m.outcome("SomethingNew") == FAILED
    lp = oracles.get("lp")
    assert [lp.outcome(oracles.lp.STATUS[k]) for k in range(5)] == [SOLVED, FAILED, INFEASIBLE, FAILED, FAILED]
    assert lp.outcome("status 9") == FAILED
    dex = oracles.get("dexnet")
    assert dex.outcome("AlmostSolved") == SOLVED and dex.outcome("MaxIterations") == FAILED
    assert oracles.get("hull-inner").status_map == {}
    with pytest.raises(ValueError):
        Method("x", print, approximation="middle")
    with pytest.raises(ValueError):
        Method("x", print, status_map={"ok": "fine"})


def test_reset_clears_the_compiled_models():
    p, n = [[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[1, 1, 0.5], [-1, 0, 0.5], [0, -1, 0.5]]
    oracles.get("socp-cvxpy")(p, n, 0.5)
    assert oracles.socp._CVXPY_CACHE
    oracles.reset()
    assert not oracles.socp._CVXPY_CACHE


def test_options_raise_invalid_argument():
    p, n = [[0, 0], [1, 0], [0, 1]], [[1, 0], [-1, 0], [0, -1]]
    from closure.studies.bench import workload
    from closure.testing.generators import case

    calls = [lambda: closure.check(p, n, 0.5, method="fast"),
             lambda: closure.check_batch(np.zeros((1, 3, 2)), np.ones((1, 3, 2)), 0.5, chunk=0),
             lambda: closure.check_batch(np.zeros((1, 3, 2)), np.ones((1, 3, 2)), 0.5, on_invalid="skip"),
             lambda: closure.check_batch(np.zeros((1, 3, 2)), np.ones((1, 3, 2)), 0.5, kernel="gpu"),
             lambda: oracles.get("qp"), lambda: H.resolve("qp"), lambda: case("nope", 0, 0),
             lambda: workload("nope", 1, 0), lambda: oracles.hull.check(p, n, 0.5, edges=2)]
    for call in calls:
        with pytest.raises(closure.InvalidArgument) as info:
            call()
        assert isinstance(info.value, ValueError) and not isinstance(info.value, closure.InvalidGrasp)
    with pytest.raises(closure.InvalidGrasp):  # a bad grasp is still InvalidGrasp
        oracles.get("socp")(p, [[1, 0], [0, 0], [0, 1]], 0.5)


def test_cli_reports_an_unknown_method_in_one_line(tmp_path):
    r = subprocess.run([sys.executable, "-m", "closure", "fuzz", "--n", "2", "--methods", "qp", "--out",
                        str(tmp_path / "o"), "--quiet"], cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 2 and "method 'qp': not one of closure's" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
