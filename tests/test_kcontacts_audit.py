"""closure audit, closure check FILE and closure replay on grasps of k contacts: .npz/.npy (N, k, d),
.csv with p0 .. p{k-1} columns, .jsonl rows of several k (grouped by shape), every verdict equal to
closure.check's (docs/design.md, section "Auditing")."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

import closure
from closure import cli as C
from closure.testing.generators import cases


def _core_takes_k():
    try:
        closure.check([[0.0, 0.0], [1.0, 0.0]], [[1.0, 0.0], [-1.0, 0.0]], 0.5)
    except closure.InvalidGrasp:
        return False
    return True


pytestmark = pytest.mark.skipif(not _core_takes_k(), reason="closure.check does not decide k != 3 contacts here")


def audit_cli(path, out, *extra):
    return C.main(["audit", str(path), "--out", str(out), "--quiet", "--no-figure", *extra])


def per_row(P, Nn, mu):
    mu = np.broadcast_to(np.asarray(mu, dtype=float), P.shape[:2]) if np.ndim(mu) < 2 else mu
    out = []
    for i in range(len(P)):
        try:
            out.append(int(closure.check(P[i], Nn[i], mu[i]).verdict))
        except closure.InvalidGrasp:
            out.append(int(closure.INVALID))
    return np.array(out, dtype=np.int8)


def four_3d(n=40):
    P, Nn, mu = cases("box-k4", 7, 0, n)
    P2, N2, mu2 = cases("random-3d-k4", 7, 0, n)
    return np.concatenate([P, P2]), np.concatenate([Nn, N2]), np.concatenate([mu, mu2])


def test_audit_a_k4_npz_and_npy(tmp_path):
    P, Nn, mu = four_3d()
    claimed = np.arange(len(P)) % 2 == 0
    np.savez(tmp_path / "g.npz", points=P, normals=Nn, mu=mu, claimed=claimed)
    want = per_row(P, Nn, mu)
    assert audit_cli(tmp_path / "g.npz", tmp_path / "out") == 0
    assert np.array_equal(np.load(tmp_path / "out" / "verdicts.npy"), want)
    s = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert s["rows"] == len(P)
    a = np.zeros(len(P), dtype=[("points", "f8", (4, 3)), ("normals", "f8", (4, 3)), ("mu", "f8", (4,))])
    a["points"], a["normals"], a["mu"] = P, Nn, mu
    np.save(tmp_path / "g.npy", a)
    assert audit_cli(tmp_path / "g.npy", tmp_path / "out2") == 0
    assert np.array_equal(np.load(tmp_path / "out2" / "verdicts.npy"), want)


def test_audit_a_k2_csv(tmp_path):
    P, Nn, mu = cases("antipodal-2d-k2", 3, 0, 30)
    P2, N2, mu2 = cases("random-2d-k2", 3, 0, 30)
    P, Nn, mu = np.concatenate([P, P2]), np.concatenate([Nn, N2]), np.concatenate([mu, mu2])
    cols = [f"{w}{i}{a}" for w in "pn" for i in range(2) for a in "xy"] + ["mu0", "mu1"]
    with open(tmp_path / "g.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(cols)
        for r in range(len(P)):
            w.writerow([float(x).hex() for x in [*P[r].ravel(), *Nn[r].ravel(), *mu[r]]])
    assert audit_cli(tmp_path / "g.csv", tmp_path / "out") == 0
    got = np.load(tmp_path / "out" / "verdicts.npy")
    assert np.array_equal(got, per_row(P, Nn, mu))
    assert (got[:30] >= 0).all()  # the antipodal family is valid input throughout


def test_npz_members_of_another_k_are_a_clear_error(tmp_path, capsys):
    P, Nn, mu = four_3d(5)
    np.savez(tmp_path / "g.npz", points=P, normals=Nn[:, :3], mu=mu)
    assert audit_cli(tmp_path / "g.npz", tmp_path / "out") == 2
    assert "normals has shape" in capsys.readouterr().err
    np.savez(tmp_path / "h.npz", points=P, normals=Nn, mu=mu[:, :3])
    assert audit_cli(tmp_path / "h.npz", tmp_path / "out2") == 2
    assert "mu has shape" in capsys.readouterr().err


def test_jsonl_rows_of_several_k_are_grouped_and_each_decided(tmp_path):
    rows, want = [], []
    for name in ("antipodal-3d-k2", "random-3d", "box-k4", "marginal-3d-k5", "random-2d-k6"):
        P, Nn, mu = cases(name, 9, 0, 12)
        for r in range(len(P)):
            rows.append({"points": P[r].tolist(), "normals": Nn[r].tolist(), "mu": mu[r].tolist()})
            want.append(per_row(P[r:r + 1], Nn[r:r + 1], mu[r:r + 1])[0])
    rows.append({"points": [[0.0, 0.0]] * 17, "normals": [[1.0, 0.0]] * 17, "mu": 0.5})  # beyond 16 contacts
    rows.append({"points": [[0.0, 0.0]], "normals": [[1.0, 0.0]], "mu": 0.5})  # one contact
    order = np.random.default_rng(0).permutation(len(rows) - 2).tolist() + [len(rows) - 2, len(rows) - 1]
    with open(tmp_path / "g.jsonl", "w") as fh:
        for j in order:
            fh.write(json.dumps(rows[j]) + "\n")
    assert audit_cli(tmp_path / "g.jsonl", tmp_path / "out", "--chunk", "13") == 0
    got = np.load(tmp_path / "out" / "verdicts.npy")
    assert got[:-2].tolist() == [int(want[j]) for j in order[:-2]]
    assert got[-2:].tolist() == [closure.INVALID, closure.INVALID]
    bad = [json.loads(x) for x in (tmp_path / "out" / "invalid.jsonl").read_text().splitlines()]
    for b, row in zip(bad[-2:], rows[-2:]):
        with pytest.raises(closure.InvalidGrasp) as exc:
            closure.check(row["points"], row["normals"], row["mu"])
        assert b["reason"] == str(exc.value)


def test_closure_audit_on_arrays_of_k_contacts():
    P, Nn, mu = four_3d(20)
    rep = closure.audit(P, Nn, mu)
    assert np.array_equal(rep.verdicts, per_row(P, Nn, mu))


def test_cli_check_a_two_finger_file(tmp_path, capsys):
    f = tmp_path / "g.json"
    f.write_text(json.dumps({"points": [[-1, 0], [1, 0]], "normals": [[1, 0], [-1, 0]], "mu": 0.5}))
    assert C.main(["check", str(f)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["verdict"] == "FORCE_CLOSURE"
    assert closure.verify(out["input"]["points"], out["input"]["normals"], out["input"]["mu"], out["certificate"])


def test_replay_a_k_contact_case_file(tmp_path, capsys):
    from closure.testing.case import load_case, make_case

    P, Nn, mu = cases("random-2d-k5", 2, 0, 1)
    case = make_case(P[0], Nn[0], mu[0], methods=("exact",))
    path = tmp_path / f"{case['id']}.json"
    path.write_text(json.dumps(case))
    assert load_case(str(path))["id"] == case["id"]
    assert C.main(["replay", str(path)]) == 0
    assert "same" in capsys.readouterr().out
