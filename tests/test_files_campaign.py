"""Campaign folders are checked by content (issue 11, item 10; item 12 for the findings).

On main `--out` on a folder that was not a campaign deleted the non-JSON lines of its log.jsonl and
overwrote summary files; log lines of the wrong shape ({}, [], 1) gave tracebacks, a line of another
campaign with the same shard key was merged, and an empty campaign.json gave a traceback. Now a
campaign id (the hash of the settings) is in campaign.json and in every log line; lines that do not
belong (torn, wrong shape, another campaign, oversized) are not counted, are reported, and are moved
to log.rejected when the campaign runs again.
"""

import json
import os
from pathlib import Path

import pytest

import closure
from closure.cli import main
from closure.testing import fuzz as F
from closure.testing.case import FileError
from closure.testing.fuzz.files import LOG, PARAMS, REJECTED
from closure.testing.fuzz.log import MAX_LINE
from closure.testing.fuzz.settings import FORMAT, LEGACY, SETTINGS, campaign_id

ROOT = Path(__file__).resolve().parent.parent
KW = dict(n=24, seed=2, families=["random-2d", "marginal-2d"], methods=["check", "paper", "plain-float"],
          shard_size=4, progress=False)


def _strip(summary):
    s = json.loads(json.dumps(summary))
    for k in ("speed", "plots"):
        s.pop(k, None)
    return s


@pytest.fixture(scope="module")
def whole(tmp_path_factory):
    out = tmp_path_factory.mktemp("whole") / "c"
    return out, F.campaign(str(out), **KW)


def _tree(d):
    return {str(p.relative_to(d)): p.read_bytes() for p in sorted(d.rglob("*")) if p.is_file()}


def test_out_on_a_folder_that_is_not_a_campaign_touches_nothing(tmp_path, capsys):
    d = tmp_path / "mine"
    d.mkdir()
    (d / "log.jsonl").write_text("my notes\n{\"a\": 1}\n")
    (d / "summary.md").write_text("my summary\n")
    before = _tree(d)
    with pytest.raises(closure.InvalidArgument, match="not a closure campaign"):
        F.campaign(str(d), **KW)
    assert main(["fuzz", "--out", str(d), "--n", "4", "--families", "random-2d", "--methods", "check", "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "not a closure campaign" in err[0]
    assert _tree(d) == before
    f = tmp_path / "afile"
    f.write_text("x")
    assert main(["fuzz", "--out", str(f), "--n", "4", "--quiet"]) == 2
    assert "is a file" in capsys.readouterr().err and f.read_text() == "x"
    (tmp_path / "empty").mkdir()  # an empty folder is fine
    assert F.campaign(str(tmp_path / "empty"), **{**KW, "n": 4, "families": ["random-2d"]})["cases"] == 4


@pytest.mark.parametrize("text", ["", "{", '{"format": "closure-campaign/2"}', "[]", "1",
                                  '{"format": "closure-campaign/2", "n": 4, "seed": 0, "families": ["random-2d"], '
                                  '"methods": ["check"], "shard_size": 4, "id": "0000000000000000"}',
                                  '{"format": "closure-campaign/1", "n": 4, "seed": 0, "families": ["random-2d"], '
                                  '"methods": ["evil:x", "check"], "shard_size": 0}',
                                  '{"format": "closure-campaign/1", "n": 1000000000000, "seed": 0, '
                                  '"families": ["random-2d"], "methods": ["check"], "shard_size": 1}'])
def test_bad_campaign_json_is_one_line(tmp_path, capsys, text):
    d = tmp_path / "c"
    d.mkdir()
    (d / PARAMS).write_text(text)
    with pytest.raises(FileError):
        F.summarize(str(d), write=False)
    assert main(["fuzz", "--out", str(d), "--resume", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err and "campaign.json" in err


def test_campaign_json_is_written_whole(whole):
    out, _ = whole
    params = json.loads((out / PARAMS).read_text())
    assert params["format"] == FORMAT and params["id"] == campaign_id(params)
    assert not list(out.glob("*.tmp"))
    for raw in (out / LOG).read_bytes().splitlines():
        assert json.loads(raw)["campaign"] == params["id"]


def test_foreign_and_malformed_log_lines_are_not_counted(whole, tmp_path, capsys):
    out, ref = whole
    other = tmp_path / "other"  # the same shard keys, other settings (one method fewer)
    F.campaign(str(other), **{**KW, "methods": ["check", "paper"]})
    assert campaign_id({**KW, "methods": ["check", "paper"]}) != F.read_params(str(out))["id"]
    c = tmp_path / "c"
    F.campaign(str(c), **KW)
    log = c / LOG
    good = log.read_bytes().splitlines(keepends=True)
    foreign = (other / LOG).read_bytes().splitlines(keepends=True)
    mine = json.loads(good[0])
    wrong = [b"{}\n", b"[]\n", b"1\n", b"null\n", b'"x"\n',
             json.dumps({**mine, "n": mine["n"] + 1}).encode() + b"\n",             # counts that do not add up
             json.dumps({**mine, "verdicts": {"truth": {}}}).encode() + b"\n",
             json.dumps({**mine, "key": "random-2d/2/99"}).encode() + b"\n",         # a shard not in the plan
             json.dumps({**mine, "examples": {"x": [{"inputs": 1}]}}).encode() + b"\n",
             json.dumps({**mine, "real": {"<img src=x onerror=alert(1)>": 1}}).encode() + b"\n",  # reaches the md
             json.dumps({**mine, "speed": {"| injected |": 1.0}}).encode() + b"\n",
             json.dumps({**mine, "verdicts": {**mine["verdicts"], "truth": {"MAYBE": mine["n"]}}}).encode() + b"\n",
             b'{"deep": ' + b"[" * 50000 + b"]" * 50000 + b"}\n",
             b'{"big": "' + b"x" * (MAX_LINE + 10) + b'"}\n']
    # the foreign lines first: if they were merged they would win (first line per shard counts)
    log.write_bytes(b"".join(foreign + wrong + good))
    s = F.summarize(str(c), write=False)
    # {} has no campaign id: not of this campaign; the deep one is not JSON Python can read
    assert s["rejected_lines"] == {"not-json": 1, "oversized": 1, "wrong-shape": len(wrong) - 3,
                                   "other-campaign": len(foreign) + 1}
    s.pop("rejected_lines")
    r = json.loads(json.dumps(ref))
    r.pop("rejected_lines")
    assert _strip(s)["relations"] == _strip(r)["relations"] and s["verdicts"] == r["verdicts"]
    # running it again sets them aside (nothing deleted) and ends with the summary of a clean run
    again = F.campaign(str(c), **KW)
    assert "log lines did not belong" in capsys.readouterr().err
    assert log.read_bytes() == b"".join(good)
    assert (c / REJECTED).read_bytes().count(b"\n") == len(foreign) + len(wrong)
    assert _strip(again) == _strip(ref)
    # and a torn last line of its own (a kill -9) is re-run on resume
    log.write_bytes(b"".join(good[:-1]) + good[-1][:-20])
    assert _strip(F.campaign(str(c), resume=True, **KW)) == _strip(ref)


def test_a_log_that_is_not_a_file(tmp_path, capsys):
    c = tmp_path / "c"
    F.campaign(str(c), **{**KW, "n": 4, "families": ["random-2d"]})
    (c / LOG).unlink()
    (c / LOG).symlink_to("/dev/zero")  # would never end
    assert main(["fuzz", "--out", str(c), "--resume", "--quiet"]) == 2
    assert "symbolic link" in capsys.readouterr().err  # never followed inside a campaign folder
    (c / LOG).unlink()
    os.mkfifo(c / LOG)  # would block, then never end
    assert main(["fuzz", "--out", str(c), "--resume", "--quiet"]) == 2
    assert "not a regular file" in capsys.readouterr().err


def test_campaigns_written_before_ids_still_read(whole, tmp_path):
    """A closure-campaign/1 folder (no ids, as the committed ones) reads the same summary."""
    out, ref = whole
    legacy = tmp_path / "legacy"
    legacy.mkdir()
    params = json.loads((out / PARAMS).read_text())
    (legacy / PARAMS).write_text(json.dumps({k: params[k] for k in SETTINGS} | {"format": LEGACY}))
    lines = [json.loads(x) for x in (out / LOG).read_bytes().splitlines()]
    for ln in lines:
        ln.pop("campaign")
    (legacy / LOG).write_text("".join(json.dumps(ln) + "\n" for ln in lines))
    s = F.summarize(str(legacy), write=False)
    assert s["relations"] == ref["relations"] and s["findings"] == ref["findings"] and not s["rejected_lines"]


@pytest.mark.parametrize("name", ["fast", "full"])
def test_committed_campaigns_read_with_the_same_counts(name):
    d = ROOT / "reports" / "campaigns" / name
    committed = json.loads((d / "summary.json").read_text())
    s = F.summarize(str(d), write=False)
    assert s["complete"] and not s["rejected_lines"]
    assert s["relations"] == committed["relations"] and s["verdicts"] == committed["verdicts"]
    assert [(x["signature"], x["count"]) for x in s["disagreements"]] == \
        [(x["signature"], x["count"]) for x in committed["disagreements"]]
    assert s["findings"]["certified"] == 0
    from closure.testing.report import findings_lines

    assert any(line.startswith("| certified | 0 |") for line in findings_lines(committed))


def test_findings_by_class_and_fail_on(tmp_path, capsys):
    args = ["fuzz", "--n", "20", "--seed", "1", "--families", "marginal-2d", "--methods", "check", "paper",
            "--method", "wrong_plugin:flat_is_fc", "--shard-size", "10", "--jobs", "1", "--quiet",
            "--out", str(tmp_path / "c")]
    assert main(args) == 0  # default: never fails
    out = capsys.readouterr().out
    assert "real disagreements: 0 certified, 0 oracle, " in out and "plug-in" in out and "baseline" in out
    s = json.loads((tmp_path / "c" / "summary.json").read_text())
    f = s["findings"]
    assert f["certified"] == 0 and f["plugin"] > 0
    assert f["plugin"] == s["relations"]["wrong_plugin:flat_is_fc"]["real"]
    assert {d["class"] for d in s["disagreements"]} <= {"plugin", "baseline"}
    md = (tmp_path / "c" / "summary.md").read_text()
    assert "## Findings" in md and "| certified | 0 |" in md and f"| plugin | {f['plugin']} |" in md
    for fail_on, rc in (["certified"], 0), (["oracle", "certified"], 0), (["plugin"], 1), (["real"], 1), \
            (["any"], 1), (["never"], 0):
        assert main(args + ["--fail-on", *fail_on]) == rc, fail_on
    assert "failing (--fail-on any)" in capsys.readouterr().err
    assert F.failing({"findings": {**f, "plugin": 0, "baseline": 0, "no_truth": 2}}, ["certified"]) == {"certified": 2}


def test_fail_on_names_agree():
    from closure import cli
    assert tuple(F.FAIL_ON) == cli.FAIL_ON
    assert set(F.FAIL_ON["real"]) == {"certified", "oracle", "plugin"}
    assert closure.testing.harness.method_class("batch-numpy") == "certified"
    assert closure.testing.harness.method_class("graspit") == "peer"
    assert closure.testing.harness.method_class("hull-inner") == "oracle"
