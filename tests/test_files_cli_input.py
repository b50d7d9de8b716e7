"""The command's inputs and outputs: exact numbers, bounded files, one-line errors (issue 11, item 11).

On main `"mu": "0.5"` was read with float.fromhex as 0.3125 (and flipped the verdict); an int mu of
10^400, a 5,000-digit literal, 100k-deep nesting, "0x1p+2000", --out naming a file, a read-only
or full disk and stdout to /dev/full gave tracebacks; `closure --version` did not exist; tqdm wrote
progress bars into non-terminal stderr. The rule now: a string in a grasp file must be a float.hex
number ("0x..."), denoting a float exactly; decimal numbers are JSON numbers.
"""

import errno
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import closure
from closure.cli import main

ROOT = Path(__file__).resolve().parent.parent
EXAMPLE = ROOT / "examples" / "cube-three-fingers.json"
# equilibrium at mu = 0.5 exactly (edges of the cones meet); with mu = 0.3125 no equilibrium
BASE = {"points": [[0, 0], [1, 0], [0, 1]], "normals": [[1, 1], [-1, 1], [1, -2]]}


def run(*args, stdin=None, stdout=subprocess.PIPE):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.run([sys.executable, "-m", "closure", *args], input=stdin, stdout=stdout,
                          stderr=subprocess.PIPE, text=True, env=env, cwd=ROOT)


def one_line_error(r, needle):
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in r.stderr, r.stderr
    assert needle in lines[0], lines[0]


def test_decimal_strings_are_refused_not_read_as_hex():
    r = run("check", "-", stdin=json.dumps({**BASE, "mu": "0.5"}))
    one_line_error(r, "float.hex")
    assert r.stdout == ""
    # the same grasp with the number written as a number, or as an exact float.hex string
    a = run("check", "-", "--compact", stdin=json.dumps({**BASE, "mu": 0.5}))
    b = run("check", "-", "--compact", stdin=json.dumps({**BASE, "mu": (0.5).hex()}))
    assert json.loads(a.stdout)["verdict"] == json.loads(b.stdout)["verdict"] == \
        closure.check(BASE["points"], BASE["normals"], 0.5).verdict.name


@pytest.mark.parametrize("mu,needle", [
    ("10" + "0" * 399, "digits"),            # an int mu of 10^400
    ("1" * 5000, "digits"),                  # a 5,000-digit literal
    (str(2 ** 53 + 1), "beyond 2^53"),       # not exactly a float
    ('"0x1p+2000"', "beyond the float range"),
    ('"0x1.00000000000001p+0"', "not exactly a float"),
    ('"0x1p-1080"', "not exactly a float"),  # rounds to zero
    ('"inf"', "float.hex"),
    ("true", "give a number"),
    ("null", "give a number"),
    ('{"a": 1}', "give a number"),
])
def test_numbers_that_are_not_exact_floats_are_one_line_errors(mu, needle):
    text = '{"points": [[0, 0], [1, 0], [0, 1]], "normals": [[1, 1], [-1, 1], [1, -2]], "mu": ' + mu + "}"
    one_line_error(run("check", "-", stdin=text), needle)


def test_deep_nesting_and_big_files_are_one_line_errors(tmp_path):
    one_line_error(run("check", "-", stdin='{"points": ' + "[" * 100_000 + "]" * 100_000 + "}"), "deeper")
    big = tmp_path / "big.json"
    big.write_text(json.dumps({**BASE, "mu": 0.5, "pad": "x" * (2 << 20)}))
    one_line_error(run("check", str(big)), "larger than")
    one_line_error(run("check", "/dev/zero"), "not a regular file")  # never ends: refused before reading
    one_line_error(run("check", str(tmp_path)), "not a regular file")


def test_stdout_to_a_full_disk():
    with open("/dev/full", "w") as full:
        for args in (["check", str(EXAMPLE)], ["--version"], ["check", "--help"]):
            one_line_error(run(*args, stdout=full), "No space left on device")


def test_version():
    r = run("--version")
    assert r.returncode == 0 and r.stdout.strip() == f"closure {closure.__version__}"


def test_out_naming_a_file(tmp_path):
    f = tmp_path / "f"
    f.write_text("mine")
    one_line_error(run("fuzz", "--out", str(f), "--n", "4", "--quiet"), "is a file")
    assert f.read_text() == "mine"


def _fail_with(err):
    def boom(*a, **k):
        raise OSError(err, os.strerror(err))  # as write() and fsync() raise it: no file name
    return boom


@pytest.mark.parametrize("err", [errno.EROFS, errno.ENOSPC, errno.EACCES])
def test_read_only_or_full_disk_is_one_line(tmp_path, capsys, monkeypatch, err):
    # root ignores file modes, so the failing file system is simulated where the campaign writes
    args = ["fuzz", "--n", "4", "--families", "random-2d", "--methods", "check", "--jobs", "1", "--quiet"]
    monkeypatch.setattr(os, "replace", _fail_with(err))  # campaign.json, written atomically
    assert main([*args, "--out", str(tmp_path / "a")]) == 2
    e = capsys.readouterr().err.strip().splitlines()
    assert len(e) == 1 and os.strerror(err) in e[0] and "campaign.json" in e[0]
    monkeypatch.undo()
    monkeypatch.setattr(os, "fsync", _fail_with(err))  # the log's append
    assert main([*args, "--out", str(tmp_path / "b")]) == 2
    e = capsys.readouterr().err.strip().splitlines()
    assert len(e) == 1 and os.strerror(err) in e[0] and str(tmp_path / "b") in e[0]


def test_full_disk_for_json_reports(tmp_path):
    one_line_error(run("paper", "--n", "2", "--oracle-n", "0", "--experiments", "cube", "--quiet",
                       "--json", "/dev/full"), "No space left on device")


def test_no_progress_bar_into_a_file(tmp_path):
    # stderr is a pipe here, as in CI or `2> log`: no bar text, only the one summary line on stdout
    r = run("fuzz", "--n", "6", "--families", "random-2d", "--methods", "check", "--jobs", "1",
            "--out", str(tmp_path / "c"))
    assert r.returncode == 0, r.stderr
    assert r.stderr == "" and "case/s" not in r.stderr and "\r" not in r.stderr
    assert "real disagreements: 0 certified" in r.stdout
