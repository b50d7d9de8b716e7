"""The closure command: JSON out, one-line errors with exit status 2."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = sorted((ROOT / "examples").glob("*.json"))


def run(*args, stdin=None):
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    return subprocess.run([sys.executable, "-m", "closure", *args], input=stdin, capture_output=True,
                          text=True, env=env, cwd=ROOT)


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.stem for p in EXAMPLES])
def test_check_example_files(path):
    out = run("check", str(path))
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert data["certified"] is True
    assert data["verdict"] in ("FORCE_CLOSURE", "EQUILIBRIUM", "NO_EQUILIBRIUM")
    import closure

    g = data["input"]
    assert closure.verify(g["points"], g["normals"], g["mu"], data["certificate"])


def test_check_stdin_and_hex_floats():
    grasp = {"points": [["0x0p+0", "0x0p+0"], ["0x1p+2", "0x0p+0"], ["0x1p+1", "0x1p+1"]],
             "normals": [[1, 0], [-1, 0], [0, -1]], "mu": "0x1p-1"}
    out = run("check", "-", stdin=json.dumps(grasp))
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout)["verdict"] == "FORCE_CLOSURE"


def test_paper_method_from_the_command_line():
    out = run("check", str(ROOT / "examples" / "frictionless-three-fingers.json"), "--method", "paper", "--compact")
    assert out.returncode == 0
    assert json.loads(out.stdout)["certified"] is False


@pytest.mark.parametrize("text,needle", [
    ("", "empty"),
    ("{not json", "not valid JSON"),
    ("[1, 2, 3]", "JSON list"),
    ('{"points": [[0, 0], [1, 0], [0, 1]]}', "lacks normals, mu"),
    ('{"points": [[0, 0], [1, 0], [0, 1]], "normals": [[1, 0], [0, 0], [0, 1]], "mu": 0.5}', "normals[1]"),
    ('{"points": [[0, 0], [1, 0], [0, 1]], "normals": [[1, 0], [0, 1], [0, 1]], "mu": -1}', "mu is -1.0"),
    ('{"points": [[0, 0], [1, 0], [0, "one"]], "normals": [[1, 0], [0, 1], [0, 1]], "mu": 1}', "points[2][1]"),
    ('{"points": [[0, 0], [1, 0], [0, NaN]], "normals": [[1, 0], [0, 1], [0, 1]], "mu": 1}', "points[2]"),
])
def test_bad_input_one_line_exit_2(text, needle):
    out = run("check", "-", stdin=text)
    assert out.returncode == 2
    assert out.stdout == ""
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0] and "Traceback" not in out.stderr


def test_missing_file():
    out = run("check", "/nonexistent/grasp.json")
    assert out.returncode == 2 and "cannot read" in out.stderr


def test_help_explains_the_convention():
    top = run("--help")
    sub = run("check", "--help")
    assert top.returncode == 0 and sub.returncode == 0
    for text in (top.stdout, sub.stdout):
        assert "INTO the" in text and "points" in text and "mu" in text


def test_no_exact_answer_is_its_own_exit_status(tmp_path, monkeypatch, capsys):
    # ExactnessLimit is not bad input: exit status 3 and one line, never a traceback
    import closure.cli as C
    from closure.errors import ExactnessLimit

    def limit(*args, **kwargs):
        raise ExactnessLimit("no exact evidence (forced)")

    monkeypatch.setattr(C, "check_once", limit)
    f = tmp_path / "g.json"
    f.write_text('{"points": [[0, 0], [1, 0], [0, 1]], "normals": [[0, 1], [-1, 0], [1, -1]], "mu": 0.5}')
    assert C.main(["check", str(f)]) == 3
    err = capsys.readouterr().err
    assert err == "closure: no exact answer: no exact evidence (forced)\n"
