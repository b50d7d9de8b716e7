"""Case files are read bounded and type-checked: truncated, oversized and forged files give one-line
errors (issue 11, items 2 and 11: "files are data").

On main `load_case` read any size with json.loads, checked only the format string, and replay
failed later with tracebacks (or ran code) on fields of the wrong type.
"""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import closure
from closure.testing.case import MAX_CASE_BYTES, FileError, case_id, load_case, replay

ROOT = Path(__file__).resolve().parent.parent
CASES = sorted((ROOT / "reports" / "cases").glob("*.json"))
GOOD = CASES[0]


def _write(tmp_path, data, name="case.json"):
    p = tmp_path / name
    p.write_bytes(data if isinstance(data, bytes) else json.dumps(data).encode())
    return p


def _case():
    return json.loads(GOOD.read_text())


def _edit(**changes):
    d = _case()
    for path, value in changes.items():
        tgt = d
        keys = path.split("__")
        for k in keys[:-1]:
            tgt = tgt[k]
        tgt[keys[-1]] = value
    return d


def test_the_corpus_and_the_committed_campaign_cases_read():
    paths = CASES + sorted((ROOT / "reports" / "campaigns").glob("*/cases/*.json"))
    assert len(paths) > 100
    for p in paths:
        load_case(p)


@pytest.mark.parametrize("data,needle", [
    (GOOD.read_bytes()[: len(GOOD.read_bytes()) // 2], "not valid JSON"),               # truncated
    (b"", "empty"),
    (b"\xff\xfe{}", "UTF-8"),
    (b"[1, 2]", "format"),
    (b'{"format": "closure-case/1", "note": ' + b"[" * 100_000 + b"]" * 100_000 + b"}", "deeper"),
    (b'{"format": "closure-case/1", "n": ' + b"7" * 5000 + b"}", "digits"),
    (b'{"format": "closure-case/1", "n": NaN}', "NaN"),
    (b" " * (MAX_CASE_BYTES + 1), "larger than"),                                       # oversized
])
def test_unreadable_files(tmp_path, data, needle):
    with pytest.raises(FileError, match=needle):
        load_case(_write(tmp_path, data))


@pytest.mark.parametrize("changes,needle", [
    ({"format": "closure-case/9"}, "format"),
    ({"id": "0123456789abcdef"}, "forged"),
    ({"inputs": [1]}, "inputs must be an object"),
    ({"inputs__mu": ["0.5", "0.5", "0.5"]}, "float.hex"),              # decimal strings: never read as hex
    ({"inputs__mu": [0.5, 0.5, 0.5]}, "float.hex"),
    ({"inputs__mu": ["0x1p-1"]}, "mu must be 3 float.hex"),           # one per contact
    ({"inputs__points": [["0x0p+0"] * 3] * 4}, "normals must be 4 rows"),  # as many normals as points
    ({"inputs__points": [["0x0p+0"] * 3] * 17}, "2 to 16 rows"),
    ({"inputs__normals": [["0x0p+0"] * 3] * 3}, "normals"),            # zero normals: the grasp check's message
    ({"inputs__points": [["0x1p+2000"] * 3] * 3}, "float range"),
    ({"results": {}}, "results"),
    ({"results": []}, "results"),
    ({"results": {"check": {"verdict": "MAYBE"}}}, "verdict"),
    ({"results": {"check": "FORCE_CLOSURE"}}, "verdict"),
    ({"results": {"check": {"verdict": "EQUILIBRIUM", "margin": "1"}}}, "margin"),
    ({"results": {"check": {"verdict": "EQUILIBRIUM", "certified": 1}}}, "certified"),
    ({"results": {"x" * 300: {"verdict": "EQUILIBRIUM"}}}, "method name"),
    ({"results": {"\x1b[2Jcheck": {"verdict": "EQUILIBRIUM"}}}, "method name"),  # printed by replay
    ({"truth": 3}, "truth"),
    ({"note": ["x"]}, "note"),
    ({"generator": "x"}, "generator"),
])
def test_forged_fields(tmp_path, changes, needle):
    with pytest.raises(FileError, match=needle):
        load_case(_write(tmp_path, _edit(**changes)))


def test_replay_command_one_line_errors(tmp_path):
    bad = _write(tmp_path, _edit(id="0123456789abcdef"))
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    r = subprocess.run([sys.executable, "-m", "closure", "replay", str(bad)], env=env, cwd=ROOT,
                       capture_output=True, text=True)
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1 and "Traceback" not in r.stderr


def test_an_edited_verdict_is_still_a_case():
    # results are not part of the id: a changed verdict is what replay is for
    d = _case()
    m = "check" if "check" in d["results"] else "exact"
    d["results"][m]["verdict"] = "NO_EQUILIBRIUM" if d["results"][m]["verdict"] != "NO_EQUILIBRIUM" else "EQUILIBRIUM"
    assert m in replay(d)


@settings(max_examples=150, deadline=None)
@given(st.data())
def test_mutated_files_load_or_fail_in_one_line(tmp_path_factory, data):
    raw = bytearray(GOOD.read_bytes())
    for _ in range(data.draw(st.integers(1, 4))):
        i = data.draw(st.integers(0, len(raw) - 1))
        op = data.draw(st.sampled_from(["flip", "cut", "dup"]))
        if op == "flip":
            raw[i] = data.draw(st.sampled_from(b'{}[]",:0123456789.-eE x\\'))
        elif op == "cut":
            raw = raw[:i]
            break
        else:
            raw[i:i] = raw[i:i + data.draw(st.integers(1, 50))]
    p = tmp_path_factory.mktemp("m") / "case.json"
    p.write_bytes(bytes(raw))
    try:
        case = load_case(p)
    except FileError as exc:
        assert "\n" not in str(exc)
        return
    assert case["id"] == case_id(closure.contact.as_grasp(*closure.testing.case.inputs(case)))
