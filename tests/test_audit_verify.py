"""closure verify: an audit's certificates.jsonl re-checked against its grasps file by closure.verify
alone; every kind of tampering is a failing row, malformed input is bounded (docs/design.md, section
"Auditing")."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest

import closure
from closure import cli as C
from closure.audit import verify_file as VF
from tests.test_architecture import GRASPS


def _rows():
    """Mixed 2-D and 3-D rows with string ids: every verdict, random rows and one invalid row."""
    rows = [{"points": p, "normals": n, "mu": m, "id": f"special-{k}"} for k, (p, n, m) in enumerate(GRASPS)]
    rng = np.random.default_rng(3)
    for k in range(24):
        d = 2 + k % 2
        P = rng.normal(size=(3, d))
        N = P.mean(axis=0) - P if k % 3 == 0 else rng.normal(size=(3, d))
        rows.append({"points": P.tolist(), "normals": N.tolist(), "mu": float(rng.choice([0.2, 0.6])), "id": f"r{k}"})
    rows.append({"points": [[0, 0, 0]] * 3, "normals": [[1, 0, 0]] * 3, "mu": -1.0, "id": "bad"})
    return rows


@pytest.fixture(scope="module")
def audited(tmp_path_factory):
    d = tmp_path_factory.mktemp("audit")
    rows = _rows()
    g = d / "g.jsonl"
    g.write_text("".join(json.dumps(r) + "\n" for r in rows))
    assert C.main(["audit", str(g), "--out", str(d / "out"), "--quiet", "--certificates"]) == 0
    certs = (d / "out" / "certificates.jsonl").read_text().splitlines()
    verdicts = {json.loads(x)["verdict"] for x in certs}
    assert verdicts == {"FORCE_CLOSURE", "EQUILIBRIUM", "NO_EQUILIBRIUM", "INVALID"}
    return g, d / "out" / "certificates.jsonl", certs, rows


def run(capsys, grasps, certs, *extra):
    rc = C.main(["verify", str(grasps), str(certs), *extra])
    out = capsys.readouterr()
    return rc, out.out, out.err


def fails(out):
    return [x for x in out.splitlines() if x.startswith("FAIL")]


def test_every_line_of_an_audit_is_accepted_with_one_and_two_jobs(audited, capsys):
    g, c, certs, rows = audited
    rc, out, _ = run(capsys, g, c, "--jobs", "1")
    assert rc == 0 and not fails(out)
    assert f"{len(rows)} rows, {len(rows)} certificate lines: {len(rows)} rows accepted, 0 failures" in out
    rc2, out2, _ = run(capsys, g, c, "--jobs", "2")
    assert (rc2, out2) == (rc, out)


def test_the_same_in_npz_and_2d(tmp_path, capsys):
    from tests.test_audit import grasps

    P, Nn, mu = grasps(seed=8, n=30)
    # quality scores as claims: the audit needs --claimed-threshold, verify reads no claims at all
    np.savez(tmp_path / "g.npz", points=P, normals=Nn, mu=mu, ids=np.arange(30) * 7, claimed=np.linspace(0, 1, 30))
    assert C.main(["audit", str(tmp_path / "g.npz"), "--out", str(tmp_path / "o"), "--quiet", "--certificates",
                   "--claimed-threshold", "0.5"]) == 0
    rc, out, _ = run(capsys, tmp_path / "g.npz", tmp_path / "o" / "certificates.jsonl", "--jobs", "1")
    assert rc == 0 and "30 rows accepted, 0 failures" in out
    rng = np.random.default_rng(9)
    P2, N2 = rng.normal(size=(20, 3, 2)), rng.normal(size=(20, 3, 2))
    np.savez(tmp_path / "h.npz", points=P2, normals=N2, mu=0.4)
    assert C.main(["audit", str(tmp_path / "h.npz"), "--out", str(tmp_path / "p"), "--quiet", "--certificates"]) == 0
    rc, out, _ = run(capsys, tmp_path / "h.npz", tmp_path / "p" / "certificates.jsonl", "--jobs", "1")
    assert rc == 0 and "20 rows accepted" in out
    # the wrong grasps file: another file's certificates
    rc, out, _ = run(capsys, tmp_path / "g.npz", tmp_path / "p" / "certificates.jsonl", "--jobs", "1")
    assert rc == 1 and len(fails(out)) >= 20


def _tamper(certs, k, fn):
    out = list(certs)
    obj = json.loads(out[k])
    fn(obj)
    out[k] = json.dumps(obj)
    return out


def _number_changed(obj):
    cert = obj["certificate"]
    text = json.dumps(cert)
    import re

    m = re.search(r'"(-?[1-9][0-9]*)(/[0-9]+)?"', text)
    assert m, text[:200]
    obj["certificate"] = json.loads(text[:m.start(1)] + str(int(m.group(1)) + 1) + text[m.end(1):])


def _wrench_negated(obj):
    w = obj["certificate"]["wrench"]
    for key in ("force", "torque"):
        w[key] = [x if x == "0" else (x[1:] if x.startswith("-") else "-" + x) for x in w[key]]
    assert any(x != "0" for x in w["force"] + w["torque"])


def test_tampering_is_a_failing_row(audited, tmp_path, capsys):
    g, _, certs, rows = audited
    fc = next(k for k, x in enumerate(certs) if json.loads(x)["verdict"] == "FORCE_CLOSURE")
    ne = next(k for k, x in enumerate(certs) if json.loads(x)["verdict"] == "NO_EQUILIBRIUM")
    eq = next(k for k, x in enumerate(certs) if json.loads(x)["verdict"] == "EQUILIBRIUM")
    bad = next(k for k, x in enumerate(certs) if json.loads(x)["verdict"] == "INVALID")
    cases = {
        "number": (_tamper(certs, fc, _number_changed), fc, "certificate rejected"),
        # a strictly separating wrench keeps an open neighbourhood (one numerator + 1 may still separate):
        # the opposite wrench never does
        "number-ne": (_tamper(certs, ne, _wrench_negated), ne, "certificate rejected"),
        "swapped verdict": (_tamper(certs, eq, lambda o: o.update(verdict="FORCE_CLOSURE")), eq, "verdict disagrees"),
        "swapped both": (_tamper(certs, ne, lambda o: (o.update(verdict="FORCE_CLOSURE"),
                                                       o["certificate"].update(verdict="FORCE_CLOSURE"))),
                         ne, "certificate rejected"),
        "deleted": (certs[:fc] + certs[fc + 1:], fc, "line missing"),
        "duplicated": (certs[:fc + 1] + certs[fc:], fc, "duplicate or out-of-order"),
        "other id": (_tamper(certs, fc, lambda o: o.update(id=rows[fc + 1]["id"])), fc, "id mismatch"),
        "int id": (_tamper(certs, fc, lambda o: o.update(id=fc)), fc, "id mismatch"),
        "invalid certified": (_tamper(certs, bad, lambda o: o.update(verdict="FORCE_CLOSURE",
                                                                    certificate=json.loads(certs[fc])["certificate"])),
                              bad, "INVALID grasp with a certificate"),
        "no certificate": (_tamper(certs, fc, lambda o: o.update(verdict="INVALID", certificate=None)), fc,
                           "no certificate"),
        "extra key": (_tamper(certs, fc, lambda o: o.update(note="x")), fc, "malformed line"),
        "swapped lines": (certs[:fc] + [certs[fc + 1], certs[fc]] + certs[fc + 2:], fc, "line missing"),
    }
    for name, (lines, row, words) in cases.items():
        f = tmp_path / "t.jsonl"
        f.write_text("\n".join(lines) + "\n")
        rc, out, err = run(capsys, g, f, "--jobs", "1", "--out", str(tmp_path / "fails.jsonl"))
        assert rc == 1, (name, out, err)
        got = fails(out)
        assert any(x.startswith(f"FAIL row {row} ") and words in x for x in got), (name, got)
        recorded = [json.loads(x) for x in open(tmp_path / "fails.jsonl")]
        assert len(recorded) == len(got) and any(r["row"] == row and words in r["why"] for r in recorded)


def test_truncated_oversized_and_deep_lines(audited, tmp_path, capsys, monkeypatch):
    g, c, certs, rows = audited
    data = c.read_bytes()
    f = tmp_path / "t.jsonl"
    f.write_bytes(data[: len(data) // 2])  # cut inside a line
    rc, out, _ = run(capsys, g, f, "--jobs", "1")
    cut = data[: len(data) // 2].count(b"\n")
    assert rc == 1 and f"FAIL row {cut} " in out and "malformed line" in out
    assert f"FAIL row {len(rows) - 1} " in out and "line missing" in out
    # a line longer than any certificate can be is skipped, not read
    monkeypatch.setattr(VF, "MAX_CERT_LINE", 5000)
    long = json.dumps({"row": 2, "id": rows[2]["id"], "verdict": "NO_EQUILIBRIUM",
                       "certificate": {"pad": "1" * 20000}})
    f.write_text("\n".join(certs[:2] + [long] + certs[3:]) + "\n")
    rc, out, _ = run(capsys, g, f, "--jobs", "1")
    assert rc == 1 and fails(out) == [x for x in fails(out) if x.startswith("FAIL row 2 ")]
    assert "longer than 5000 bytes" in out
    monkeypatch.undo()
    # forged deep JSON: measured by a linear scan before json.loads, at any depth
    deep = '{"row": 3, "id": %s, "verdict": "FORCE_CLOSURE", "certificate": %s}' % (
        json.dumps(rows[3]["id"]), "[" * 100000 + "]" * 100000)
    f.write_text("\n".join(certs[:3] + [deep] + certs[4:]) + "\n")
    rc, out, err = run(capsys, g, f, "--jobs", "1")
    assert rc == 1 and "Traceback" not in err and len(fails(out)) == 1
    assert fails(out)[0].startswith("FAIL row 3 ") and "deeper than" in out
    # a line that is not an object of a row
    f.write_text("\n".join(certs[:3] + ["[1, 2]", "garbage"] + certs[3:]) + "\n")
    rc, out, _ = run(capsys, g, f, "--jobs", "1")
    assert rc == 1 and len(fails(out)) == 2 and all("FAIL row ?" in x for x in fails(out))


def test_bad_files_and_arguments_are_one_line_errors(audited, tmp_path, capsys):
    g, c, _, _ = audited
    for args, words in [
        ([str(tmp_path / "missing.npz"), str(c)], "cannot read"),
        ([str(g), str(tmp_path / "missing.jsonl")], "cannot read"),
        ([str(g), str(tmp_path)], "not a regular file"),
        ([str(tmp_path / "x.txt"), str(c)], "unknown format"),
        ([str(g), str(c), "--jobs", "0"], "--jobs"),
    ]:
        (tmp_path / "x.txt").write_text("x")
        rc, out, err = run(capsys, *args)
        assert rc == 2 and err.startswith("closure: error: ") and err.count("\n") == 1 and words in err, (args, err)
    f = tmp_path / "bin.jsonl"
    f.write_bytes(b"\x89PNG\r\n\x1a\n\0\0")
    rc, _, err = run(capsys, g, f)
    assert rc == 2 and "not UTF-8" in err and err.count("\n") == 1


def test_the_help_says_only_closure_verify_decides(capsys):
    with pytest.raises(SystemExit):
        C.main(["verify", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "closure.verify" in text and "imports nothing from closure's decision code" in text
    assert "closure.verify" in open(os.path.join(os.path.dirname(closure.__file__), "..", "docs", "design.md")).read()


@pytest.mark.parametrize("jobs", ["1", "2"])
def test_a_real_sigint_exits_130_without_a_traceback(audited, jobs):
    import subprocess
    import sys

    g, c, _, _ = audited
    root = os.path.dirname(os.path.dirname(os.path.abspath(closure.__file__)))
    # the parent signals itself while it hands out the fifth batch (one line a batch), workers busy
    script = f"""
import os, signal, sys
sys.path.insert(0, {root!r})
from closure import cli
from closure.audit import verify_file as VF
VF.BATCH_LINES = 1
real = VF._batches
def batches(*a):
    for k, b in enumerate(real(*a)):
        if k == 5:
            os.kill(os.getpid(), signal.SIGINT)
        yield b
VF._batches = batches
if __name__ == "__main__":
    sys.exit(cli.main(["verify", {str(g)!r}, {str(c)!r}, "--jobs", {jobs!r}]))
"""
    path = os.path.join(os.path.dirname(str(c)), f"sigint_{jobs}.py")
    with open(path, "w") as fh:
        fh.write(script)
    p = subprocess.run([sys.executable, path], capture_output=True, text=True, timeout=300)
    assert p.returncode == 130, (p.stdout, p.stderr)
    assert "interrupted after" in p.stderr and "Traceback" not in p.stderr


def test_one_and_two_jobs_print_the_same_failures(audited, tmp_path, capsys):
    g, _, certs, rows = audited
    lines = list(certs)
    lines[2] = lines[2].replace('"id": ', '"id": 1', 1) if '"id": "' not in lines[2] else lines[2].replace(
        '"id": "', '"id": "x', 1)
    del lines[5]
    lines.insert(9, lines[9])
    lines[-1] = lines[-1][:40]
    f = tmp_path / "t.jsonl"
    f.write_text("\n".join(lines) + "\n")
    one = run(capsys, g, f, "--jobs", "1")
    two = run(capsys, g, f, "--jobs", "2")
    assert one[0] == two[0] == 1 and one[1] == two[1] and len(fails(one[1])) == 4
