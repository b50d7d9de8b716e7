"""closure audit: verdicts equal check_batch's row for row in every format, the confusion table and
miscall lists, claims of every kind, bad rows and malformed files, case files that replay, and
certificates that closure.verify accepts (docs/design.md, section "Auditing")."""

from __future__ import annotations

import csv
import json
import os

import numpy as np
import pytest

import closure
from closure import cli as C
from closure.audit import run as audit_run

N = 240
BAD = {5: "points", 7: "normals", 9: "mu"}


def grasps(seed=0, n=N):
    rng = np.random.default_rng(seed)
    P = rng.normal(size=(n, 3, 3))
    Nn = rng.normal(size=(n, 3, 3))
    # force-closure-friendly rows: normals pointing to the centroid, wide cones
    Nn[::4] = P[::4].mean(axis=1, keepdims=True) - P[::4]
    mu = rng.choice([0.2, 0.5, 1.0], size=n)
    if n > 20:
        P[20, 1] = P[20, 0] + 0.5 * (P[20, 2] - P[20, 0])  # collinear contacts: the exact path
    P[5, 0, 0] = np.nan
    Nn[7, 1] = 0.0
    mu[9] = -1.0
    return P, Nn, mu


def truth(P, Nn, mu):
    return closure.check_batch(P, Nn, mu, on_invalid="code", return_filter=True)


def flip_claims(codes, seed=1):
    """Bool claims: the certified FC-ness, wrong on a few rows."""
    rng = np.random.default_rng(seed)
    claimed = codes == 2
    flip = rng.random(len(codes)) < 0.15
    return claimed ^ flip


def write(fmt, path, P, Nn, mu, claimed=None, ids=None, claim_name="claimed"):
    if fmt in ("npz", "npz-compressed"):
        arrays = {"points": P, "normals": Nn, "mu": mu}
        if claimed is not None:
            arrays[claim_name] = np.asarray(claimed)
        if ids is not None:
            arrays["ids"] = np.asarray(ids)
        (np.savez_compressed if fmt == "npz-compressed" else np.savez)(path, **arrays)
    elif fmt == "npy":
        fields = [("points", "f8", (3, 3)), ("normals", "f8", (3, 3)), ("mu", "f8")]
        if claimed is not None:
            fields.append((claim_name, np.asarray(claimed).dtype))
        if ids is not None:
            fields.append(("ids", np.asarray(ids).dtype))
        a = np.zeros(len(P), dtype=fields)
        a["points"], a["normals"], a["mu"] = P, Nn, mu
        if claimed is not None:
            a[claim_name] = claimed
        if ids is not None:
            a["ids"] = ids
        np.save(path, a)
    elif fmt == "jsonl":
        with open(path, "w") as fh:
            for k in range(len(P)):
                obj = {"points": P[k].tolist(), "normals": Nn[k].tolist(), "mu": float(mu[k])}
                if claimed is not None:
                    c = claimed[k]
                    obj[claim_name] = c.item() if hasattr(c, "item") else c
                if ids is not None:
                    obj["id"] = ids[k]
                fh.write(json.dumps(obj) + "\n")
    elif fmt == "csv":
        cols = [f"{w}{i}{a}" for w in "pn" for i in range(3) for a in "xyz"] + ["mu"]
        with open(path, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(cols + ([claim_name] if claimed is not None else []) + (["id"] if ids is not None else []))
            for k in range(len(P)):
                row = [repr(float(x)) for x in [*P[k].ravel(), *Nn[k].ravel(), mu[k]]]
                if claimed is not None:
                    c = claimed[k]
                    row.append(str(c.item() if hasattr(c, "item") else c).lower() if isinstance(c, (bool, np.bool_))
                               else str(c))
                if ids is not None:
                    row.append(str(ids[k]))
                w.writerow(row)
    return str(path)


EXT = {"npz": "npz", "npz-compressed": "npz", "npy": "npy", "jsonl": "jsonl", "csv": "csv"}


def audit_cli(path, out, *extra):
    return C.main(["audit", str(path), "--out", str(out), "--quiet", *extra])


def summary(out):
    with open(os.path.join(out, "summary.json")) as fh:
        return json.load(fh)


def lines(path):
    with open(path) as fh:
        return [json.loads(x) for x in fh]


@pytest.fixture(scope="module")
def data():
    P, Nn, mu = grasps()
    codes, decided = truth(P, Nn, mu)
    return P, Nn, mu, codes, decided, flip_claims(codes)


def hand_table(claims_fc, codes):
    """claimed (FC / not FC) x certified, counted by hand."""
    out = {}
    for c, v in zip(claims_fc.tolist(), codes.tolist()):
        key = ("FC" if c else "not FC", {2: "FORCE_CLOSURE", 1: "EQUILIBRIUM", 0: "NO_EQUILIBRIUM", -2: "INVALID"}[v])
        out[key] = out.get(key, 0) + 1
    return out


@pytest.mark.parametrize("fmt", list(EXT))
def test_every_format_gives_check_batch_verdicts_and_the_hand_table(tmp_path, data, capsys, fmt):
    P, Nn, mu, codes, decided, claimed = data
    ids = [f"g{k}" for k in range(N)]
    f = write(fmt, tmp_path / f"grasps.{EXT[fmt]}", P, Nn, mu, claimed, ids)
    out = tmp_path / "out"
    assert audit_cli(f, out, "--chunk", "64") == 0
    v = np.load(out / "verdicts.npy", allow_pickle=False)
    assert v.dtype == np.int8 and np.array_equal(v, codes)
    vl = lines(out / "verdicts.jsonl")
    assert [x["row"] for x in vl] == list(range(N))
    assert [x["id"] for x in vl] == ids
    assert [x["filter"] for x in vl] == decided.tolist()
    s = summary(out)
    assert s["rows"] == N and s["complete"] and s["input_format"] == fmt.split("-")[0]
    table = {(a, b): s["confusion"]["counts"][i][j] for i, a in enumerate(s["confusion"]["claimed"])
             for j, b in enumerate(s["confusion"]["certified"]) if s["confusion"]["counts"][i][j]}
    assert table == hand_table(claimed, codes)
    valid = codes >= 0
    false_fc = np.flatnonzero(claimed & valid & (codes != 2)).tolist()
    missed = np.flatnonzero(~claimed & (codes == 2)).tolist()
    eq = np.flatnonzero(claimed & (codes == 1)).tolist()
    m = s["miscalled"]
    assert m["false_force_closure"]["rows"] == false_fc and m["missed_force_closure"]["rows"] == missed
    assert m["equilibrium_claimed_force_closure"]["rows"] == eq
    assert m["false_force_closure"]["ids"] == [ids[k] for k in false_fc]
    assert m["all"]["rows"] == sorted(false_fc + missed)
    assert sorted(x["row"] for x in lines(out / "invalid.jsonl")) == sorted(BAD)
    assert "closure audit: 240 grasps" in capsys.readouterr().out


def test_bad_rows_go_to_invalid_jsonl_with_their_reason_and_the_rest_is_decided(tmp_path, data):
    P, Nn, mu, codes, _, _ = data
    out = tmp_path / "out"
    assert audit_cli(write("jsonl", tmp_path / "g.jsonl", P, Nn, mu), out) == 0
    bad = {x["row"]: x["reason"] for x in lines(out / "invalid.jsonl")}
    assert set(bad) == set(BAD)
    for row, word in BAD.items():
        assert bad[row].startswith(word), bad[row]
    v = np.load(out / "verdicts.npy")
    assert (v[[k for k in range(N) if k not in BAD]] >= 0).all()
    s = summary(out)
    assert s["counts"]["INVALID"] == 3 and s["invalid"] == 3 and s["claims"]["rows_with_claim"] == 0


def test_jsonl_rows_with_words_for_numbers_are_invalid_not_fatal(tmp_path):
    P, Nn, mu = grasps(n=12)
    f = tmp_path / "g.jsonl"
    write("jsonl", f, P, Nn, mu)
    text = f.read_text().splitlines()
    obj = json.loads(text[1])
    obj["points"][0][0] = "zero"
    text[1] = json.dumps(obj)
    obj = json.loads(text[2])
    obj["normals"] = obj["normals"][:2]  # a ragged grasp
    text[2] = json.dumps(obj)
    f.write_text("\n".join(text) + "\n")
    out = tmp_path / "out"
    assert audit_cli(f, out) == 0
    bad = {x["row"]: x["reason"] for x in lines(out / "invalid.jsonl")}
    assert set(bad) == {1, 2, *BAD} and "float.hex" in bad[1] and "normals" in bad[2]


@pytest.mark.parametrize("kind", ["bool", "names", "codes", "scores"])
def test_claims_as_bools_names_codes_and_scores(tmp_path, data, kind):
    P, Nn, mu, codes, _, _ = data
    rng = np.random.default_rng(3)
    wrong = rng.random(N) < 0.2
    cert = np.where(codes < 0, 0, codes)
    if kind == "bool":
        claimed, fc = (cert == 2) ^ wrong, (cert == 2) ^ wrong
        args, fmt = [], "npz"
    elif kind in ("names", "codes"):
        cl = np.where(wrong, (cert + 1) % 3, cert).astype(np.int64)
        names = np.array(["NO_EQUILIBRIUM", "EQUILIBRIUM", "FORCE_CLOSURE"])
        claimed = names[cl].tolist() if kind == "names" else cl
        fc = cl == 2
        args, fmt = [], "jsonl" if kind == "names" else "npz"
    else:
        score = np.where((cert == 2) ^ wrong, 0.9, 0.1) + rng.uniform(-0.05, 0.05, N)
        claimed, fc = score, score > 0.5
        args, fmt = ["--claimed-threshold", "0.5", "--claimed", "quality"], "csv"
    f = write(fmt, tmp_path / f"g.{fmt}", P, Nn, mu, claimed,
              claim_name="quality" if kind == "scores" else "claimed")
    out = tmp_path / "out"
    assert audit_cli(f, out, *args) == 0
    m = summary(out)["miscalled"]
    valid = codes >= 0
    assert m["false_force_closure"]["rows"] == np.flatnonzero(fc & valid & (codes != 2)).tolist()
    assert m["missed_force_closure"]["rows"] == np.flatnonzero(~fc & valid & (codes == 2)).tolist()
    if kind in ("names", "codes"):
        cl_ = np.asarray(cl)
        wv = np.isin(cl_, (0, 1)) & np.isin(codes, (0, 1)) & (cl_ != codes)
        assert m["wrong_verdict"]["rows"] == np.flatnonzero(wv).tolist()
        assert summary(out)["confusion"]["claimed"] == ["FORCE_CLOSURE", "EQUILIBRIUM", "NO_EQUILIBRIUM"]


def test_fail_on_miscall_exit_status(tmp_path, data):
    P, Nn, mu, codes, _, claimed = data
    f = write("npz", tmp_path / "g.npz", P, Nn, mu, claimed)
    assert audit_cli(f, tmp_path / "a", "--fail-on-miscall") == 1
    assert audit_cli(f, tmp_path / "b") == 0
    right = write("npz", tmp_path / "r.npz", P, Nn, mu, codes == 2)
    assert audit_cli(right, tmp_path / "c", "--fail-on-miscall") == 0


def test_case_files_replay_and_are_deduplicated(tmp_path, data, capsys):
    P, Nn, mu, codes, _, claimed = data
    P2, N2, mu2 = np.concatenate([P, P[:40]]), np.concatenate([Nn, Nn[:40]]), np.concatenate([mu, mu[:40]])
    cl2 = np.concatenate([claimed, claimed[:40]])
    f = write("npz", tmp_path / "g.npz", P2, N2, mu2, cl2)
    out = tmp_path / "out"
    assert audit_cli(f, out, "--max-cases", "1000") == 0
    s = summary(out)
    files = sorted(os.listdir(out / "cases"))
    distinct = {x["case"] for x in s["cases"]}
    assert len(files) == len(distinct) == s["cases_written"]
    assert len(s["cases"]) == s["miscalled"]["all"]["count"] > len(files)  # repeats share one file
    capsys.readouterr()
    assert C.main(["replay", *[str(out / "cases" / x) for x in files]]) == 0
    assert "CHANGED" not in capsys.readouterr().out
    assert audit_cli(f, tmp_path / "few", "--max-cases", "3") == 0
    assert len(os.listdir(tmp_path / "few" / "cases")) == 3


def test_certificates_jsonl_verifies_line_by_line(tmp_path):
    P, Nn, mu = grasps(seed=4, n=40)
    f = write("csv", tmp_path / "g.csv", P, Nn, mu)
    out = tmp_path / "out"
    assert audit_cli(f, out, "--certificates") == 0
    certs = lines(out / "certificates.jsonl")
    assert [c["row"] for c in certs] == list(range(40))
    codes = np.load(out / "verdicts.npy")
    for c in certs:
        k = c["row"]
        if codes[k] == closure.INVALID:
            assert c["certificate"] is None and c["verdict"] == "INVALID"
            continue
        assert c["verdict"] == closure.Verdict(int(codes[k])).name
        assert closure.verify(P[k], Nn[k], mu[k], c["certificate"]), k


def one_line_error(capsys, rc, *words):
    err = capsys.readouterr().err
    assert rc == 2 and err.startswith("closure: error: ") and err.count("\n") == 1, err
    for w in words:
        assert w in err, err


def test_malformed_files_are_one_line_errors(tmp_path, capsys):
    P, Nn, mu = grasps(n=20)
    out = tmp_path / "out"
    f = write("npy", tmp_path / "g.npy", P, Nn, mu)
    data = open(f, "rb").read()
    open(f, "wb").write(data[:-100])
    one_line_error(capsys, audit_cli(f, out), "truncated")
    f = write("npz", tmp_path / "g.npz", P, Nn, mu)
    open(f, "wb").write(open(f, "rb").read()[:-300])
    one_line_error(capsys, audit_cli(f, out), "g.npz")
    f = tmp_path / "bin.jsonl"
    f.write_bytes(b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR")
    one_line_error(capsys, audit_cli(f, out), "line 1 is not UTF-8 text")
    f = tmp_path / "empty.jsonl"
    f.write_bytes(b"")
    one_line_error(capsys, audit_cli(f, out), "no line that is a JSON object", "empty")
    f = write("csv", tmp_path / "g.csv", P, Nn, mu)
    text = open(f).read().splitlines()
    text[0] = text[0].replace("n1y", "n1_y")
    open(f, "w").write("\n".join(text) + "\n")
    one_line_error(capsys, audit_cli(f, out), "no column n1y")
    f = tmp_path / "big.jsonl"
    f.write_text('{"points": [' + " " * 70000 + "]}\n")
    one_line_error(capsys, audit_cli(f, out), "no line that is a JSON object")
    f = tmp_path / "h.csv"
    f.write_text("a,b\n1,2\n")
    one_line_error(capsys, audit_cli(f, out), "no column p0x")
    f = write("npz", tmp_path / "c.npz", P, Nn, mu)
    one_line_error(capsys, audit_cli(f, out, "--claimed", "score"), "score")
    f = write("npz", tmp_path / "s.npz", P, Nn, mu, np.linspace(0, 1, 20))
    one_line_error(capsys, audit_cli(f, out), "--claimed-threshold")
    bad = tmp_path / "g.txt"
    bad.write_text("x")
    one_line_error(capsys, audit_cli(bad, out), "unknown format")


def test_object_arrays_are_never_unpickled(tmp_path, capsys):
    f = tmp_path / "o.npz"
    np.savez(f, points=np.zeros((1, 3, 3)), normals=np.ones((1, 3, 3)), mu=np.array([object()], dtype=object))
    one_line_error(capsys, audit_cli(f, tmp_path / "out"), "never unpickles")


def test_ctrl_c_leaves_the_rows_done_consistent(tmp_path, data, monkeypatch, capsys):
    P, Nn, mu, codes, _, claimed = data
    f = write("npz", tmp_path / "g.npz", P, Nn, mu, claimed)
    real, calls = audit_run.decide_chunk, []

    def interrupted(chunk, **kw):
        calls.append(chunk.start)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return real(chunk, **kw)

    monkeypatch.setattr(audit_run, "decide_chunk", interrupted)
    out = tmp_path / "out"
    assert audit_cli(f, out, "--chunk", "50", "--certificates") == 130
    s = summary(out)
    assert not s["complete"] and s["rows"] == 100
    assert np.array_equal(np.load(out / "verdicts.npy"), codes[:100])
    assert len(lines(out / "verdicts.jsonl")) == 100 and len(lines(out / "certificates.jsonl")) == 100
    assert "interrupted after 100 rows" in capsys.readouterr().err


def test_the_python_api(data):
    P, Nn, mu, codes, decided, claimed = data
    r = closure.audit(P, Nn, mu, claimed, chunk=100)
    assert "audit" in closure.__all__ and "AuditReport" in closure.__all__
    assert isinstance(r, closure.AuditReport)
    assert np.array_equal(r.verdicts, codes) and np.array_equal(r.decided, decided)
    assert r.counts["INVALID"] == 3 and sorted(x[0] for x in r.invalid) == sorted(BAD)
    assert r.to_dict()["miscalled"]["all"]["count"] == int(((claimed & (codes >= 0) & (codes != 2))
                                                             | (~claimed & (codes == 2))).sum())
    with pytest.raises(AttributeError):  # frozen
        r.rows = 0
    r = closure.audit(P[:12], Nn[:12], mu[:12], certificates=True)
    for k, c in enumerate(r.certificates):
        assert (c is None) == (codes[k] < 0)
        if c is not None:
            assert closure.verify(P[k], Nn[k], mu[k], c)
    with pytest.raises(closure.InvalidArgument):
        closure.audit(P, Nn, mu, np.full(N, 7))


def test_jsonl_mixes_2d_and_3d_rows_and_takes_what_check_takes(tmp_path, capsys):
    P3, N3, mu3 = grasps(seed=5, n=30)
    rng = np.random.default_rng(6)
    P2, N2 = rng.normal(size=(30, 3, 2)), rng.normal(size=(30, 3, 2))
    rows = []
    for k in range(30):
        rows.append({"points": P3[k].tolist(), "normals": N3[k].tolist(), "mu": float(mu3[k]), "id": f"a{k}"})
        rows.append({"points": P2[k].tolist(), "normals": N2[k].tolist(), "mu": [0.3, 0.4, 0.5], "id": f"b{k}"})
    # more contacts than check takes (k = 2 .. 16; tests/test_kcontacts_audit.py mixes the k it takes)
    rows.append({"points": [[0, 0, 0]] * 17, "normals": [[1, 0, 0]] * 17, "mu": 0.5, "id": "four"})
    f = tmp_path / "g.jsonl"
    f.write_text("".join(json.dumps(r) + "\n" for r in rows))
    out = tmp_path / "out"
    assert audit_cli(f, out, "--chunk", "17") == 0
    v = np.load(out / "verdicts.npy")
    assert np.array_equal(v[0:60:2], closure.check_batch(P3, N3, mu3, on_invalid="code"))
    assert np.array_equal(v[1:60:2], closure.check_batch(P2, N2, [0.3, 0.4, 0.5] * np.ones((30, 3))))
    bad = lines(out / "invalid.jsonl")
    assert bad[-1]["id"] == "four" and bad[-1]["row"] == 60 and "points" in bad[-1]["reason"]
    assert bad[-1]["reason"] == pytest.raises(closure.InvalidGrasp, closure.check, [[0, 0, 0]] * 17,
                                              [[1, 0, 0]] * 17, 0.5).value.args[0]


def test_a_2d_csv_with_per_contact_friction(tmp_path):
    rng = np.random.default_rng(7)
    P, Nn, mu = rng.normal(size=(25, 3, 2)), rng.normal(size=(25, 3, 2)), rng.uniform(0, 1, size=(25, 3))
    cols = [f"{w}{i}{a}" for w in "pn" for i in range(3) for a in "xy"] + ["mu0", "mu1", "mu2", "quality"]
    with open(tmp_path / "g.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(cols)
        for k in range(25):
            w.writerow([float(x).hex() for x in [*P[k].ravel(), *Nn[k].ravel(), *mu[k]]] + ["0.5"])
    out = tmp_path / "out"
    assert audit_cli(tmp_path / "g.csv", out) == 0
    assert np.array_equal(np.load(out / "verdicts.npy"), closure.check_batch(P, Nn, mu))
    assert summary(out)["claims"]["rows_with_claim"] == 0  # "quality" is not the claim unless named


def test_without_matplotlib_there_is_no_png_and_a_note(tmp_path, monkeypatch):
    import closure.errors as E

    def missing(module, feature):
        raise E.MissingExtra(f"{feature} needs {module}, which is not installed: pip install 'closure[plot]'")

    monkeypatch.setattr(E, "import_extra", missing)
    P, Nn, mu = grasps(n=12)
    out = tmp_path / "out"
    assert audit_cli(write("npz", tmp_path / "g.npz", P, Nn, mu, np.ones(12, dtype=bool)), out) == 0
    assert not (out / "confusion.png").exists()
    s = summary(out)
    assert s["files"]["plot"] is None and "closure[plot]" in s["plot_note"]
    assert "closure[plot]" in (out / "summary.md").read_text()


def test_a_claim_called_otherwise_in_jsonl(tmp_path, capsys):
    P, Nn, mu = grasps(n=12)
    codes = closure.check_batch(P, Nn, mu, on_invalid="code")
    f = write("jsonl", tmp_path / "g.jsonl", P, Nn, mu, [not (c == 2) for c in codes], claim_name="is_fc")
    out = tmp_path / "out"
    assert audit_cli(f, out, "--claimed", "is_fc", "--fail-on-miscall") == 1
    assert summary(out)["miscalled"]["all"]["rows"] == [k for k in range(12) if codes[k] >= 0]
    one_line_error(capsys, audit_cli(f, out, "--claimed", "verdict"), "no claim 'verdict'")


def test_a_bad_line_late_in_the_file_is_an_invalid_row_and_the_audit_goes_on(tmp_path, capsys):
    P, Nn, mu = grasps(n=30)
    f = write("jsonl", tmp_path / "g.jsonl", P, Nn, mu)
    out = tmp_path / "out"
    with open(f, "a") as fh:
        fh.write('{"points": [[0, 0, 0]]\n')
        fh.write(json.dumps({"points": P[0].tolist(), "normals": Nn[0].tolist(), "mu": float(mu[0])}) + "\n")
    assert audit_cli(f, out, "--chunk", "10", "--certificates") == 0
    v = np.load(out / "verdicts.npy")
    codes = closure.check_batch(P, Nn, mu, on_invalid="code")
    assert len(v) == 32 and v[30] == closure.INVALID and v[31] == codes[0]
    assert np.array_equal(v[:30], codes)
    bad = {b["row"]: b["reason"] for b in lines(out / "invalid.jsonl")}
    assert "line 31 is not valid JSON" in bad[30]
    assert lines(out / "verdicts.jsonl")[30] == {"row": 30, "id": 30, "verdict": "INVALID", "filter": False}
    assert summary(out)["counts"]["INVALID"] == 4 and not (out / ".verdicts.raw").exists()


GOOD = {"points": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "normals": [[-1, 0, 0], [0, -1, 0], [0, 0, -1]], "mu": 0.5}
BAD_LINES = [  # (line, words of its reason)
    ("not json at all", "not valid JSON"),
    ("[1, 2, 3]", "holds a JSON list"),
    ('"a string"', "holds a JSON str"),
    ('{"points": [[1, 0, 0]]}', "lacks normals, mu"),
    (json.dumps({**GOOD, "normals": "north"}), "normals"),
    (json.dumps({**GOOD, "mu": [[0.5]]}), "mu"),
    (json.dumps({**GOOD, "mu": True}), "not a number"),
    (json.dumps({**GOOD, "id": [1]}), "id must be"),
    (json.dumps({**GOOD, "id": "x" * 1001}), "id must be"),
    ("[" * 40 + "]" * 40, "deeper than"),
    ('{"points": ' + " " * 70000 + "}", "longer than 65536 bytes"),
]


def test_every_kind_of_malformed_jsonl_line_is_an_invalid_row(tmp_path):
    f = tmp_path / "g.jsonl"
    body = [json.dumps({**GOOD, "id": "first"})] + [b for b, _ in BAD_LINES] + [json.dumps(GOOD)]
    f.write_text("\n".join(body) + "\n")
    out = tmp_path / "out"
    assert audit_cli(f, out, "--chunk", "4") == 0
    v = np.load(out / "verdicts.npy")
    assert len(v) == len(body) and v[0] >= 0 and v[-1] == v[0]
    assert (v[1:-1] == closure.INVALID).all()
    bad = lines(out / "invalid.jsonl")
    assert [b["row"] for b in bad] == list(range(1, len(BAD_LINES) + 1))
    for b, (_, words) in zip(bad, BAD_LINES):
        assert words in b["reason"] and "\n" not in b["reason"], (b, words)
    assert len(lines(out / "verdicts.jsonl")) == len(body)


def test_a_jsonl_whose_every_line_is_bad_and_a_truncated_last_line(tmp_path, capsys):
    f = tmp_path / "g.jsonl"
    f.write_text("\n".join(b for b, _ in BAD_LINES) + "\n")  # some lines are objects: a file of bad rows
    out = tmp_path / "out"
    assert audit_cli(f, out) == 0
    assert (np.load(out / "verdicts.npy") == closure.INVALID).all()
    assert len(lines(out / "invalid.jsonl")) == len(BAD_LINES)
    f.write_text("no\nline\nis\nJSON\n")  # not one object: not JSON lines
    one_line_error(capsys, audit_cli(f, out), "no line that is a JSON object")
    P, Nn, mu = grasps(n=12)
    f = write("jsonl", tmp_path / "t.jsonl", P, Nn, mu)
    f_bytes = open(f, "rb").read()
    open(f, "wb").write(f_bytes[:-40])  # the last line cut, no newline
    assert audit_cli(f, out) == 0
    v = np.load(out / "verdicts.npy")
    assert len(v) == 12 and v[11] == closure.INVALID
    assert np.array_equal(v[:11], closure.check_batch(P[:11], Nn[:11], mu[:11], on_invalid="code"))
    assert "line 12 is not valid JSON" in lines(out / "invalid.jsonl")[-1]["reason"]


def test_a_10_mb_line_is_skipped_not_read_whole(tmp_path):
    import tracemalloc

    f = tmp_path / "g.jsonl"
    with open(f, "w") as fh:
        fh.write(json.dumps(GOOD) + "\n")
        fh.write('{"points": [' + "1, " * ((10 << 20) // 3 + 1) + "1]}\n")
        fh.write(json.dumps(GOOD) + "\n")
    assert os.path.getsize(f) > 10 << 20
    from closure.audit.readers import open_grasps

    tracemalloc.start()
    with open_grasps(str(f)) as src:
        chunks = [c for c, _ in src.chunks()]
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert peak < 4 << 20, peak  # never the whole line
    assert [c.n for c in chunks] == [3] and list(chunks[0].rejected) == [1]
    assert "line 2 is longer than" in chunks[0].rejected[1]
    out = tmp_path / "out"
    assert audit_cli(f, out) == 0
    v = np.load(out / "verdicts.npy")
    assert v[1] == closure.INVALID and v[0] == v[2] >= 0


def test_malformed_csv_rows_are_invalid_rows(tmp_path):
    P, Nn, mu = grasps(n=12)
    f = write("csv", tmp_path / "g.csv", P, Nn, mu, ids=[f"g{k}" for k in range(12)])
    text = open(f).read().splitlines()
    text[2] = ",".join(text[2].split(",")[:-3])  # row 1: fields missing
    text[4] = text[4].replace(text[4].split(",")[0], "abc", 1)  # row 3: a word for a number
    text[6] = text[6] + ",1,2"  # row 5: too many fields
    text[8] = "1," * 40000  # row 7: too long
    open(f, "w").write("\n".join(text) + "\n")
    with open(f, "ab") as fh:
        fh.write(b"\xff\xfe,1,2\n")  # row 12: not UTF-8
    out = tmp_path / "out"
    assert audit_cli(f, out, "--chunk", "5") == 0
    v = np.load(out / "verdicts.npy")
    codes = closure.check_batch(P, Nn, mu, on_invalid="code")
    assert len(v) == 13
    bad = {b["row"]: b for b in lines(out / "invalid.jsonl")}
    assert sorted(bad) == sorted({1, 3, 5, 7, 12} | set(BAD))
    for k in range(12):
        assert v[k] == (closure.INVALID if k in bad else codes[k])
    assert "fields but the header has" in bad[1]["reason"] and bad[3]["reason"].startswith("p0x")
    assert "fields but the header" in bad[5]["reason"] and "longer than" in bad[7]["reason"]
    assert "line 14 is not UTF-8" in bad[12]["reason"] and bad[3]["id"] == "g3"


def test_a_real_sigint_exits_130_with_the_folder_consistent(tmp_path):
    import subprocess
    import sys

    P, Nn, mu = grasps(n=60)
    f = write("npz", tmp_path / "g.npz", P, Nn, mu, np.zeros(60, dtype=bool))
    out = tmp_path / "out"
    # the process signals itself while the third chunk is being decided, and again while the second
    # chunk's results are committed (the signal is then held back until the commit is whole)
    script = f"""
import os, signal, sys
sys.path.insert(0, {os.path.dirname(os.path.dirname(os.path.abspath(closure.__file__)))!r})
from closure import cli
from closure.audit import run, summary
real, seen = run.decide_chunk, []
def decide(chunk, **kw):
    seen.append(chunk.start)
    if len(seen) == 3:
        os.kill(os.getpid(), signal.SIGINT)
    return real(chunk, **kw)
add = summary.Tally.add
def slow_add(self, *a):
    if len(seen) == 2:
        os.kill(os.getpid(), signal.SIGINT)
    return add(self, *a)
run.decide_chunk = decide
summary.Tally.add = slow_add
sys.exit(cli.main(["audit", {str(f)!r}, "--out", {str(out)!r}, "--chunk", "20", "--quiet"]))
"""
    p = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=600)
    assert p.returncode == 130, p.stderr
    assert "interrupted" in p.stderr and "Traceback" not in p.stderr
    s = summary(out)
    # the signal sent inside the second chunk's commit is held until that commit is whole: 40 rows,
    # whichever thread the kernel's or BLAS's workers let receive it (a blocked-signal mask, which is
    # per thread, let it through mid-commit: 40 lines beside a 20-row summary)
    assert not s["complete"] and s["rows"] == 40 and s["counts"]["NO_EQUILIBRIUM"] <= s["rows"]
    assert len(np.load(out / "verdicts.npy")) == s["rows"] == len(lines(out / "verdicts.jsonl"))


@pytest.mark.parametrize("start,n", [(0, 300), (7, 300), (9_999_999_990, 300), (2 ** 59, 300), (0, 20000),
                                     (99_995, 10001)])
def test_compiled_verdict_lines_are_the_python_writers_bytes(start, n):
    rng = np.random.default_rng(start % 1000)
    v = rng.choice(np.array([2, 1, 0, -2], dtype=np.int8), size=n)
    d = rng.random(n) < 0.5
    ids = rng.integers(-2 ** 63, 2 ** 63 - 1, size=n, dtype=np.int64, endpoint=True)
    ids[:12] = [0, -1, 1, 9, 10, -10, 99, 100, 2 ** 63 - 1, -2 ** 63, -2 ** 63 + 1, 10 ** 18]
    keys = (v.astype(np.int64) + 2) * 2 + d
    for got_ids in (None, ids):
        fast = b"".join(audit_run._verdict_lines(start, v, d, None if got_ids is None else got_ids.tolist(), got_ids))
        slow = audit_run._python_lines(start, keys, None if got_ids is None else got_ids.tolist())
        assert fast == slow.encode("ascii")
        assert [json.loads(x)["row"] for x in fast.splitlines()] == list(range(start, start + n))
    assert b"".join(audit_run._verdict_lines(start, v[:0], d[:0], None)) == b""


def test_unsigned_and_string_ids_in_npz(tmp_path):
    P, Nn, mu = grasps(n=30)
    out = tmp_path / "out"
    for ids in (np.arange(30, dtype=np.uint64) + 2 ** 63, np.arange(30, dtype=np.uint8),
                np.array([f"g{k}" for k in range(30)])):
        f = write("npz", tmp_path / "g.npz", P, Nn, mu, ids=ids)
        assert audit_cli(f, out, "--chunk", "7") == 0
        got = lines(out / "verdicts.jsonl")
        assert [g["id"] for g in got] == ids.tolist()


def test_the_audit_bench_runs_and_its_npz_is_read_in_blocks(tmp_path):
    from closure.audit.bench import audit_bench, audit_table, write_npz
    from closure.studies.bench import workload

    f = write_npz(str(tmp_path / "w.npz"), 2500, block=1000, seed=4)
    with np.load(f) as z:
        P = z["points"]
        assert P.shape == (2500, 3, 3)
        assert np.array_equal(P[1000:2000], workload("3d-random", 1000, 5)[0])
    res = audit_bench(3000, block=1000, chunk=512, folder=str(tmp_path / "b"), cold=True, repeat=1)
    assert res["warm"]["ratio"] > 0 and res["cold"]["peak_rss_bytes"] >= res["cold"]["rss_before_bytes"] > 0
    assert res["warm_with_figure"]["seconds"] > 0
    t = audit_table(res)
    assert "rate / check_batch's" in t and "with confusion.png" in t and "--no-figure" in t


def test_no_figure_writes_no_png_and_says_so(tmp_path):
    P, Nn, mu = grasps(n=12)
    out = tmp_path / "out"
    assert audit_cli(write("npz", tmp_path / "g.npz", P, Nn, mu, np.ones(12, dtype=bool)), out, "--no-figure") == 0
    assert not (out / "confusion.png").exists()
    s = summary(out)
    assert s["files"]["plot"] is None and "--no-figure" in s["plot_note"]


def test_the_score_sample_is_bounded_and_drawn_from_the_rows():
    from closure.audit.summary import Tally

    t = Tally("score", 0.0)
    t.SAMPLE = 100
    rng = np.random.default_rng(3)
    seen = []
    for _ in range(7):  # 7 chunks of 64 rows: 448 rows into a sample of 100
        sc = rng.normal(size=64)
        v = rng.integers(0, 3, size=64).astype(np.int8)
        seen.append((sc, v))
        t.sample_scores(sc, v)
    got = t.score_sample()
    assert len(got["score"]) == len(got["verdict"]) == 100
    pairs = {(float(a), int(b)) for sc, v in seen for a, b in zip(sc, v)}
    assert all((float(a), int(b)) in pairs for a, b in zip(got["score"], got["verdict"]))  # rows, kept whole
    # later chunks are represented (a reservoir, not the first 100 rows)
    assert not set(got["score"].tolist()) <= set(seen[0][0].tolist() + seen[1][0].tolist())
    assert Tally().score_sample() is None  # no scores, no sample


def test_scores_reach_the_figure_from_every_format(tmp_path, monkeypatch):
    got = {}
    monkeypatch.setattr(audit_run, "plot", lambda s, path, sample=None: got.update(sample=sample))  # None: drawn
    P, Nn, mu = grasps(n=30)
    score = np.linspace(-1, 1, 30)
    for kind in ("npz", "jsonl", "csv"):
        got.clear()
        f = write(kind, tmp_path / f"g.{kind}", P, Nn, mu, score)
        assert audit_cli(f, tmp_path / f"o-{kind}", "--claimed-threshold", "0") == 0
        assert np.allclose(np.sort(got["sample"]["score"]), score), kind


# --- a row without an answer, stale folders, ambiguous lines ---

def test_a_row_without_an_exact_answer_is_its_own_and_the_audit_goes_on(tmp_path, monkeypatch):
    import closure.batch.driver as D
    from closure.errors import ExactnessLimit

    P, Nn, mu = grasps(n=40)
    real = D.check_batch
    marked = P[17].copy()

    def flaky(points, *a, **k):  # row 17 has no exact answer; any other error is an internal one
        points = np.asarray(points)
        if any(np.array_equal(p, marked) for p in points):  # the group, then the row alone
            raise ExactnessLimit("no exact evidence (test)")
        return real(points, *a, **k)

    monkeypatch.setattr(D, "check_batch", flaky)
    out = tmp_path / "out"
    assert audit_cli(write("npz", tmp_path / "g.npz", P, Nn, mu), out, "--chunk", "16", "--no-figure") == 0
    v = np.load(out / "verdicts.npy")
    want = real(P, Nn, mu, on_invalid="code")
    assert v[17] == closure.INVALID and np.array_equal(np.delete(v, 17), np.delete(want, 17))
    bad = lines(out / "invalid.jsonl")
    expected = sorted(set(np.flatnonzero(want == closure.INVALID).tolist()) | {17})  # grasps() has bad rows too
    assert [b["row"] for b in bad] == expected
    assert "no exact answer (closure.ExactnessLimit)" in next(b for b in bad if b["row"] == 17)["reason"]
    assert summary(out)["complete"]


def test_the_subnormal_normal_that_overflowed_the_collinear_heuristic(tmp_path):
    # a float() of a huge exact basis entry raised OverflowError out of check and check_batch; the
    # heuristic now declines and the exact sweep decides: NO_EQUILIBRIUM, certified
    P = [[2.0, 2.0, 2.0], [2.0, -2.0, -2.0], [2.0, 0.0, 0.0]]
    N = [[-5e-324, 0.0, -1.0], [2.0, -2.0, 2.0], [-2.0, -1.0, -2.0]]
    M = [0.0, 0.75, 0.5]
    r = closure.check(P, N, M)
    assert r.verdict == closure.Verdict.NO_EQUILIBRIUM and closure.verify(P, N, M, r.certificate)
    assert closure.check_batch([P], [N], [M]).tolist() == [0]
    out = tmp_path / "out"
    assert audit_cli(write("npz", tmp_path / "g.npz", np.array([P]), np.array([N]), np.array([M])), out,
                     "--no-figure", "--certificates") == 0
    assert np.load(out / "verdicts.npy").tolist() == [0]


def test_a_former_audits_case_files_are_removed(tmp_path):
    P, Nn, mu = grasps(n=30)
    codes = closure.check_batch(P, Nn, mu, on_invalid="code")
    out = tmp_path / "out"
    assert audit_cli(write("npz", tmp_path / "a.npz", P, Nn, mu, codes != 2), out, "--no-figure") == 0
    assert len(list((out / "cases").glob("*.json"))) > 0
    (out / "cases" / "notes.txt").write_text("mine")  # not a case file: kept
    assert audit_cli(write("npz", tmp_path / "b.npz", P, Nn, mu), out, "--no-figure") == 0  # no claims
    assert list((out / "cases").glob("*.json")) == [] and (out / "cases" / "notes.txt").exists()


def test_a_jsonl_line_with_a_repeated_key_is_invalid(tmp_path):
    f = tmp_path / "g.jsonl"
    good = {"points": [[0, 0, 0], [1, 0, 0], [0, 1, 0]], "normals": [[1, 1, 1], [-1, 1, 1], [1, -1, 1]]}
    f.write_text(json.dumps(good)[:-1] + ', "mu": 0.3, "mu": 5}\n' + json.dumps({**good, "mu": 0.3}) + "\n")
    out = tmp_path / "out"
    assert audit_cli(f, out, "--no-figure") == 0
    bad = lines(out / "invalid.jsonl")
    assert [b["row"] for b in bad] == [0] and "appears twice" in bad[0]["reason"]
    assert np.load(out / "verdicts.npy")[1] != closure.INVALID


def test_a_nan_threshold_and_a_claim_named_like_the_grasps_are_refused(tmp_path, capsys):
    P, Nn, mu = grasps(n=10)
    f = write("npz", tmp_path / "g.npz", P, Nn, mu, np.linspace(-1, 1, 10))
    for args, words in ((("--claimed-threshold", "nan"), "give a finite number"),
                        (("--claimed-threshold", "inf"), "give a finite number"),
                        (("--claimed", "ids"), "not a claim"), (("--claimed", "mu"), "not a claim")):
        assert audit_cli(f, tmp_path / "o", *args) == 2
        assert words in capsys.readouterr().err
    with pytest.raises(closure.InvalidArgument, match="finite"):
        closure.audit(P, Nn, mu, np.linspace(-1, 1, 10), claimed_threshold=float("nan"))
