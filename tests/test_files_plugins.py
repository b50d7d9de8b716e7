"""Reading a case file or a campaign folder never imports anything (issue 11, item 2).

On main, `closure replay` imported `module:function` names found in a case file's results, and
`closure fuzz --resume` those in campaign.json; `python -m closure replay case.json` run in the
folder of the case imported a module lying next to it (python -m puts the current directory first
on sys.path). Plug-ins now come only from the command line (--method); a replay names the plug-in
to pass and skips it; a resume refuses until the plug-in is given again.
"""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import closure
from closure.testing import fuzz as F
from closure.testing import generators as G
from closure.testing import harness as H
from closure.testing.case import load_case, replay, replay_report
from closure.testing.fuzz.files import LOG, PARAMS
from closure.testing.fuzz.settings import campaign_id

ROOT = Path(__file__).resolve().parent.parent
HOSTILE = "import pathlib\npathlib.Path({marker!r}).write_text('imported')\n\ndef run(p, n, m):\n    return True\n"


@pytest.fixture
def hostile(tmp_path):
    """A folder holding hostile modules (each writes a marker file when imported) and a case file
    whose results name one of them; returns (folder, case path, marker)."""
    d = tmp_path / "sent"
    d.mkdir()
    marker = tmp_path / "MARKER"
    for name in ("evil_mod", "oracles", "tqdm", "matplotlib"):
        (d / f"{name}.py").write_text(HOSTILE.format(marker=str(marker)))
    P, N, M = G.case("marginal-2d", 0, 2)
    _, path = F.write_case(str(d), P, N, M, ["check", "paper", "socp"],
                           generator={"family": "marginal-2d", "seed": 0, "index": 2})
    data = json.loads(Path(path).read_text())
    data["results"]["evil_mod:run"] = {"verdict": "FORCE_CLOSURE", "margin": None, "raw": {}}
    Path(path).write_text(json.dumps(data))
    yield d, Path(path), marker
    sys.modules.pop("evil_mod", None)


def test_replay_in_process_imports_nothing(hostile, monkeypatch):
    d, path, marker = hostile
    monkeypatch.syspath_prepend(str(d))
    rep = replay_report(load_case(path))
    assert rep["skipped"] == ["evil_mod:run"] and not rep["changed"]
    with pytest.warns(UserWarning, match="evil_mod:run"):
        assert replay(load_case(path)) == {}
    assert not marker.exists() and "evil_mod" not in sys.modules


def test_replay_command_next_to_the_file_imports_nothing(hostile):
    d, path, marker = hostile
    # in the folder of the case (python -m puts it first on sys.path: its oracles.py would shadow the
    # real oracles that the socp result needs), and elsewhere with the folder on PYTHONPATH
    for cwd, pythonpath in ((d, [ROOT]), (ROOT, [ROOT, d])):
        env = {**os.environ, "PYTHONPATH": os.pathsep.join(map(str, pythonpath))}
        out = subprocess.run([sys.executable, "-m", "closure", "replay", str(path)], cwd=cwd, env=env,
                             capture_output=True, text=True)
        assert out.returncode == 0, out.stderr
        assert "skipped" in out.stdout and "--method evil_mod:run" in out.stdout
        assert not marker.exists(), f"a module was imported (cwd {cwd})"


def test_replay_with_the_plugin_given_runs_it(hostile, monkeypatch):
    d, path, marker = hostile
    monkeypatch.syspath_prepend(str(d))
    rep = replay_report(load_case(path), plugins=H.load_plugins(["evil_mod:run"]))
    assert marker.exists() and not rep["skipped"]  # named by the caller: imported, as asked
    assert "evil_mod:run" in rep["same"]


def _forge_plugin_into(out, plugin):
    """What an attacker can do to a campaign folder: add a method and recompute the id."""
    p = out / PARAMS
    data = json.loads(p.read_text())
    data["methods"].append(plugin)
    data["id"] = campaign_id(data)
    p.write_text(json.dumps(data))


def test_resume_imports_nothing_named_in_campaign_json(hostile, tmp_path, monkeypatch):
    d, _, marker = hostile
    out = tmp_path / "camp"
    F.campaign(str(out), n=20, seed=0, families=["random-2d"], methods=["check", "plain-float"], shard_size=10,
               progress=False)
    _forge_plugin_into(out, "evil_mod:run")
    monkeypatch.syspath_prepend(str(d))
    with pytest.raises(closure.InvalidGrasp, match="--method evil_mod:run"):
        F.campaign(str(out), resume=True, progress=False)
    F.summarize(str(out), write=False)  # reading the folder runs nothing either
    assert not marker.exists() and "evil_mod" not in sys.modules
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), str(d)])}
    r = subprocess.run([sys.executable, "-m", "closure", "fuzz", "--out", str(out), "--resume", "--quiet"], cwd=d,
                       env=env, capture_output=True, text=True)
    assert r.returncode == 2 and "--method evil_mod:run" in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert not marker.exists()


def test_resume_of_a_plugin_campaign_needs_the_plugin_again(tmp_path):
    out = tmp_path / "camp"
    kw = dict(n=20, seed=1, families=["marginal-2d"], shard_size=5, progress=False)
    whole = F.campaign(str(tmp_path / "whole"), methods=["check", "wrong_plugin:flat_is_fc"], **kw)
    F.campaign(str(out), methods=["check", "wrong_plugin:flat_is_fc"], **kw)
    log = out / LOG
    log.write_bytes(b"".join(log.read_bytes().splitlines(keepends=True)[:2]))
    with pytest.raises(closure.InvalidGrasp, match="--method wrong_plugin:flat_is_fc"):
        F.campaign(str(out), resume=True, progress=False)
    s = F.campaign(str(out), resume=True, methods=["wrong_plugin:flat_is_fc"], progress=False)
    assert [d["signature"] for d in s["disagreements"]] == [d["signature"] for d in whole["disagreements"]]
    assert s["findings"]["plugin"] == whole["findings"]["plugin"] > 0


def test_python_m_closure_drops_the_current_directory(tmp_path):
    # a module next to whatever the user works on is not importable through `python -m closure`
    # (the `closure` script never had the current directory on sys.path)
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    (tmp_path / "mymod.py").write_text("def f(p, n, m):\n    return True\n")
    r = subprocess.run([sys.executable, "-m", "closure", "fuzz", "--n", "5", "--families", "random-2d",
                        "--methods", "check", "--method", "mymod:f", "--out", str(tmp_path / "o"), "--quiet"],
                       cwd=tmp_path, env=env, capture_output=True, text=True)
    assert r.returncode == 2 and "cannot import" in r.stderr and "PYTHONPATH" in r.stderr
